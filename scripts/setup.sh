#!/usr/bin/env bash
# setup.sh [--bench]: install every Debian package the build, the tests and the demo need.
# Idempotent; prints nothing when everything is already installed. --bench adds what the
# benchmarks need (VTK 9 for the peer readers).
set -euo pipefail

packages=(
    # toolchain
    g++ cmake ninja-build
    # libraries
    libtbb-dev libfmt-dev libcli11-dev nlohmann-json3-dev libfast-float-dev zlib1g-dev
    # tests
    libgtest-dev
    # OpenFOAM and TetGen: the demo mesh and the conformance tests are generated with them
    openfoam tetgen
)
if [ "${1:-}" = --bench ]; then
    packages+=(libvtk9-dev)
fi

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null | grep -qx installed || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=
[ "$(id -u)" -eq 0 ] || sudo=sudo
echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
