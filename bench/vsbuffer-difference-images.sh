#!/usr/bin/env bash
# vsbuffer-difference-images.sh [--size WxH] [--scale S] OUTDIR FILE.tsfsl ...
#
# The VSBUFFER's error where it shows (docs/benchmarks.md, "The VSBUFFER baseline"): for each
# file, tsfsl-render's colour image and tsfsl-view --engine vsbuffer's of the same default
# options, and their difference amplified S times (bench/image-diff --diff), as
# OUTDIR/vsbuffer-NAME-tsfsl.png, -vsbuffer.png and -diff.png. Prints the PSNR and the
# engine's counts per file.
# Environment: BUILD (default build/release, configured with -DTSFSL_BUILD_BENCH=ON for
# image-diff), GL_RUN (default "xvfb-run -a" without DISPLAY).
set -euo pipefail
size=320x240 scale=4
while [ $# -gt 0 ]; do
    case $1 in
        --size) size=$2; shift 2 ;;
        --scale) scale=$2; shift 2 ;;
        -*) echo "unknown option $1 (see the head of $0)" >&2; exit 2 ;;
        *) break ;;
    esac
done
[ $# -ge 2 ] || { echo "usage: $0 [options] OUTDIR FILE.tsfsl ..." >&2; exit 2; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/lib.sh"
build=${BUILD:-build/release}
render=$build/tools/tsfsl-render/tsfsl-render view=$build/tools/tsfsl-view/tsfsl-view
diff=$build/bench/image-diff
gl=$(gl_runner)
out=$1; shift
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
w=${size%x*} h=${size#*x}
echo "| mesh | cells (not convex) | PSNR dB | pixels off by > 1/255 | segments through non-convex cells | candidates not crossed |"
echo "|---|---|---:|---:|---:|---:|"
for file in "$@"; do
    name=$(basename "$file" .tsfsl)
    "$render" "$file" -o "$out/vsbuffer-$name-tsfsl.png" --width "$w" --height "$h" -q
    $gl "$view" "$file" --engine vsbuffer --screenshot "$out/vsbuffer-$name-vsbuffer.png" \
        --width "$w" --height "$h" -q
    mv "$out/vsbuffer-$name-vsbuffer.json" "$tmp/vs.json"
    rm -f "$out/vsbuffer-$name-tsfsl.json"
    "$diff" "$out/vsbuffer-$name-vsbuffer.png" "$out/vsbuffer-$name-tsfsl.png" \
        --diff "$out/vsbuffer-$name-diff.png" --scale "$scale" >"$tmp/d.json"
    printf '| %s | %s (%s) | %.1f | %s | %s | %s |\n' "$name" "$(jget "$tmp/vs.json" engine.cells)" \
        "$(jget "$tmp/vs.json" engine.non_convex_cells)" "$(jget "$tmp/d.json" psnr_db)" \
        "$(jget "$tmp/d.json" pixels_differing)" \
        "$(jget "$tmp/vs.json" engine.non_convex_segments)" \
        "$(jget "$tmp/vs.json" engine.candidates_not_crossed)"
done
