#!/usr/bin/env bash
# run-parallel-bench.sh [-n RUNS] [-r "1 2 4"] CASE OUT_DIR
#
# The distributed build against the serial one, side by side (issue 19): CASE is an OpenFOAM case
# decomposed by decomposePar (CASE/processor*/, the whole mesh in CASE/constant/polyMesh). Each
# run converts the whole case serially (tsfsl-convert CASE) and the decomposition with
# `mpirun -np N tsfsl-convert CASE --parallel` for each N, alternating, RUNS times (default 5).
# Prints Markdown tables of medians (min-max): wall time and peak RSS of the serial process; per N
# the wall time of mpirun, and per rank its stages (read, regions, exchange, build, write) and
# peak RSS, from the --report JSON. The last run's files are left in OUT_DIR.
set -euo pipefail
runs=5 ranks="1 2 4"
while [ $# -gt 0 ]; do
    case $1 in
    -n) runs=$2; shift 2 ;;
    -r) ranks=$2; shift 2 ;;
    *) break ;;
    esac
done
[ $# -eq 2 ] || { echo "usage: $0 [-n RUNS] [-r \"1 2 4\"] CASE OUT_DIR" >&2; exit 2; }
case_dir=$1 out=$2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
convert=${BUILD:-$root/build/release}/tools/tsfsl-convert/tsfsl-convert
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mkdir -p "$out"
log=$out/runs.jsonl
: > "$log"
for r in $(seq "$runs"); do
    /usr/bin/time -f '%e %M' -o "$out/time" "$convert" "$case_dir" -o "$out/serial.tsfsl" \
        --overwrite --report "$out/serial.json" > "$out/serial.log" 2>&1 ||
        { cat "$out/serial.log" >&2; exit 1; }
    read -r wall rss < "$out/time"
    echo "{\"run\": $r, \"ranks\": 0, \"wall\": $wall, \"rss_kib\": $rss}" >> "$log"
    for n in $ranks; do
        /usr/bin/time -f '%e %M' -o "$out/time" mpirun -np "$n" "$convert" "$case_dir" \
            -o "$out/parallel-$n.tsfsl" --parallel --overwrite --report "$out/parallel-$n.json" \
            > "$out/parallel-$n.log" 2>&1 || { cat "$out/parallel-$n.log" >&2; exit 1; }
        read -r wall rss < "$out/time"
        python3 -c "import json,sys
r=json.load(open(sys.argv[1]))
print(json.dumps({'run': int(sys.argv[2]), 'ranks': int(sys.argv[3]), 'wall': float(sys.argv[4]),
                  'report': {'ranks': r['ranks'], 'bricks': r['bricks'], 'cellOverhead': r['cellOverhead'],
                             'cells': r['cells']}}))" "$out/parallel-$n.json" "$r" "$n" "$wall" >> "$log"
    done
done
python3 - "$log" "$case_dir" "$runs" <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
def med(v):
    return f"{statistics.median(v):.2f} ({min(v):.2f}-{max(v):.2f})"
serial = [r for r in rows if r["ranks"] == 0]
print(f"{sys.argv[2]}, medians (min-max) of {sys.argv[3]} runs\n")
print("| build | ranks | wall s | peak RSS GiB (per rank: max) | bricks | cell overhead |")
print("|---|---:|---:|---:|---:|---:|")
print(f"| serial | 1 | {med([r['wall'] for r in serial])} | "
      f"{med([r['rss_kib'] / 1048576 for r in serial])} | | |")
for n in sorted({r["ranks"] for r in rows} - {0}):
    rs = [r for r in rows if r["ranks"] == n]
    rss = [max(k["peakRssBytes"] for k in r["report"]["ranks"]) / 2**30 for r in rs]
    print(f"| --parallel | {n} | {med([r['wall'] for r in rs])} | {med(rss)} | "
          f"{rs[-1]['report']['bricks']} | {100 * rs[-1]['report']['cellOverhead']:.1f} % |")
print("\nPer rank (medians over the runs, seconds; peak RSS in GiB):\n")
print("| ranks | rank | subdomains | region cells | halo cells | read | regions | exchange | build | write | peak RSS |")
print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for n in sorted({r["ranks"] for r in rows} - {0}):
    rs = [r for r in rows if r["ranks"] == n]
    for k in range(n):
        ks = [r["report"]["ranks"][k] for r in rs]
        m = lambda key: statistics.median(x["seconds"][key] for x in ks)
        print(f"| {n} | {k} | {ks[-1]['subdomains']} | {ks[-1]['regionCells']} | {ks[-1]['haloCells']} | "
              f"{m('read'):.2f} | {m('regions'):.2f} | {m('exchange'):.2f} | {m('build'):.2f} | {m('write'):.2f} | "
              f"{statistics.median(x['peakRssBytes'] for x in ks) / 2**30:.2f} |")
PY
