#!/usr/bin/env bash
# run-tetra-bench.sh [-n RUNS] [--field NAME] [--size WxH] [--frames F] [--out DIR] CASE_DIR
#
# The tetrahedralisation baselines (issue 14; docs/benchmarks.md, "Tetrahedralisation
# baselines"; paper Table 1 / Fig. 7 style) on an OpenFOAM case with a one-component cell field
# NAME (e.g. OpenFOAM's writeCellCentres Cx; CONVERT_ARGS="--time constant"):
#  (a) per scheme (centroid, minimal, tetgen), RUNS runs each, alternating: tsfsl-convert CASE -o
#      S.vtu --tetrahedralize S --allow-inexact-cells --report S.json: tets, tets per cell, time,
#      peak RSS (/usr/bin/time: the process; TetGen's child processes are not in it), the exact
#      check (negative tets, inexact cells, volume error, overlap), and the volume VTK measures
#      in the .vtu (vtk-tet-volume) against checkMesh's "Total volume"; the peers: VTK's
#      vtkDataSetTriangleFilter on the polyhedral .vtu, and OpenFOAM's foamToVTK -poly-decomp
#      (tets and pyramids), the same columns as far as they exist;
#  (b) memory: bytes per tet and MB of the standard tet mesh (3 doubles per point, 4 ids + 4
#      neighbours per tet, the field), the tet ray caster's prepared data, the .tsfsl file and
#      its prepared data, and VTK's unstructured grid after its triangle filter;
#  (c) frames at --size: tsfsl-render (TSFSL walk) against tsfsl-render --engine tets (each
#      scheme) and vtk-volume-render (VTK's ray caster) on our minimal tets and on its own
#      (triangle filter), cell and linear sampling, RUNS processes each, alternating, --frames F
#      each (frame: median after the first), peak RSS; the image difference of each against the
#      TSFSL walk (image-diff of the PFM, for VTK the PNG).
# Environment: BUILD (default build/bench), CONVERT_ARGS, RENDER_ARGS. Prints Markdown tables.
set -euo pipefail
runs=5 field='' size=1024x768 frames=3 out='' threads=''
while [ $# -gt 0 ]; do
    case $1 in
        -n) runs=$2; shift 2 ;;
        --field) field=$2; shift 2 ;;
        --size) size=$2; shift 2 ;;
        --frames) frames=$2; shift 2 ;;
        --threads) threads=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        -*) echo "unknown option $1 (see the head of $0)" >&2; exit 2 ;;
        *) break ;;
    esac
done
[ $# -eq 1 ] || { echo "usage: $0 [-n RUNS] [options] CASE_DIR (see the head of $0)" >&2; exit 2; }
input=$(realpath "$1")
name=$(basename "$input")
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD:-$root/build/bench}
convert=$build/tools/tsfsl-convert/tsfsl-convert
render=$build/tools/tsfsl-render/tsfsl-render
stats=$build/tools/tsfsl-stats/tsfsl-stats
vtkrender=$build/bench/vtk-volume-render
tetvolume=$build/bench/vtk-tet-volume
imagediff=$build/bench/image-diff
for exe in "$convert" "$render" "$vtkrender" "$tetvolume" "$imagediff"; do
    [ -x "$exe" ] || { echo "$exe missing: cmake --preset bench && cmake --build --preset bench" >&2; exit 2; }
