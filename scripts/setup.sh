#!/usr/bin/env bash
# setup.sh: install every Debian package the build, the tests, the demo and the benchmarks need.
# Idempotent; prints nothing when everything is already installed.
set -euo pipefail

packages=(
    # toolchain
    g++ cmake ninja-build pkg-config
    # libraries
    libtbb-dev libfmt-dev libcli11-dev nlohmann-json3-dev libfast-float-dev zlib1g-dev
    libvtk9-dev libcgal-dev libembree-dev libpng-dev libtet1.5-dev
    # assets for other renderers (assets/): OpenMesh for surfaces and their OBJ/PLY/STL/OFF,
    # tinygltf for glTF, Draco for its compression
    libopenmesh-dev libtinygltf-dev libdraco-dev
    # the distributed build (parallel/, tsfsl-convert --parallel) and its tests under mpirun
    libopenmpi-dev openmpi-bin
    # the viewer (viewer/): its OpenGL 4.3 core context (GLFW) and GL loader (libepoxy); its tests
    # run headless under xvfb-run (xvfb, xauth) on Mesa's software renderer llvmpipe
    # (libgl1-mesa-dri); xdotool drives tsfsl-view's window with real X mouse and key events
    libglfw3-dev libepoxy-dev xvfb xauth libgl1-mesa-dri xdotool
    # tests (python3: the layering check, tests/check_layering.py)
    libgtest-dev libxxhash-dev python3
    # OpenFOAM and TetGen: the demo mesh and the conformance tests are generated with them
    # (openfoam-examples: the tutorial Fluent mesh elbow.msh)
    openfoam openfoam-examples tetgen
)

# node and npm run the Khronos glTF-Validator in the tests; a machine with its own node (e.g.
# NodeSource's, which brings npm) keeps it
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -qx installed || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    sudo=
    [ "$(id -u)" -eq 0 ] || sudo=sudo
    echo "setup: installing ${missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    $sudo apt-get update -qq
    $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# From npm: the Khronos glTF-Validator, pinned, into .cache/npm (the tests' GLTF_VALIDATOR_DIR)
validator=2.0.0-dev.3.10
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
if ! grep -qs "\"version\": \"$validator\"" "$root/.cache/npm/node_modules/gltf-validator/package.json"; then
    echo "setup: installing gltf-validator $validator from npm" >&2
    npm install --silent --no-audit --no-fund --prefix "$root/.cache/npm" "gltf-validator@$validator" >/dev/null
fi
