#!/usr/bin/env bash
# make-scene-cases.sh CORPUS_DIR OUT_DIR: corpus meshes with fields a real solver computed, for
# the scene benchmark (run-scene-bench.sh; docs/benchmarks.md, "Scenes and effects"):
#  flange-T   flange-poly-20k (21 203 polyhedra) with OpenFOAM's laplacianFoam/flange tutorial:
#             T = 273 K on patch1, 573 K on patch3, zero gradient elsewhere (the tutorial's
#             patch2 and patch4; the corpus numbers the STL's regions from 0), DT 4e-3 m^2/s
#             (the tutorial's 100x, so that the heat spreads in a short run), 0.5 s in 100
#             steps; OUT_DIR/flange-T.tsfsl with T and T_point
#  elbow-pU   the elbow (918 cells, 2D, one cell thick) with icoFoam as its tutorial runs it,
#             2 s of the tutorial's 10 (40 steps); OUT_DIR/elbow-pU.tsfsl with p, |U| (and
#             their _point copies)
# Needs OpenFOAM's laplacianFoam and icoFoam (Debian's openfoam) and the built tsfsl-convert.
# Environment: BUILD (default build/bench).
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 CORPUS_DIR OUT_DIR" >&2; exit 2; }
corpus=$(realpath "$1")
mkdir -p "$2"
out=$(realpath "$2")
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
convert=$root/${BUILD:-build/bench}/tools/tsfsl-convert/tsfsl-convert
examples=/usr/share/doc/openfoam-examples/examples
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
command -v laplacianFoam > /dev/null && command -v icoFoam > /dev/null ||
    { echo "$0: needs OpenFOAM's laplacianFoam and icoFoam (apt install openfoam)" >&2; exit 2; }
[ -x "$convert" ] || { echo "$0: build $convert first" >&2; exit 2; }

# ---- flange-T: laplacianFoam ---------------------------------------------------------------
rm -rf "$out/flange-T"
mkdir -p "$out/flange-T"
tar xzf "$corpus/flange-poly-20k.tar.gz" -C "$out/flange-T" --strip-components=1
case=$out/flange-T
tutorial=$examples/basic/laplacianFoam/flange
mkdir -p "$case/0"
cp "$tutorial/system/fvSchemes" "$tutorial/system/fvSolution" "$case/system/"
sed -e 's/^endTime .*/endTime         0.5;/' -e 's/^writeInterval .*/writeInterval   0.5;/' \
    "$tutorial/system/controlDict" > "$case/system/controlDict"
sed -e 's/^DT .*/DT              DT [0 2 -1 0 0 0 0] 4e-03;/' \
    "$tutorial/constant/transportProperties" > "$case/constant/transportProperties"
grep -q '4e-03' "$case/constant/transportProperties" ||
    { echo "$0: could not set DT in transportProperties" >&2; exit 1; }
cat > "$case/0/T" << 'EOF'
FoamFile
{
    version     2.0;
    format      ascii;
    class       volScalarField;
    object      T;
}
dimensions      [0 0 0 1 0 0 0];
internalField   uniform 273;
boundaryField
{
    patch0 { type zeroGradient; }
    patch1 { type fixedValue; value uniform 273; }
    patch2 { type zeroGradient; }
    patch3 { type fixedValue; value uniform 573; }
}
EOF
(cd "$case" && laplacianFoam > log.laplacianFoam 2>&1) ||
    { echo "$0: laplacianFoam failed (see $case/log.laplacianFoam)" >&2; exit 1; }
"$convert" "$case" -o "$out/flange-T.tsfsl" --field T --cell-to-point --overwrite -q

# ---- elbow-pU: icoFoam ---------------------------------------------------------------------
rm -rf "$out/elbow-pU"
mkdir -p "$out/elbow-pU"
tar xzf "$corpus/elbow.tar.gz" -C "$out/elbow-pU" --strip-components=1
case=$out/elbow-pU
sed -i -e 's/^endTime .*/endTime         2;/' -e 's/^writeInterval .*/writeInterval   40;/' \
    "$case/system/controlDict"
(cd "$case" && icoFoam > log.icoFoam 2>&1) ||
    { echo "$0: icoFoam failed (see $case/log.icoFoam)" >&2; exit 1; }
"$convert" "$case" -o "$out/elbow-pU.tsfsl" --field p --field U --magnitude --cell-to-point --overwrite -q
echo "wrote $out/flange-T.tsfsl and $out/elbow-pU.tsfsl"
