#!/usr/bin/env bash
# run-vtu-bench.sh [-n RUNS] BEFORE_CONVERT CASE_DIR...
#
# VTU write time of two tsfsl-convert builds on each case: BEFORE_CONVERT (say a build of the
# previous commit) writing CASE -> .vtu, and this tree's build (build/release, or BUILD=...)
# writing .vtu and .vtm, RUNS times each (default 5), alternating so that machine noise hits all
# alike. The time is tsfsl-convert's own "wrote ... in T s" (the write alone, the read excluded).
# Prints a Markdown table of medians (min-max) and the file sizes.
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

writeSeconds() { # EXE CASE OUT: the write time tsfsl-convert reports (OUT is removed first:
    # tsfsl-convert keeps an existing output, and the build before may not know --overwrite)
    rm -rf "$3" "${3%.*}"
    "$1" "$2" -o "$3" 2>/dev/null | sed -n 's/.* wrote .* in \([0-9.]*\) s$/\1/p'
}
bytes() { du -sb "$@" | awk '{s += $1} END {printf "%.1f", s / 1e6}'; }

echo "| case | cells | before: .vtu (s) | after: .vtu (s) | after: .vtm (s) | .vtu MB before / after |"
echo "|---|---|---|---|---|---|"
for case in "$@"; do
    : > "$tmp/b" && : > "$tmp/a" && : > "$tmp/m"
    for ((i = 0; i < runs; ++i)); do
        writeSeconds "$before" "$case" "$tmp/before.vtu" >> "$tmp/b"
        writeSeconds "$after" "$case" "$tmp/after.vtu" >> "$tmp/a"
        writeSeconds "$after" "$case" "$tmp/after.vtm" >> "$tmp/m"
    done
    cells=$("$after" "$case" -o "$tmp/after.vtu" --overwrite 2>/dev/null | sed -n 's/.*: \([0-9]*\) cells,.*/\1/p')
    echo "| $(basename "$case") | $cells | $(median < "$tmp/b") | $(median < "$tmp/a") |" \
         "$(median < "$tmp/m") | $(bytes "$tmp/before.vtu") / $(bytes "$tmp/after.vtu") |"
done
