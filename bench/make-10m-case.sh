#!/usr/bin/env bash
# The 10M-cell general polyhedral case of issue 19, made with stock OpenFOAM tools only: COPIES
# translated copies of the corpus's flange-poly-1500k (TetGen -> tetgenToFoam -> polyDualMesh,
# ../shared/corpus/recipe.sh with LARGE=1), side by side along x, joined by mergeMeshes into one
# binary case. polyDualMesh itself cannot make 10M cells here: on the TetGen mesh it would need more
# than the 24 GiB of this machine.
#
#   bench/make-10m-case.sh SRC_CASE OUT_CASE [COPIES]     (COPIES: 7, 10.5M cells)
#
# SRC_CASE: flange-poly-1500k (any OpenFOAM case with system/controlDict). Logs: OUT_CASE/log.*.
set -euo pipefail
src=$(realpath "$1")
out=$(realpath -m "$2")
copies=${3:-7}
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
[ -e "$out" ] && { echo "$out exists" >&2; exit 2; }
work=$(mktemp -d "${out}.work.XXXX")
trap 'rm -rf "$work"' EXIT

# x extent of the source, from its points (OpenFOAM's own bounding box, checkMesh's first line)
checkMesh -case "$src" -constant -time constant -noTopology -noZero > "$work/log.checkMesh" 2>&1 || true
bb=$(grep -m1 "Overall domain bounding box" "$work/log.checkMesh" | tr -d '()' | awk '{print $5, $8}')
read -r xlo xhi <<< "$bb"
step=$(python3 -c "print(1.1 * ($xhi - $xlo))")
echo "copies: $copies, x step $step"

# one binary copy of the mesh and its controlDict
base="$work/base"
mkdir -p "$base/constant" "$base/system"
cp -r "$src/constant/polyMesh" "$base/constant/"
rm -f "$base/constant/polyMesh/"*Zones
cp "$src/system/controlDict" "$base/system/"
[ -f "$src/system/fvSchemes" ] && cp "$src/system/fvSchemes" "$src/system/fvSolution" "$base/system/" || true
sed -i -E 's/^(\s*writeFormat\s+)\w+;/\1binary;/' "$base/system/controlDict"
grep -q writeFormat "$base/system/controlDict" || echo "writeFormat binary;" >> "$base/system/controlDict"
foamFormatConvert -case "$base" -constant > "$out.log.foamFormatConvert" 2>&1

mv "$base" "$work/copy0"
for i in $(seq 1 $((copies - 1))); do
    cp -r "$work/copy0" "$work/copy$i"
    dx=$(python3 -c "print($i * $step)")
    transformPoints -case "$work/copy$i" -translate "($dx 0 0)" > "$work/log.transformPoints.$i" 2>&1
done
for i in $(seq 1 $((copies - 1))); do
    echo "merging copy $i"
    /usr/bin/time -v mergeMeshes -overwrite "$work/copy0" "$work/copy$i" \
        > "$work/log.mergeMeshes.$i" 2>&1
    rm -rf "$work/copy$i"
done
mv "$work/copy0" "$out"
mv "$work"/log.* "$out.log.foamFormatConvert" "$out/" 2>/dev/null || true
checkMesh -case "$out" -constant -time constant > "$out/log.checkMesh.merged" 2>&1 || true
grep -E "cells:|faces:|points:" "$out/log.checkMesh.merged" | head -3
