#!/usr/bin/env bash
# run-render-bench.sh [-n RUNS] [options] INPUT
#
# The rendering benchmark (paper §5.3, Table 2 and Fig. 8; docs/benchmarks.md, "Rendering").
# INPUT is a mesh tsfsl-convert reads (an OpenFOAM case directory, .msh, .vtu, ...) or a .tsfsl
# file (then no conversion is timed, and the peer table needs --vtu).
#
# (a) Accuracy against time, at each --sizes (default 1024x768 and 512x384): tsfsl-render with
#     --sampling cell (the cell field), linear, adaptive (--theta = each --theta-frac times the
#     mean cell size (total volume / cells)^(1/3)), mean-value and mean-value --mv-samples 4 (the
#     point field FIELD_point), each one process with --frames RUNS (time per frame: OUT.json's
#     time.frame_s; rays/s: rays.per_s). Error: image-diff of the PFM against the converged
#     reference, --sampling mean-value --mv-samples REF (default 64), RMSE and max over all
#     channels; the x16 difference images are kept (Fig. 8 style).
# (b) The peer, side by side at the first size, same view, field and transfer function (the
#     peer reads tsfsl-render's OUT.json): tsfsl-render vs vtk-volume-render
#     (vtkUnstructuredGridVolumeRayCastMapper, under xvfb-run), both on all cores, RUNS processes
#     each, alternating, --frames FRAMES each: conversion (tsfsl-convert to .tsfsl / to .vtu),
#     load, prepare (tsfsl-render) or tetrahedralisation (vtkDataSetTriangleFilter), first frame,
#     frame (median of the process's frames after the first), peak RSS (/usr/bin/time), ratios;
#     for the cell field (tsfsl cell sampling vs VTK's homogeneous integrator) and the point field
#     (tsfsl linear vs VTK's default point integrator, pre-integration), and the RMSE between
#     the two images.
#
# Options: -n RUNS (5) | --field NAME (default: the first one-component cell field tsfsl-stats
#   lists) | --sizes "WxH ..." | --theta-frac "F ..." (default "0.5 1 2") | --theta T (absolute,
#   replaces --theta-frac) | --ref-samples K (64) | --frames F (5, table b) | --view "AZ EL ZOOM"
#   | --density D | --colormap NAME | --transfer TF.json | --threads N (default: all cores) |
#   --out DIR (images, JSON; default ./render-bench-NAME) | --vtu FILE (peer input for a .tsfsl
#   INPUT; otherwise converted) | --peer-input vtu|foam (foam: vtkOpenFOAMReader with
#   DecomposePolyhedra on, OpenFOAM cases only) | --no-accuracy | --no-peer
# Environment: BUILD (default build/bench: the bench preset builds tools and benchmarks),
#   CONVERT_ARGS (extra tsfsl-convert arguments, e.g. "--time 0"),
#   RENDER_ARGS (extra tsfsl-render arguments for every run).
# Prints Markdown tables. Short on purpose: every run is one process; nothing is cached between.
set -euo pipefail
runs=5 field='' sizes='1024x768 512x384' theta_fracs='0.5 1 2' theta='' ref_samples=64 frames=5
view='' density='' colormap='' transfer='' threads='' out='' vtu='' peer_input=vtu
accuracy=1 peer=1
while [ $# -gt 0 ]; do
    case $1 in
        -n) runs=$2; shift 2 ;;
        --field) field=$2; shift 2 ;;
        --sizes) sizes=$2; shift 2 ;;
        --theta-frac) theta_fracs=$2; shift 2 ;;
        --theta) theta=$2; shift 2 ;;
        --ref-samples) ref_samples=$2; shift 2 ;;
        --frames) frames=$2; shift 2 ;;
        --view) view=$2; shift 2 ;;
        --density) density=$2; shift 2 ;;
        --colormap) colormap=$2; shift 2 ;;
        --transfer) transfer=$2; shift 2 ;;
        --threads) threads=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        --vtu) vtu=$2; shift 2 ;;
        --peer-input) peer_input=$2; shift 2 ;;
        --no-accuracy) accuracy=0; shift ;;
        --no-peer) peer=0; shift ;;
        -*) echo "unknown option $1 (see the head of $0)" >&2; exit 2 ;;
        *) break ;;
    esac
