#!/usr/bin/env bash
# demo.sh: set up, build (Release) and run the main job on a generated sample mesh: an L-shaped
# prism filled with general polyhedra by TetGen + OpenFOAM's polyDualMesh, exported by OpenFOAM
# to Fluent, imported from both and reported, converted to a .vtu for ParaView, and converted to
# the bricked TSFSL representation (.tsfsl), whose report tsfsl-stats then prints from the file,
# rendered by the CPU reference tsfsl-render (plainly, and as a scene with a degree of interest:
# scripts/demo-scene.json) and by the GL viewer tsfsl-view, whose screenshot is compared with the
# CPU's image (PSNR).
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
# The boundary as an asset for other renderers: glTF 2.0 (Draco), a mesh per patch, coloured by
# |C| and with C's values in the attribute _C, and the iso-surface Cx = 1 (docs/assets.md)
"$bin/tsfsl-convert/tsfsl-convert" "$sample" -o "$sample/lprism-poly-boundary.glb" --overwrite -q \
    --time constant --field C --iso Cx=1
echo "demo: wrote the boundary patches and the iso-surface Cx=1 as glTF to $sample/lprism-poly-boundary.glb"
"$bin/tsfsl-render/tsfsl-render" "$sample/lprism-poly.tsfsl" -o "$sample/lprism-poly.png" \
    --pfm "$sample/lprism-poly.pfm" --field '|C|' --sampling linear
echo "demo: rendered $sample/lprism-poly.png (camera, options and timings: $sample/lprism-poly.json)"
# A scene (docs/scene.md): two shells of |C| picked by a degree of interest, shaded, inside the
# mesh's silhouette.
"$bin/tsfsl-render/tsfsl-render" "$sample/lprism-poly.tsfsl" -o "$sample/lprism-poly-scene.png" \
    --scene scripts/demo-scene.json
echo "demo: rendered the scene scripts/demo-scene.json (a DOI, focus+context) to $sample/lprism-poly-scene.png"
# The same picture on the GPU (tsfsl-view, OpenGL 4.3; headless: under xvfb-run without a
# display), compared with the CPU's float image.
gl=()
[ -n "${DISPLAY:-}" ] || gl=(xvfb-run -a)
"${gl[@]}" "$bin/tsfsl-view/tsfsl-view" "$sample/lprism-poly.tsfsl" \
    --screenshot "$sample/lprism-poly-gpu.png" --pfm "$sample/lprism-poly-gpu.pfm" \
    --field '|C|' --sampling linear --compare "$sample/lprism-poly.pfm"
psnr=$(python3 -c 'import json, sys; print(round(json.load(open(sys.argv[1]))["compare"]["psnr_db"], 1))' \
    "$sample/lprism-poly-gpu.json")
echo "demo: GPU screenshot $sample/lprism-poly-gpu.png beside the CPU render $sample/lprism-poly.png: PSNR $psnr dB"