done
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
read -r -a convert_args <<< "${CONVERT_ARGS:-}"
read -r -a render_extra <<< "${RENDER_ARGS:-}"
out=${out:-$PWD/tetra-bench-$name}
mkdir -p "$out"
out=$(realpath "$out")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
[ -n "$field" ] || { echo "give --field NAME (a one-component cell field)" >&2; exit 2; }
pfield=${field}_point
w=${size%x*} h=${size#*x}

. "$root/bench/lib.sh" # jget, ratio, timed (the median below replaces its own)
median() { sort -g | awk '{a[NR]=$1} END {if (NR == 0) print "nan"; else print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
mb() { awk -v b="$1" 'BEGIN {printf "%.1f", b / 1e6}'; }
col() { awk -v c="$2" '{print $c}' "$tmp/$1" | median; }

echo "case: $input; field $field; $(nproc) cores; $runs runs; output in $out"
echo

# The reference volume: OpenFOAM's checkMesh, on a copy of the case (it writes sets).
cp -r "$input" "$tmp/case"
checkMesh -case "$tmp/case" -constant > "$tmp/checkMesh.log" 2>&1 || true
ref=$(sed -n 's/.*Total volume = \([0-9.eE+-]*\)\. .*/\1/p' "$tmp/checkMesh.log" | head -1)
echo "checkMesh total volume: $ref"
poly=$out/$name-poly.vtu tsfsl=$out/$name.tsfsl
"$convert" "$input" -o "$poly" --overwrite --field "$field" -q "${convert_args[@]}"
"$convert" "$input" -o "$tsfsl" --overwrite --field "$field" --cell-to-point -q "${convert_args[@]}"
cells=$("$stats" "$tsfsl" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['cells'])")
verr() { awk -v v="$1" -v r="$ref" 'BEGIN {d = (v - r) / r; printf "%+.2e", d}'; }

# ---- (a) tetrahedralisation -----------------------------------------------------------------
schemes='centroid minimal tetgen'
for ((i = 0; i < runs; i++)); do
    for s in $schemes; do
        timed "tet.$s" "$convert" "$input" -o "$out/$s.vtu" --overwrite --field "$field" \
            --cell-to-point --tetrahedralize "$s" --allow-inexact-cells --report "$out/$s.json" -q \
            "${convert_args[@]}"
        cp "$out/$s.json" "$tmp/tet.$s.$i.json"
        jget "$out/$s.json" tetrahedralization.seconds >> "$tmp/tet.$s.seconds"
    done
    timed vtkfilter "$tetvolume" "$poly" --triangle-filter
    jget "$tmp/vtkfilter.stdout" filter_s >> "$tmp/vtkfilter.seconds"
    rm -rf "$tmp/case/VTK"
    timed polydecomp foamToVTK -case "$tmp/case" -poly-decomp -constant -noZero
done
polyvtu=$(find "$tmp/case/VTK" -name internal.vtu | head -1)
"$tetvolume" "$polyvtu" > "$tmp/polydecomp.volume"
cp "$polyvtu" "$out/$name-poly-decomp.vtu"

echo
echo "### (a) Tetrahedralisation, $cells cells; medians of $runs runs"
echo
echo "| scheme | tets | tets/cell | time s | peak RSS MiB | negative tets | inexact cells | volume error: exact check | volume vs checkMesh (VTK measures the .vtu) | overlap (Σ\\|V\\| − V) / V |"
echo "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for s in $schemes; do
    j=$out/$s.json
    "$tetvolume" "$out/$s.vtu" > "$tmp/$s.volume"
    printf '| %s | %s | %.2f | %.3f | %.0f | %s | %s | %.1e | %s | %.1e |\n' "$s" \
        "$(jget "$j" tetrahedralization.tets)" "$(jget "$j" tetrahedralization.tets_per_cell)" \
        "$(median < "$tmp/tet.$s.seconds")" "$(awk -v k="$(col "tet.$s" 2)" 'BEGIN {print k / 1024}')" \
        "$(jget "$j" tetrahedralization.check.negative_tets)" \
        "$(python3 -c "import json; print(len(json.load(open('$j'))['tetrahedralization']['inexact_cells']))")" \
        "$(jget "$j" tetrahedralization.check.volume_error)" \
        "$(verr "$(jget "$tmp/$s.volume" volume)")" \
        "$(jget "$j" tetrahedralization.check.overlap_error)"
done
printf '| VTK vtkDataSetTriangleFilter | %s | %.2f | %.3f | %.0f | %s | (not checked) | | %s | %.1e |\n' \
    "$(jget "$tmp/vtkfilter.stdout" cells)" \
    "$(awk -v t="$(jget "$tmp/vtkfilter.stdout" cells)" -v c="$cells" 'BEGIN {print t / c}')" \
    "$(median < "$tmp/vtkfilter.seconds")" "$(awk -v k="$(col vtkfilter 2)" 'BEGIN {print k / 1024}')" \
    "$(jget "$tmp/vtkfilter.stdout" negative_cells)" "$(verr "$(jget "$tmp/vtkfilter.stdout" volume)")" \
    "$(awk -v a="$(jget "$tmp/vtkfilter.stdout" absolute_volume)" -v r="$ref" 'BEGIN {print (a - r) / r}')"
printf '| OpenFOAM foamToVTK -poly-decomp (tets + pyramids) | %s | %.2f | %.3f (whole export) | %.0f | %s | (not checked) | | %s | %.1e |\n' \
    "$(jget "$tmp/polydecomp.volume" cells)" \
    "$(awk -v t="$(jget "$tmp/polydecomp.volume" cells)" -v c="$cells" 'BEGIN {print t / c}')" \
    "$(col polydecomp 1)" "$(awk -v k="$(col polydecomp 2)" 'BEGIN {print k / 1024}')" \
    "$(jget "$tmp/polydecomp.volume" negative_cells)" "$(verr "$(jget "$tmp/polydecomp.volume" volume)")" \
    "$(awk -v a="$(jget "$tmp/polydecomp.volume" absolute_volume)" -v r="$ref" 'BEGIN {print (a - r) / r}')"
echo
echo "(time: tsfsl-convert's report, tetrahedralisation alone; VTK: the filter alone; OpenFOAM:"
echo "foamToVTK's whole run. Peak RSS: the whole process, reading and writing included.)"

# ---- (c) frames, and (b) memory from the same runs --------------------------------------------
common=(--width "$w" --height "$h" --frames "$frames" -q "${render_extra[@]}")
[ -n "$threads" ] && common+=(--threads "$threads")
# rows: tag|field|renderer args
rows=("tsfsl-cell|$field|--sampling cell" "tsfsl-linear|$pfield|--sampling linear")
for s in $schemes; do
    rows+=("tets-$s-cell|$field|--sampling cell --engine tets --tet-scheme $s"
           "tets-$s-linear|$pfield|--sampling linear --engine tets --tet-scheme $s")
done
for ((i = 0; i < runs; i++)); do
    for row in "${rows[@]}"; do
        IFS='|' read -r tag fld args <<< "$row"
        read -r -a a <<< "$args"
        timed "r.$tag" "$render" "$tsfsl" -o "$out/$tag.png" --pfm "$out/$tag.pfm" --field "$fld" \
            "${common[@]}" "${a[@]}"
        jget "$out/$tag.json" time.frame_s >> "$tmp/r.$tag.frame"
    done
    for v in "minimal|$out/minimal.vtu" "own|$poly"; do
        IFS='|' read -r vt vin <<< "$v"
        for fs in "cell|tsfsl-cell" "linear|tsfsl-linear"; do
            IFS='|' read -r kind ref_tag <<< "$fs"
            timed "vtk.$vt.$kind" xvfb-run -a "$vtkrender" "$vin" --view "$out/$ref_tag.json" \
                --png "$out/vtk-$vt-$kind.png" --frames "$frames"
            jget "$tmp/vtk.$vt.$kind.stdout" time.frame_s >> "$tmp/vtk.$vt.$kind.frame"
        done
    done
done

echo
echo "### (b) Memory"
echo
echo "| representation | tets | MB | bytes/tet |"
echo "|---|---:|---:|---:|"
tbytes=$(jget "$out/tsfsl-cell.json" memory.file_bytes)
tprep=$(jget "$out/tsfsl-cell.json" memory.prepared_bytes)
etets=$("$stats" "$tsfsl" --json | python3 -c "import json,sys; print(json.load(sys.stdin)['equivalentTetrahedra'])")
printf '| TSFSL file (.tsfsl, the paper'"'"'s equivalent tets) | %s | %s | %.1f |\n' "$etets" "$(mb "$tbytes")" "$(awk -v b="$tbytes" -v t="$etets" 'BEGIN {print b / t}')"
printf '| TSFSL file + tsfsl-render'"'"'s prepared data | %s | %s | %.1f |\n' "$etets" "$(mb $((tbytes + tprep)))" "$(awk -v b=$((tbytes + tprep)) -v t="$etets" 'BEGIN {print b / t}')"
for s in $schemes; do
    j=$out/tets-$s-cell.json
    nt=$(jget "$j" engine.tets.tets)
    sb=$(jget "$j" engine.tets.standard_bytes) pb=$(jget "$j" engine.tets.prepared_bytes)
    printf '| %s tets: standard tet mesh | %s | %s | %.1f |\n' "$s" "$nt" "$(mb "$sb")" "$(awk -v b="$sb" -v t="$nt" 'BEGIN {print b / t}')"
    printf '| %s tets: the tet ray caster'"'"'s | %s | %s | %.1f |\n' "$s" "$nt" "$(mb "$pb")" "$(awk -v b="$pb" -v t="$nt" 'BEGIN {print b / t}')"
done
vb=$(jget "$tmp/vtkfilter.stdout" grid_bytes) vt=$(jget "$tmp/vtkfilter.stdout" cells)
printf '| VTK unstructured grid after vtkDataSetTriangleFilter | %s | %s | %.1f |\n' "$vt" "$(mb "$vb")" "$(awk -v b="$vb" -v t="$vt" 'BEGIN {print b / t}')"

echo
echo "### (c) Frames at $size; medians of $runs processes, $frames frames each"
echo
echo "| renderer | sampling | frame s | M rays/s | peak RSS MiB | frame vs TSFSL | RSS vs TSFSL | RMSE vs TSFSL | max vs TSFSL |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---:|"
for kind in cell linear; do
    base=$(median < "$tmp/r.tsfsl-$kind.frame") baserss=$(col "r.tsfsl-$kind" 2)
    for tag in tsfsl-$kind tets-centroid-$kind tets-minimal-$kind tets-tetgen-$kind; do
        f=$(median < "$tmp/r.$tag.frame") rss=$(col "r.$tag" 2)
        "$imagediff" "$out/$tag.pfm" "$out/tsfsl-$kind.pfm" > "$tmp/d.json"
        printf '| %s | %s | %.3f | %.2f | %.0f | %s | %s | %.2e | %.2e |\n' "tsfsl-render ${tag%-$kind}" "$kind" "$f" \
            "$(awk -v r="$(jget "$out/$tag.json" rays.per_s)" 'BEGIN {print r / 1e6}')" \
            "$(awk -v k="$rss" 'BEGIN {print k / 1024}')" "$(ratio "$f" "$base")" "$(ratio "$rss" "$baserss")" \
            "$(jget "$tmp/d.json" rmse.all)" "$(jget "$tmp/d.json" max_abs.all)"
    done
    for vt in minimal own; do
        f=$(median < "$tmp/vtk.$vt.$kind.frame") rss=$(col "vtk.$vt.$kind" 2)
        "$imagediff" "$out/vtk-$vt-$kind.png" "$out/tsfsl-$kind.png" > "$tmp/d.json"
        printf '| %s | %s | %.3f | %.2f | %.0f | %s | %s | %.2e | %.2e |\n' \
            "vtk-volume-render on $( [ $vt = own ] && echo "its own tets (triangle filter)" || echo "our minimal tets")" \
            "$kind" "$f" "$(awk -v r="$(jget "$tmp/vtk.$vt.$kind.stdout" rays_per_s)" 'BEGIN {print r / 1e6}')" \
            "$(awk -v k="$rss" 'BEGIN {print k / 1024}')" "$(ratio "$f" "$base")" "$(ratio "$rss" "$baserss")" \
            "$(jget "$tmp/d.json" rmse.all)" "$(jget "$tmp/d.json" max_abs.all)"
    done
done
echo
echo "(RMSE and max over all channels in [0, 1]: float images for tsfsl-render, 8-bit for VTK.)"
