#!/usr/bin/env bash
# run-read-bench.sh [-n RUNS] BEFORE_BUILD INPUT [tsfsl-convert options...]
#
# The import of INPUT by two builds side by side: BEFORE_BUILD (a build tree of, say, the previous
# commit) and this tree's build (build/release, or BUILD=...), RUNS times each (default 5),
# alternating so that machine noise hits both alike. Each run is `tsfsl-convert INPUT OPTIONS
# -o $TMPDIR/read-bench.stl --overwrite`; what counts is its own "read" stopwatch (the import
# alone, not the surface written) and the process's peak RSS. Prints a Markdown table of medians
# (min-max). Choose OPTIONS that keep the output small (e.g. --patch of a small patch).
set -euo pipefail
runs=5
[ "${1:-}" = -n ] && { runs=$2; shift 2; }
[ $# -ge 2 ] || { echo "usage: $0 [-n RUNS] BEFORE_BUILD INPUT [tsfsl-convert options...]" >&2; exit 2; }
before=$1 input=$2; shift 2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
after=${BUILD:-$root/build/release}
out=${TMPDIR:-/tmp}/read-bench.stl
log=$(mktemp)
trap 'rm -f "$log" "$out"' EXIT
for r in $(seq "$runs"); do
    for b in before after; do
        dir=${!b}
        res=$(/usr/bin/time -f "rss %M" "$dir/tools/tsfsl-convert/tsfsl-convert" "$input" "$@" \
              -o "$out" --overwrite 2>&1) || { echo "$res" >&2; exit 1; }
        echo "$b $(echo "$res" | awk '$1=="read"{print $2}') $(echo "$res" | awk '$1=="rss"{print $2}')" >> "$log"
    done
done
python3 - "$log" "$input" <<'PY'
import statistics, sys
rows = {}
for line in open(sys.argv[1]):
    b, s, kib = line.split()
    rows.setdefault(b, []).append((float(s), int(kib)))
print(f"| build | read s, median (min-max) | peak RSS MiB, median | runs |  ({sys.argv[2]})")
print("|---|---:|---:|---:|")
for b in ("before", "after"):
    v = rows[b]
    s = [x[0] for x in v]
    print(f"| {b} | {statistics.median(s):.2f} ({min(s):.2f}-{max(s):.2f}) | "
          f"{statistics.median([x[1] for x in v]) / 1024:.0f} | {len(v)} |")
PY
