#!/usr/bin/env bash
# run-import-bench.sh [-n RUNS] CASE...
#
# Imports each OpenFOAM case RUNS times (default 5) with tsfsl and with VTK's vtkOpenFOAMReader,
# alternating the two so that machine noise hits both alike, one read per process (peak RSS is
# the reader's own). Then times `tsfsl-stats CASE` (import + checks + statistics) RUNS times.
# Prints a Markdown table of medians (and min-max) and the peer ratio.
# Needs the bench build: cmake --preset bench && cmake --build --preset bench (scripts/setup.sh --bench).
set -euo pipefail
runs=5
if [ "${1:-}" = -n ]; then runs=$2; shift 2; fi
[ $# -gt 0 ] || { echo "usage: $0 [-n RUNS] CASE..." >&2; exit 2; }
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD:-$root/build/bench}   # the bench preset's build tree
bench=$build/bench/tsfsl-bench-import
stats=$build/tools/tsfsl-stats/tsfsl-stats
[ -x "$bench" ] && [ -x "$stats" ] || { echo "build the bench preset first (see $0)" >&2; exit 2; }

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
minmax() { sort -g | awk 'NR==1{lo=$1} {hi=$1} END {printf "%s-%s", lo, hi}'; }
field() { sed -n "s/.*\"$1\": \([0-9.]*\).*/\1/p"; }

echo "| case | reader | cells | wall s, median (min-max) | peak RSS MiB, median | time vs tsfsl | RSS vs tsfsl |"
echo "|---|---|---:|---:|---:|---:|---:|"
for case in "$@"; do
    tmp=$(mktemp -d)
    for ((i = 0; i < runs; i++)); do
        for r in tsfsl vtk-openfoam; do "$bench" --reader $r "$case" >> "$tmp/$r"; done
    done
    t_ref=$(field seconds < "$tmp/tsfsl" | median); m_ref=$(field peakRssKiB < "$tmp/tsfsl" | median)
    for r in tsfsl vtk-openfoam; do
        t=$(field seconds < "$tmp/$r" | median); m=$(field peakRssKiB < "$tmp/$r" | median)
        printf '| %s | %s | %s | %.3f (%s) | %.0f | %.2fx | %.2fx |\n' "$(basename "$case")" "$r" \
            "$(field cells < "$tmp/$r" | head -1)" "$t" "$(field seconds < "$tmp/$r" | minmax)" \
            "$(echo "$m" | awk '{print $1/1024}')" "$(echo "$t $t_ref" | awk '{print $1/$2}')" \
            "$(echo "$m $m_ref" | awk '{print $1/$2}')"
    done
    for ((i = 0; i < runs; i++)); do
        s=$(date +%s.%N); "$stats" "$case" > /dev/null || [ $? -eq 1 ]; e=$(date +%s.%N)
        echo "$s $e" | awk '{print $2-$1}' >> "$tmp/stats"
    done
    printf '| %s | tsfsl-stats (import + checks + stats) | | %.3f (%s) | | | |\n' "$(basename "$case")" \
        "$(median < "$tmp/stats")" "$(minmax < "$tmp/stats")"
    rm -rf "$tmp"
done
