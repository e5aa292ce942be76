#!/usr/bin/env bash
# run-quality-bench.sh [-n RUNS] CASE...
#
# checkMesh's quality report, ours against OpenFOAM's: for each OpenFOAM CASE, RUNS times
# (default 5), alternating, `tsfsl-stats CASE --json` and OpenFOAM's `checkMesh -case CASE`, then
# the same with --all-checks and checkMesh -allGeometry. Prints a Markdown table of medians (and
# min-max): tsfsl-stats's quality pass alone (timeSeconds.quality: the figures and the verdict,
# from the geometry the checks computed), its read + checks + statistics + quality (the phases it
# times), its whole process wall time, and checkMesh's whole process wall time (it reads the
# mesh, computes the geometry, runs its topology and geometry checks and writes the sets of
# offending faces and cells: everything tsfsl-stats does). Checks that both verdicts agree.
# Needs OpenFOAM (/usr/share/openfoam) and a release build (BUILD, default build/release).
set -o pipefail
runs=5
[ "${1:-}" = -n ] && { runs=$2; shift 2; }
[ $# -gt 0 ] || { echo "usage: $0 [-n RUNS] CASE..." >&2; exit 2; }
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
stats=${BUILD:-$root/build/release}/tools/tsfsl-stats/tsfsl-stats
[ -x "$stats" ] || { echo "build tsfsl-stats first: cmake --build --preset release" >&2; exit 2; }
# shellcheck disable=SC1091
source /usr/share/openfoam/etc/bashrc >/dev/null 2>&1 || true # (before set -u: it reads unset variables)
set -u
command -v checkMesh >/dev/null || { echo "checkMesh not found (OpenFOAM)" >&2; exit 2; }

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
stat() { printf "%.3f (%s)" "$(median < "$1")" "$(sort -g "$1" | awk 'NR==1{lo=$1} {hi=$1} END {printf "%.3f-%.3f", lo, hi}')"; }
now() { date +%s.%N; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "| case | cells | mode | tsfsl-stats quality pass s | tsfsl-stats phases s | tsfsl-stats process s | checkMesh process s | checkMesh / tsfsl-stats | verdict |"
echo "|---|---:|---|---:|---:|---:|---:|---:|---|"
for case in "$@"; do
    for mode in plain all; do
        flag= foamFlag=
        [ $mode = all ] && flag=--all-checks foamFlag=-allGeometry
        : > "$tmp/q"; : > "$tmp/p"; : > "$tmp/w"; : > "$tmp/f"
        for ((i = 0; i < runs; ++i)); do
            t0=$(now)
            "$stats" "$case" --json $flag > "$tmp/json"
            t1=$(now)
            echo "$t1 - $t0" | bc -l >> "$tmp/w"
            python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['timeSeconds']; print(t['quality']); print(sum(t.values()), file=sys.stderr)" \
                "$tmp/json" >> "$tmp/q" 2>> "$tmp/p"
            t0=$(now)
            checkMesh -case "$case" $foamFlag > "$tmp/log" 2>&1
            t1=$(now)
            echo "$t1 - $t0" | bc -l >> "$tmp/f"
        done
        rm -rf "$case/constant/polyMesh/sets" "$case/constant/cellToRegion"
        ours=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['quality']['verdict'])" "$tmp/json")
        foam=$(grep -E '^(Mesh OK\.|Failed [0-9]+ mesh checks\.)' "$tmp/log")
        [ "$ours" = "$foam" ] || echo "verdicts differ on $case ($mode): tsfsl-stats '$ours', checkMesh '$foam'" >&2
        cells=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['counts']['cells'])" "$tmp/json")
        ratio=$(echo "$(median < "$tmp/f") / $(median < "$tmp/w")" | bc -l)
        printf "| %s | %s | %s | %s | %s | %s | %s | %.1fx | %s |\n" "$(basename "$case")" "$cells" \
            "${foamFlag:-plain}" "$(stat "$tmp/q")" "$(stat "$tmp/p")" "$(stat "$tmp/w")" \
            "$(stat "$tmp/f")" "$ratio" "$ours"
    done
done
