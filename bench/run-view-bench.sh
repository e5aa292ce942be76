#!/usr/bin/env bash
# run-view-bench.sh [-n RUNS] [--sizes "WxH ..."] [--frames F] [--field NAME] [--sampling S]
#                   FILE.tsfsl ...
#
# The GL viewer against the CPU reference (docs/benchmarks.md, "The GL viewer"): for each file
# and size, RUNS processes of tsfsl-render (all cores) and of tsfsl-view --screenshot (the GL
# renderer the display gives: llvmpipe under xvfb-run here, the GPU's driver elsewhere),
# alternating, each rendering F frames of the same options; a process's frame time is its
# OUT.json time.frame_s (the median of its frames), the table gives the median over processes
# with the range. Also rays/s, the viewer's setup (raster passes) and walk time, the rays entered
# by both, the rays lost, and the PSNR of the viewer's image against tsfsl-render's (--compare,
# float images).
# Environment: BUILD (default build/release), GL_RUN (default "xvfb-run -a" without DISPLAY).
# Prints a Markdown table.
set -euo pipefail
runs=5 sizes='512x384 1024x768' frames=3 field='' sampling=''
while [ $# -gt 0 ]; do
    case $1 in
        -n) runs=$2; shift 2 ;;
        --sizes) sizes=$2; shift 2 ;;
        --frames) frames=$2; shift 2 ;;
        --field) field=$2; shift 2 ;;
        --sampling) sampling=$2; shift 2 ;;
        -*) echo "unknown option $1 (see the head of $0)" >&2; exit 2 ;;
        *) break ;;
    esac
done
[ $# -ge 1 ] || { echo "usage: $0 [options] FILE.tsfsl ..." >&2; exit 2; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/lib.sh"
build=${BUILD:-build/release}
render=$build/tools/tsfsl-render/tsfsl-render view=$build/tools/tsfsl-view/tsfsl-view
gl=$(gl_runner)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
opts=()
[ -z "$field" ] || opts+=(--field "$field")
[ -z "$sampling" ] || opts+=(--sampling "$sampling")
key() { python3 -c 'import json, sys
j = json.load(open(sys.argv[1]))
for k in sys.argv[2:]:
    j = j[k]
print(j)' "$@"; }

echo "| mesh | size | sampling | tsfsl-render s/frame | M rays/s | tsfsl-view s/frame | M rays/s | view setup s | view walk s | view / render | rays entered (both) | lost | PSNR dB |"
echo "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for file in "$@"; do
    for size in $sizes; do
        w=${size%x*} h=${size#*x}
        : >"$tmp/r" ; : >"$tmp/v" ; : >"$tmp/s" ; : >"$tmp/k"
        for ((i = 0; i < runs; ++i)); do
            "$render" "$file" -o "$tmp/cpu.pfm" --width "$w" --height "$h" --frames "$frames" \
                "${opts[@]}" -q
            key "$tmp/cpu.json" time frame_s >>"$tmp/r"
            $gl "$view" "$file" --screenshot "$tmp/gpu.pfm" --width "$w" --height "$h" \
                --frames "$frames" "${opts[@]}" --compare "$tmp/cpu.pfm" -q
            key "$tmp/gpu.json" time frame_s >>"$tmp/v"
            key "$tmp/gpu.json" engine setup_s >>"$tmp/s"
            key "$tmp/gpu.json" engine walk_s >>"$tmp/k"
        done
        rm_=$(mid <"$tmp/r") vm=$(mid <"$tmp/v")
        cast=$(key "$tmp/gpu.json" rays cast)
        ec=$(key "$tmp/cpu.json" rays entered) eg=$(key "$tmp/gpu.json" rays entered)
        lost=$(key "$tmp/gpu.json" rays lost)
        smp=$(key "$tmp/gpu.json" options sampling)
        mode=$(key "$tmp/gpu.json" options mode)
        [ "$mode" = color ] || smp=$mode
        psnr=$(key "$tmp/gpu.json" compare psnr_db)
        entered=$([ "$ec" = "$eg" ] && echo "$eg" || echo "$eg vs $ec")
        printf '| %s | %s | %s | %s | %.3f | %s | %.3f | %.3f | %.3f | %.1f× | %s | %s | %.1f |\n' \
            "$(basename "$file" .tsfsl)" "$size" "$smp" "$(median <"$tmp/r")" \
            "$(awk -v c="$cast" -v t="$rm_" 'BEGIN {print c / t / 1e6}')" "$(median <"$tmp/v")" \
            "$(awk -v c="$cast" -v t="$vm" 'BEGIN {print c / t / 1e6}')" "$(mid <"$tmp/s")" \
            "$(mid <"$tmp/k")" "$(awk -v a="$vm" -v b="$rm_" 'BEGIN {print a / b}')" \
            "$entered" "$lost" "$psnr"
    done
done
