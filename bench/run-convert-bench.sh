#!/usr/bin/env bash
# run-convert-bench.sh [-n RUNS] BEFORE_CONVERT CASE_DIR...
#
# Whole-process time of two tsfsl-convert builds converting each case to .tsfsl and to a new
# OpenFOAM case: BEFORE_CONVERT (say a build of the previous commit) and this tree's build
# (build/release, or BUILD=...), RUNS times each (default 5), alternating so that machine noise
# hits both alike. Each output is removed before each run (tsfsl-convert keeps an existing
# output, and the build before may not know --overwrite). Prints a Markdown table of medians
# (min-max) and the ratio after / before.
set -euo pipefail
runs=5
[ "${1:-}" = -n ] && { runs=$2; shift 2; }
[ $# -ge 2 ] || { echo "usage: $0 [-n RUNS] BEFORE_CONVERT CASE_DIR..." >&2; exit 2; }
before=$1; shift
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$root/bench/lib.sh"
after=${BUILD:-$root/build/release}/tools/tsfsl-convert/tsfsl-convert
for exe in "$before" "$after"; do
    [ -x "$exe" ] || { echo "$exe: not an executable (build it first)" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

seconds() { # EXE CASE OUT: wall seconds of one conversion
    rm -rf "$3"
    /usr/bin/time -f %e -o "$tmp/time" "$1" "$2" -o "$3" -q || { echo "$1 $2 -o $3 failed" >&2; exit 1; }
    cat "$tmp/time"
}

echo "| case | output | before (s) | after (s) | after / before |"
echo "|---|---|---:|---:|---:|"
for case in "$@"; do
    for kind in tsfsl case; do
        out=$tmp/out; [ $kind = tsfsl ] && out=$tmp/out.tsfsl
        : > "$tmp/b" && : > "$tmp/a"
        for ((i = 0; i < runs; ++i)); do
            seconds "$before" "$case" "$out" >> "$tmp/b"
            seconds "$after" "$case" "$out" >> "$tmp/a"
        done
        echo "| $(basename "$case") | $kind | $(median < "$tmp/b") | $(median < "$tmp/a") |" \
             "$(awk -v a="$(mid < "$tmp/a")" -v b="$(mid < "$tmp/b")" 'BEGIN {printf "%.2f", a / b}') |"
    done
done