done
[ $# -eq 1 ] || { echo "usage: $0 [-n RUNS] [options] CASE_DIR_OR_TSFSL (see the head of $0)" >&2; exit 2; }
input=$(realpath "$1")
name=$(basename "${input%.tsfsl}")
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD:-$root/build/bench}
convert=$build/tools/tsfsl-convert/tsfsl-convert
render=$build/tools/tsfsl-render/tsfsl-render
stats=$build/tools/tsfsl-stats/tsfsl-stats
vtkrender=$build/bench/vtk-volume-render
imagediff=$build/bench/image-diff
for exe in "$render" "$imagediff"; do
    [ -x "$exe" ] || { echo "$exe missing: cmake --preset bench && cmake --build --preset bench" >&2; exit 2; }
done
if [ "$peer" = 1 ]; then
    [ -x "$vtkrender" ] || { echo "$vtkrender missing (bench preset)" >&2; exit 2; }
    command -v xvfb-run > /dev/null || { echo "xvfb-run not found (apt-get install xvfb)" >&2; exit 2; }
fi
read -r -a convert_args <<< "${CONVERT_ARGS:-}"
read -r -a render_extra <<< "${RENDER_ARGS:-}"
out=${out:-$PWD/render-bench-$name}
mkdir -p "$out"
out=$(realpath "$out")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

