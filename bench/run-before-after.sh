#!/usr/bin/env bash
# run-before-after.sh [-n RUNS] [--threads N] BEFORE_BUILD CASE...
#
# Import, TSFSL creation and rendering of two builds side by side: BEFORE_BUILD (a build tree of,
# say, the previous commit) and this tree's build (build/release, or BUILD=...), RUNS times each
# (default 5), alternating so that machine noise hits both alike.
#   import, creation: the "read" and "TSFSL creation" seconds `tsfsl-convert CASE -o OUT.tsfsl
#                     --cell-to-point` prints (its own stopwatches: reading the case; sequences, triangulation,
#                     bricking and writing), and the process's wall time;
#   render:           time.frame_s (OUT.json) of `tsfsl-render OUT.tsfsl` 640x480, linear
#                     sampling of the first stored field (a NAME_point copy; thickness when the case has
#                     no field), --threads N (default 1: the least
#                     disturbed by other jobs), both builds rendering the same file.
# Also checks that both builds render the same image (cmp of the PNGs).
# Prints a Markdown table of medians (min-max) and the ratio after / before.
set -euo pipefail
runs=5 threads=1
while [ $# -gt 0 ]; do
    case $1 in
    -n) runs=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    *) break ;;
    esac
done
[ $# -ge 2 ] || { echo "usage: $0 [-n RUNS] [--threads N] BEFORE_BUILD CASE..." >&2; exit 2; }
before=$1; shift
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$root/bench/lib.sh"
after=${BUILD:-$root/build/release}
for b in "$before" "$after"; do
    for t in tsfsl-convert tsfsl-render; do
        [ -x "$b/tools/$t/$t" ] || { echo "$b/tools/$t/$t: not an executable (build it first)" >&2; exit 2; }
    done
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

convert() { # BUILD CASE TAG: appends read, creation and wall seconds to $tmp/TAG.{read,create,wall}
    rm -f "$tmp/out.tsfsl"
    /usr/bin/time -f %e -o "$tmp/time" "$1/tools/tsfsl-convert/tsfsl-convert" "$2" -o "$tmp/out.tsfsl" \
        --cell-to-point > "$tmp/log" || { echo "$1: tsfsl-convert $2 failed" >&2; exit 1; }
    awk '$1 == "read" {print $2}' "$tmp/log" >> "$tmp/$3.read"
    awk '$1 == "TSFSL" && $2 == "creation" {print $3}' "$tmp/log" >> "$tmp/$3.create"
    cat "$tmp/time" >> "$tmp/$3.wall"
}
render() { # BUILD FILE TAG
    "$1/tools/tsfsl-render/tsfsl-render" "$2" -o "$tmp/$3.png" -q --width 640 \
        --height 480 "${look[@]}" --threads "$threads" || { echo "$1: tsfsl-render failed" >&2; exit 1; }
    python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['time']['frame_s'])" "$tmp/$3.json" \
        >> "$tmp/$3.frame"
}
row() { # NAME UNIT FILE-SUFFIX
    local b a
    b=$(mid < "$tmp/b.$3") a=$(mid < "$tmp/a.$3")
    printf '| %s | %s | %s | %s | %s |\n' "$name" "$1 ($2)" "$(median < "$tmp/b.$3")" \
        "$(median < "$tmp/a.$3")" "$(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.3f", a / b}')"
}

echo "| case | measurement | before | after | after / before |"
echo "|---|---|---:|---:|---:|"
for case in "$@"; do
    name=$(basename "$case")
    rm -f "$tmp"/[ab].*
    for ((i = 0; i < runs; ++i)); do
        convert "$before" "$case" b
        convert "$after" "$case" a
    done
    cp "$tmp/out.tsfsl" "$tmp/render.tsfsl" # the after build's file, rendered by both
    look=(--sampling linear) what=linear
    grep -q "fields stored: none" "$tmp/log" && look=(--mode thickness) what=thickness
    for ((i = 0; i < runs; ++i)); do
        render "$before" "$tmp/render.tsfsl" b
        render "$after" "$tmp/render.tsfsl" a
    done
    row import s read
    row creation s create
    row "convert, wall" s wall
    row "render 640x480 $what, ${threads} thread(s)" "s/frame" frame
    cmp -s "$tmp/b.png" "$tmp/a.png" || echo "| $name | **the two renders differ** | | | |"
done
