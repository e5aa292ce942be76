#!/usr/bin/env bash
# run-speed-bench.sh [-n RUNS] [--threads N] [--size WxH] [--frames F] BEFORE_BUILD FILE.tsfsl SETTING...
#
# Render speed of two builds side by side (docs/benchmarks.md, "Render speed"): BEFORE_BUILD (a
# build tree of, say, the previous commit) and this tree's build (build/release, or BUILD=...),
# RUNS processes each (default 5), alternating so that machine noise hits both alike, each
# `tsfsl-render FILE -o OUT.png [--pfm OUT.pfm] --frames F --width W --height H` plus the SETTING's
# arguments. A SETTING is one word, its arguments joined by commas, e.g. "--mode,thickness" or
# "--field,T_point,--sampling,mean-value".
# Per build and setting, medians over the processes of: time.load_s, time.prepare_s,
# time.frame_s (each process's median frame), rays/s per core (rays cast / frame / threads),
# ns per cell step and core (frame × threads / steps: ray setup, misses and every per-frame cost
# included); then the ratio before / after, and image-diff of the two builds' last images (the
# float images in color mode, the PNGs of thickness and cell images; RMSE, max, PSNR: the same
# picture?).
# Prints a Markdown table.
set -euo pipefail
runs=5 threads=$(nproc) size=1024x768 frames=1
while [ $# -gt 0 ]; do
    case $1 in
    -n) runs=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    -*) echo "unknown option $1 (see the head of $0)" >&2; exit 2 ;;
    *) break ;;
    esac
done
[ $# -ge 3 ] || { echo "usage: $0 [-n RUNS] [--threads N] [--size WxH] [--frames F] BEFORE_BUILD FILE.tsfsl SETTING..." >&2; exit 2; }
before=$1 file=$2; shift 2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$root/bench/lib.sh"
after=${BUILD:-$root/build/release}
diff=$after/bench/image-diff
for b in "$before" "$after"; do
    [ -x "$b/tools/tsfsl-render/tsfsl-render" ] ||
        { echo "$b/tools/tsfsl-render/tsfsl-render: not an executable (build it first)" >&2; exit 2; }
done
[ -x "$diff" ] || { echo "$diff: not an executable (build the bench targets)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
w=${size%x*} h=${size#*x}

echo "| setting | build | load s | prepare s | frame s | rays/s per core | ns per step and core | frame before / after | image RMSE, max, PSNR |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---|"
for setting in "$@"; do
    IFS=, read -r -a args <<< "$setting"
    # the float image in color mode; thickness and cell images are compared as their PNGs
    img=pfm extra=()
    case ",$setting," in *,--mode,thickness,* | *,--mode,cells,*) img=png ;; esac
    for tag in before after; do : > "$tmp/$tag.load"; : > "$tmp/$tag.prep"; : > "$tmp/$tag.frame"; : > "$tmp/$tag.rays"; : > "$tmp/$tag.ns"; done
    for ((i = 0; i < runs; i++)); do
        for tag in before after; do
            b=$before; [ $tag = after ] && b=$after
            [ $img = pfm ] && extra=(--pfm "$tmp/$tag.pfm")
            "$b/tools/tsfsl-render/tsfsl-render" "$file" -o "$tmp/$tag.png" "${extra[@]}" -q \
                --threads "$threads" --width "$w" --height "$h" --frames "$frames" "${args[@]}" ||
                [ $? -eq 4 ] # (lost rays: reported in the JSON, timed all the same)
            j=$tmp/$tag.json
            jget "$j" time.load_s >> "$tmp/$tag.load"
            jget "$j" time.prepare_s >> "$tmp/$tag.prep"
            f=$(jget "$j" time.frame_s)
            echo "$f" >> "$tmp/$tag.frame"
            awk -v c="$(jget "$j" rays.cast)" -v f="$f" -v t="$threads" 'BEGIN {printf "%.0f\n", (c / f / t)}' >> "$tmp/$tag.rays"
            awk -v s="$(jget "$j" rays.steps)" -v f="$f" -v t="$threads" 'BEGIN {printf "%.1f\n", (s > 0 ? f * t / s * 1e9 : 0)}' >> "$tmp/$tag.ns"
        done
    done
    "$diff" "$tmp/before.$img" "$tmp/after.$img" > "$tmp/diff.json" 2>/dev/null || true
    image=$(python3 -c "import json,sys
d=json.load(open(sys.argv[1])); p=d['psnr_db']
print('%.2g, %.2g, %s' % (d['rmse']['all'], d['max_abs']['all'], 'identical' if p is None else '%.1f dB' % p))" "$tmp/diff.json" 2>/dev/null || echo "n/a")
    fb=$(mid < "$tmp/before.frame") fa=$(mid < "$tmp/after.frame")
    for tag in before after; do
        r=; [ $tag = after ] && r=$(ratio "$fb" "$fa")
        im=; [ $tag = after ] && im=$image
        echo "| \`${setting//,/ }\` | $tag | $(median < "$tmp/$tag.load") | $(median < "$tmp/$tag.prep") | $(median < "$tmp/$tag.frame") | $(mid < "$tmp/$tag.rays") | $(mid < "$tmp/$tag.ns") | $r | $im |"
    done
done
