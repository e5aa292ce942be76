#!/usr/bin/env bash
# run-tsfsl-bench.sh [-n RUNS] [--sweep] CASE_DIR
#
# 1. End to end, side by side: `tsfsl-convert CASE -o OUT.tsfsl` against OpenFOAM's
#    `foamToVTK` converting the same case (its default output, VTK XML polyhedra), RUNS times each
#    (default 5), alternating so that machine noise hits both alike; wall time and peak RSS from
#    /usr/bin/time. TSFSL creation alone (sequences, triangulation, bricking, writing) and the
#    file's bytes per equivalent tetrahedron come from tsfsl-convert's --report.
# 2. With --sweep, instead: the trade-off of brick size and index width (bytes/tet, cell overhead,
#    bricks, creation and conversion time), RUNS conversions per setting.
# Prints Markdown tables of medians. Needs a release build (build/release, or BUILD=...).
set -euo pipefail
runs=5 sweep=0
while [ $# -gt 0 ]; do
    case $1 in
        -n) runs=$2; shift 2 ;;
        --sweep) sweep=1; shift ;;
        *) break ;;
    esac
done
[ $# -eq 1 ] || { echo "usage: $0 [-n RUNS] [--sweep] CASE_DIR" >&2; exit 2; }
case=$(cd "$1" && pwd)
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD:-$root/build/release}
convert=$build/tools/tsfsl-convert/tsfsl-convert
[ -x "$convert" ] || { echo "build first: cmake --preset release && cmake --build --preset release" >&2; exit 2; }
command -v foamToVTK > /dev/null || { echo "foamToVTK not found (apt-get install openfoam)" >&2; exit 2; }
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"; rm -rf "$case/VTK-bench"' EXIT
median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
minmax() { sort -g | awk 'NR==1{lo=$1} {hi=$1} END {printf "%s-%s", lo, hi}'; }
jnum() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); v=d
for k in sys.argv[2].split('.'): v=v[k]
print(v)" "$1" "$2"; }
# timed NAME CMD...: appends "wall_s rss_kib" to $tmp/NAME
timed() {
    local name=$1; shift
    /usr/bin/time -f '%e %M' -o "$tmp/time" "$@" > /dev/null 2> "$tmp/err" || { cat "$tmp/err" >&2; return 1; }
    cat "$tmp/time" >> "$tmp/$name"
}

if [ "$sweep" = 0 ]; then
    for ((i = 0; i < runs; i++)); do
        timed tsfsl "$convert" "$case" -o "$tmp/out.tsfsl" --overwrite --report "$tmp/report.$i.json" -q
        rm -rf "$case/VTK-bench"
        (cd "$case" && timed foam foamToVTK -name VTK-bench)
        rm -rf "$case/VTK-bench"
    done
    for i in $(seq 0 $((runs - 1))); do
        jnum "$tmp/report.$i.json" seconds.creation >> "$tmp/creation"
    done
    faces=$(jnum "$tmp/report.0.json" faces)
    cells=$(jnum "$tmp/report.0.json" cells)
    t_ref=$(cut -d' ' -f1 "$tmp/tsfsl" | median); m_ref=$(cut -d' ' -f2 "$tmp/tsfsl" | median)
    echo "case: $case ($cells cells, $faces faces), $runs runs each, alternating"
    echo
    echo "| converter | wall s, median (min-max) | peak RSS MiB, median | time vs tsfsl | RSS vs tsfsl |"
    echo "|---|---:|---:|---:|---:|"
    for r in tsfsl foam; do
        t=$(cut -d' ' -f1 "$tmp/$r" | median); m=$(cut -d' ' -f2 "$tmp/$r" | median)
        label=$([ $r = tsfsl ] && echo "tsfsl-convert → .tsfsl" || echo "foamToVTK → .vtu")
        printf '| %s | %.2f (%s) | %.0f | %.2fx | %.2fx |\n' "$label" "$t" "$(cut -d' ' -f1 "$tmp/$r" | minmax)" \
            "$(echo "$m" | awk '{print $1/1024}')" "$(echo "$t $t_ref" | awk '{print $1/$2}')" \
            "$(echo "$m $m_ref" | awk '{print $1/$2}')"
    done
    c=$(median < "$tmp/creation")
    echo
    printf 'TSFSL creation alone (sequences, triangulation, bricking, writing): %.3f s median (%s), %.2f M faces/s; file %s bytes, %.2f bytes per equivalent tetrahedron, cell overhead %.2f %%, %s bricks\n' \
        "$c" "$(minmax < "$tmp/creation")" "$(echo "$faces $c" | awk '{print $1/$2/1e6}')" \
        "$(jnum "$tmp/report.0.json" fileBytes)" "$(jnum "$tmp/report.0.json" bytesPerEquivalentTetrahedron)" \
        "$(jnum "$tmp/report.0.json" cellOverhead | awk '{print 100*$1}')" "$(jnum "$tmp/report.0.json" bricks)"

    exit 0
fi
echo "case: $case, $runs runs per setting"
echo
echo "| index bits | --max-brick-cells | bricks | cell overhead % | bytes/tet | file MB | creation s, median | conversion s, median |"
echo "|---:|---:|---:|---:|---:|---:|---:|---:|"
for setting in "16 16384" "16 32768" "16 65536" "32 65536" "32 262144" "32 1073741824"; do
    set -- $setting
    rm -f "$tmp/sw.c" "$tmp/sw.t"
    for ((i = 0; i < runs; i++)); do
        timed sw.t "$convert" "$case" -o "$tmp/sw.tsfsl" --overwrite --brick-index-bits "$1" --max-brick-cells "$2" \
            --report "$tmp/sw.json" -q
        jnum "$tmp/sw.json" seconds.creation >> "$tmp/sw.c"
    done
    printf '| %s | %s | %s | %.2f | %.2f | %.1f | %.3f | %.3f |\n' "$1" "$2" "$(jnum "$tmp/sw.json" bricks)" \
        "$(jnum "$tmp/sw.json" cellOverhead | awk '{print 100*$1}')" \
        "$(jnum "$tmp/sw.json" bytesPerEquivalentTetrahedron)" \
        "$(jnum "$tmp/sw.json" fileBytes | awk '{print $1/1e6}')" "$(median < "$tmp/sw.c")" \
        "$(cut -d' ' -f1 "$tmp/sw.t" | median)"
done
