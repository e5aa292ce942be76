#!/usr/bin/env bash
# demo.sh: set up, build (Release) and run the main job on a generated sample mesh: an L-shaped
# prism filled with general polyhedra by TetGen + OpenFOAM's polyDualMesh, imported and reported.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
sample=build/release/demo/lprism-poly
[ -f "$sample/log.checkMesh" ] || scripts/make-sample-case.sh poly "$sample" --size 12
build/release/tools/tsfsl-stats/tsfsl-stats "$sample"
