#!/usr/bin/env bash
# render-image-set.sh RENDER MESHDIR OUTDIR: 54 renders (colour with cell, linear, mean-value and
# adaptive sampling, thickness, cells; orthographic and perspective; PNG, PFM, JSON) of the
# .tsfsl files MESHDIR/{hex,poly,refined,tet,poly30,poly32}.tsfsl (fields Cx and |C|, see
# docs/benchmarks.md "Face-record codec"), for a before/after comparison with same-outputs.py.
set -euo pipefail
R=$1; M=$2; O=$3; mkdir -p "$O"
r() { # r MESH NAME ARGS...
  local m=$1 n=$2; shift 2
  "$R" "$M/$m.tsfsl" -o "$O/$m-$n.png" --width 160 --height 120 -q --threads 2 "$@"
}
for m in hex poly refined tet poly30 poly32; do
  r $m cell --field Cx --sampling cell --pfm "$O/$m-cell.pfm"
  r $m linear --field Cx --sampling linear --pfm "$O/$m-linear.pfm"
  r $m mv --field Cx --sampling mean-value --pfm "$O/$m-mv.pfm"
  r $m adaptive --field '|C|' --sampling adaptive --theta 0.01
  r $m thick --mode thickness
  r $m cells --mode cells
  r $m persp --field Cx --sampling linear --projection perspective --view 30 20 1.5 --pfm "$O/$m-persp.pfm"
  r $m perspthick --mode thickness --projection perspective --view -40 60 2
  r $m cellsview --mode cells --view 75 -10 3
done