. "$root/bench/lib.sh" # jget, ratio, timed (the median below replaces its own)
median() { sort -g | awk '{a[NR]=$1} END {if (NR == 0) print "nan"; else print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
minmax() { sort -g | awk 'NR==1{lo=$1} {hi=$1} END {printf "%s-%s", lo, hi}'; }

# The .tsfsl file (and, for the peer, the .vtu), and the field.
tsfsl=$input
if [ "${input%.tsfsl}" = "$input" ]; then
    if [ -z "$field" ]; then
        field=$("$stats" "$input" --json "${convert_args[@]}" 2> /dev/null | python3 -c "import json,sys
d=json.load(sys.stdin)
print(next(f['name'] for f in d.get('fields', []) if f['centring'] == 'cell' and f['components'] == 1))" ) ||
            { echo "no one-component cell field in $input: give --field" >&2; exit 2; }
    fi
    tsfsl=$out/$name.tsfsl
    "$convert" "$input" -o "$tsfsl" --overwrite --field "$field" --cell-to-point -q "${convert_args[@]}"
elif [ -z "$field" ]; then
    echo "a .tsfsl input needs --field" >&2; exit 2
fi
pfield=${field}_point

# theta: fractions of the mean cell size, unless given.
thetas=()
if [ -n "$theta" ]; then
    thetas=("$theta")
else
    # (tsfsl-stats exits 1 for a mesh that fails a check, as polyDualMesh meshes do: its JSON
    # still counts)
    h=$({ "$stats" "$input" --json "${convert_args[@]}" 2> /dev/null || true; } | python3 -c "import json,sys
d=json.load(sys.stdin); print((d['totalVolume'] / d['counts']['cells']) ** (1 / 3))") ||
        { echo "cannot get the mean cell size of $input from tsfsl-stats: give --theta" >&2; exit 2; }
    for f in $theta_fracs; do thetas+=("$(awk -v f="$f" -v h="$h" 'BEGIN {printf "%.6g", f * h}')"); done
    echo "mean cell size (total volume / cells)^(1/3) = $h; theta = ${thetas[*]}"
fi

common=()
[ -n "$view" ] && { read -r -a v <<< "$view"; common+=(--view "${v[@]}"); }
[ -n "$density" ] && common+=(--density "$density")
[ -n "$colormap" ] && common+=(--colormap "$colormap")
[ -n "$transfer" ] && common+=(--transfer "$transfer")
[ -n "$threads" ] && common+=(--threads "$threads")
common+=("${render_extra[@]}")
# trender TAG W H FRAMES FIELD SAMPLING-ARGS...: one tsfsl-render process; $out/TAG.{png,pfm,json}
trender() {
    local tag=$1 w=$2 hh=$3 nf=$4 fld=$5; shift 5
    timed "r.$tag" "$render" "$tsfsl" -o "$out/$tag.png" --pfm "$out/$tag.pfm" --field "$fld" \
        --width "$w" --height "$hh" --frames "$nf" -q "${common[@]}" "$@"
}

echo "input: $input; field $field (cell) / $pfield (point); $(nproc) cores; output in $out"
echo

if [ "$accuracy" = 1 ]; then
    for size in $sizes; do
        w=${size%x*} hh=${size#*x}
        ref=ref-$size
        trender "$ref" "$w" "$hh" 1 "$pfield" --sampling mean-value --mv-samples "$ref_samples"
        rows=("cell|$field|--sampling cell" "linear|$pfield|--sampling linear")
        for t in "${thetas[@]}"; do rows+=("adaptive θ=$t|$pfield|--sampling adaptive --theta $t"); done
        rows+=("mean-value|$pfield|--sampling mean-value" "mean-value, 4 samples|$pfield|--sampling mean-value --mv-samples 4")
        echo "### $size, $runs frames per setting; error against mean-value, $ref_samples samples"
        echo
        echo "| sampling | frame s, median | M rays/s | RMSE | max error | pixels differing > 1/255 | difference x16 |"
        echo "|---|---:|---:|---:|---:|---:|---|"
        i=0
        for row in "${rows[@]}"; do
            IFS='|' read -r label fld args <<< "$row"
            read -r -a a <<< "$args"
            tag=a-$size-$i; i=$((i + 1))
            trender "$tag" "$w" "$hh" "$runs" "$fld" "${a[@]}"
            "$imagediff" "$out/$tag.pfm" "$out/$ref.pfm" --diff "$out/$tag-diff16.png" > "$out/$tag-diff.json"
            printf '| %s | %.4f | %.2f | %.5f | %.4f | %s | %s |\n' "$label" \
                "$(jget "$out/$tag.json" time.frame_s)" \
                "$(awk -v r="$(jget "$out/$tag.json" rays.per_s)" 'BEGIN {print r / 1e6}')" \
                "$(jget "$out/$tag-diff.json" rmse.all)" "$(jget "$out/$tag-diff.json" max_abs.all)" \
                "$(jget "$out/$tag-diff.json" pixels_differing)" "$tag-diff16.png"
        done
        printf '| reference (mean-value, %s samples, 1 frame) | %.4f | %.2f | 0 | 0 | 0 | |\n' "$ref_samples" \
            "$(jget "$out/$ref.json" time.frame_s)" \
            "$(awk -v r="$(jget "$out/$ref.json" rays.per_s)" 'BEGIN {print r / 1e6}')"
        echo
    done
fi

[ "$peer" = 1 ] || exit 0
size=${sizes%% *}
w=${size%x*} hh=${size#*x}

# Conversion, RUNS times each, alternating: to .tsfsl (with the point copies) and to .vtu.
havecase=0
[ "${input%.tsfsl}" = "$input" ] && havecase=1
if [ "$havecase" = 1 ]; then
    vtu=${vtu:-$out/$name.vtu}
    for ((i = 0; i < runs; i++)); do
        timed conv.tsfsl "$convert" "$input" -o "$tmp/c.tsfsl" --overwrite --field "$field" --cell-to-point -q "${convert_args[@]}"
        timed conv.vtu "$convert" "$input" -o "$vtu" --overwrite --field "$field" -q "${convert_args[@]}"
    done
    rm -f "$tmp/c.tsfsl"
elif [ -z "$vtu" ]; then
    echo "a .tsfsl input needs --vtu FILE for the peer table" >&2; exit 2
fi
peerin=$vtu
if [ "$peer_input" = foam ]; then
    [ -d "$input" ] || { echo "--peer-input foam needs an OpenFOAM case directory" >&2; exit 2; }
    peerin=$input
fi

echo "### Peer, $size, $runs processes each (alternating), $frames frames per process"
echo
echo "peer input: $peerin ($peer_input)"
echo
echo "| field | renderer | conversion s | load s | prepare / tetrahedralise s | first frame s | frame s | M rays/s | peak RSS MiB | frame vs tsfsl | RSS vs tsfsl | image RMSE vs tsfsl |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for kind in cell point; do
    if [ $kind = cell ]; then fld=$field samp=(--sampling cell); else fld=$pfield samp=(--sampling linear); fi
    for ((i = 0; i < runs; i++)); do
        tag=b-$kind
        trender "$tag" "$w" "$hh" "$frames" "$fld" "${samp[@]}"
        python3 -c "import json,sys; d=json.load(open(sys.argv[1])); t=d['time']
f=t.get('frames_s', [t['frame_s']]); r=sorted(f[1:] or f); n=len(r)
print(t['load_s'], t['prepare_s'], f[0], r[n//2] if n % 2 else (r[n//2-1]+r[n//2])/2)" "$out/$tag.json" >> "$tmp/t.$kind"
        peerargs=(--view "$out/$tag.json" --frames "$frames" --png "$out/vtk-$kind.png" -q)
        [ -n "$threads" ] && peerargs+=(--threads "$threads")
        timed "v.$kind" xvfb-run -a -s "-screen 0 1280x1024x24" "$vtkrender" "$peerin" "${peerargs[@]}"
        cat "$tmp/v.$kind.stdout" >> "$tmp/v.$kind.json"
    done
    cp "$out/b-$kind.json" "$out/b-$kind-last.json"
    tail -n 1 "$tmp/v.$kind.json" > "$out/vtk-$kind.json"
    "$imagediff" "$out/b-$kind.png" "$out/vtk-$kind.png" --diff "$out/vtk-$kind-diff16.png" > "$out/vtk-$kind-diff.json"
    # medians
    tl=$(cut -d' ' -f1 "$tmp/t.$kind" | median); tp=$(cut -d' ' -f2 "$tmp/t.$kind" | median)
    tf1=$(cut -d' ' -f3 "$tmp/t.$kind" | median); tf=$(cut -d' ' -f4 "$tmp/t.$kind" | median)
    tm=$(cut -d' ' -f2 "$tmp/r.b-$kind" | median)
    vfield() { python3 -c "import json,sys
for l in open(sys.argv[1]):
    d=json.loads(l)
    for k in sys.argv[2].split('.'): d=d[k]
    print(d)" "$tmp/v.$kind.json" "$1" | median; }
    vl=$(vfield time.read_s); vt=$(vfield time.tetrahedralize_s); vc=$(vfield time.cell_to_point_s)
    vf1=$(vfield time.first_frame_s); vf=$(vfield time.frame_s)
    vm=$(vfield peak_rss_kib) # its own getrusage: /usr/bin/time would see Xvfb too
    ct=n/a cv=n/a
    if [ "$havecase" = 1 ]; then
        ct=$(cut -d' ' -f1 "$tmp/conv.tsfsl" | median); cv=$(cut -d' ' -f1 "$tmp/conv.vtu" | median)
    fi
    rays=$((w * hh))
    printf '| %s (%s) | tsfsl-render %s | %s | %.3f | %.3f | %.4f | %.4f | %.2f | %.0f | 1.00x | 1.00x | |\n' \
        "$fld" "$kind" "${samp[*]}" "$ct" "$tl" "$tp" "$tf1" "$tf" \
        "$(awk -v r=$rays -v t="$tf" 'BEGIN {print r / t / 1e6}')" "$(awk -v m="$tm" 'BEGIN {print m / 1024}')"
    printf '| %s (%s) | vtk-volume-render, %s, %s threads | %s | %.3f | %.3f%s | %.4f | %.4f | %.2f | %.0f | %s | %s | %.4f |\n' \
        "$fld" "$kind" "$(jget "$out/vtk-$kind.json" integrator)" "$(jget "$out/vtk-$kind.json" threads)" "$cv" "$vl" "$vt" \
        "$(awk -v c="$vc" 'BEGIN {if (c > 0) printf " (+ cell-to-point %.3f)", c}')" "$vf1" "$vf" \
        "$(awk -v r=$rays -v t="$vf" 'BEGIN {print r / t / 1e6}')" "$(awk -v m="$vm" 'BEGIN {print m / 1024}')" \
        "$(ratio "$vf" "$tf")" "$(ratio "$vm" "$tm")" "$(jget "$out/vtk-$kind-diff.json" rmse.all)"
done
echo
echo "tetrahedra made by vtkDataSetTriangleFilter: $(jget "$out/vtk-cell.json" tetrahedra) from $(jget "$out/vtk-cell.json" cells) cells"
if [ "$havecase" = 1 ]; then
    echo "conversion, median (min-max) of $runs: tsfsl $(cut -d' ' -f1 "$tmp/conv.tsfsl" | median) s ($(cut -d' ' -f1 "$tmp/conv.tsfsl" | minmax)), vtu $(cut -d' ' -f1 "$tmp/conv.vtu" | median) s ($(cut -d' ' -f1 "$tmp/conv.vtu" | minmax))"
fi
