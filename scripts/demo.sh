#!/usr/bin/env bash
# demo.sh: set up, build (Release) and run the main job on a generated sample mesh: an L-shaped
# prism filled with general polyhedra by TetGen + OpenFOAM's polyDualMesh, exported by OpenFOAM
# to Fluent, imported from both and reported, converted to a .vtu for ParaView, and converted to
# the bricked TSFSL representation (.tsfsl), whose report tsfsl-stats then prints from the file.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
bin=build/release/tools
sample=build/release/demo/lprism-poly
[ -f "$sample/fluentInterface/lprism-poly.msh" ] ||
    scripts/make-sample-case.sh poly "$sample" --size 12 --export
"$bin/tsfsl-stats/tsfsl-stats" "$sample" || [ $? -eq 1 ]   # 1: checkMesh-style findings
"$bin/tsfsl-stats/tsfsl-stats" "$sample/fluentInterface/lprism-poly.msh" || [ $? -eq 1 ]
# (--overwrite: a second run replaces the demo's own outputs)
"$bin/tsfsl-convert/tsfsl-convert" "$sample" -o "$sample/lprism-poly.vtu" --overwrite
# A field to look at: OpenFOAM's postProcess writes the cell centres C (into constant/); the
# .tsfsl keeps |C| per cell and, averaged to the points, |C_point| for linear sampling.
[ -f "$sample/constant/C" ] ||
    WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam} \
        postProcess -func writeCellCentres -case "$sample" >"$sample/log.postProcess" 2>&1
"$bin/tsfsl-convert/tsfsl-convert" "$sample" -o "$sample/lprism-poly.tsfsl" --overwrite --max-brick-cells 2000 \
    --time constant --field C --magnitude --cell-to-point --report "$sample/lprism-poly.tsfsl.json"
"$bin/tsfsl-stats/tsfsl-stats" "$sample/lprism-poly.tsfsl"
echo "demo: wrote $sample/lprism-poly.tsfsl (creation report: $sample/lprism-poly.tsfsl.json)"
"$bin/tsfsl-render/tsfsl-render" "$sample/lprism-poly.tsfsl" -o "$sample/lprism-poly.png" \
    --field '|C|' --sampling linear
echo "demo: rendered $sample/lprism-poly.png (camera, options and timings: $sample/lprism-poly.json)"
