#!/usr/bin/env bash
# parallel-tools.sh TSFSL_CONVERT TSFSL_RENDER TEST_PARALLEL_CONVERT TEST_IMAGE_MATCH SOURCE_CASE
# DIR: the distributed build and the sort-last render (issue 19) against the serial ones.
#
# SOURCE_CASE (the generated polyhedral case) gets fields (OpenFOAM's writeCellCentres and
# writeCellVolumes) and is decomposed by OpenFOAM's decomposePar twice: hierarchical into 4
# boxes, and a manual decomposition into 3 scattered subdomains (stripes of cells in numbering
# order: subdomains in many pieces, many processor faces). Each is converted with `mpirun -np 2`
# and `-np 4` (more ranks than subdomains too) and judged by test_parallel_convert against the
# serial .tsfsl of the case and the case itself.
#
# Then the errors: a case without processor directories, a decomposition with a subdomain
# missing, and an existing output without --overwrite, each exit code 2 with its message, nothing
# written.
#
# Last, tsfsl-render --parallel on 2, 3 and 4 ranks against tsfsl-render (test_image_match, PSNR
# >= 60 dB): colour (orthographic; perspective with a background, shading, the boundary drawn and
# a density high enough for early ray termination), thickness, cells, iso-surfaces.
set -euo pipefail
usage="usage: parallel-tools.sh TSFSL_CONVERT TSFSL_RENDER TEST_PARALLEL_CONVERT TEST_IMAGE_MATCH SOURCE_CASE DIR"
convert=${1:?$usage}
render=${2:?$usage}
check=${3:?$usage}
match=${4:?$usage}
source_case=${5:?$usage}
dir=${6:?$usage}
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
export LC_ALL=C
# mpirun as root (CI containers) and more ranks than cores (this machine has 2)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
fail() { echo "parallel-tools: FAILED: $*" >&2; exit 1; }
run() { # run DIR LOG CMD...: the log on failure
    local d=$1 lg=$2; shift 2
    (cd "$d" && "$@" > "log.$lg" 2>&1) || { tail -20 "$d/log.$lg" >&2; fail "'$*' in $d"; }
}
rm -rf "$dir"; mkdir -p "$dir"
serial=$dir/serial
cp -r "$source_case" "$serial"
rm -rf "$serial"/processor* "$serial"/[0-9]*
mkdir -p "$serial/0"
run "$serial" writeCellCentres postProcess -func writeCellCentres -time 0
run "$serial" writeCellVolumes postProcess -func writeCellVolumes -time 0
ls "$serial/0" | grep -q . || fail "writeCellCentres wrote no fields"
"$convert" "$serial" -o "$dir/serial.tsfsl" -q || fail "the serial conversion failed"

decompose() { # decompose NAME N DICT-BODY [FILE]: FILE is copied into the case's constant/
    local c=$dir/$1
    cp -r "$serial" "$c"
    [ $# -lt 4 ] || cp "$4" "$c/constant/"
    cat > "$c/system/decomposeParDict" <<DICT
FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }
numberOfSubdomains $2;
$3
DICT
    run "$c" decomposePar decomposePar
}
decompose hierarchical 4 'method hierarchical; hierarchicalCoeffs { n (2 2 1); delta 0.001; order xyz; }'
# stripes of 37 cells in numbering order, over 3 subdomains
cells=$(grep -m1 -o 'nCells:[0-9]*' "$serial/constant/polyMesh/owner" | cut -d: -f2)
[ -n "$cells" ] || fail "no nCells note in the owner file"
mkdir -p "$dir/manual-list"
{
    echo 'FoamFile { version 2.0; format ascii; class labelList; object cellDecomposition; }'
    echo "$cells"; echo "("
    awk -v n="$cells" 'BEGIN { for (i = 0; i < n; ++i) print int(i / 37) % 3 }'
    echo ")"
} > "$dir/manual-list/cellDecomposition"
decompose manual 3 'method manual; manualCoeffs { dataFile "cellDecomposition"; }' \
    "$dir/manual-list/cellDecomposition"

for d in hierarchical manual; do
    for np in 2 4; do
        out=$dir/$d-$np.tsfsl
        # (4 ranks: small bricks, so that each rank builds a tree of its own below its region)
        mpirun -np $np "$convert" "$dir/$d" -o "$out" --parallel --report "$dir/$d-$np.json" \
            $([ $np = 4 ] && echo --max-brick-cells 150) \
            > "$dir/$d-$np.log" 2>&1 || { cat "$dir/$d-$np.log" >&2; fail "mpirun -np $np on $d"; }
        "$check" "$serial" "$out" "$dir/serial.tsfsl" "$dir/$d-$np.json" "$np" ||
            fail "$d, $np ranks: the parallel file is not the serial mesh"
    done
done

# errors: exit code 2 and a message naming the problem; nothing written
expect_refusal() { # expect_refusal WHAT PATTERN CMD...
    local what=$1 pattern=$2; shift 2
    set +e; "$@" > "$dir/refusal.log" 2>&1; local rc=$?; set -e
    [ $rc -eq 2 ] || { cat "$dir/refusal.log" >&2; fail "$what: exit code $rc, expected 2"; }
    grep -q -- "$pattern" "$dir/refusal.log" || { cat "$dir/refusal.log" >&2; fail "$what: no message '$pattern'"; }
}
expect_refusal "no processor directories" "decomposed by decomposePar" \
    mpirun -np 2 "$convert" "$serial" -o "$dir/none.tsfsl" --parallel
[ ! -e "$dir/none.tsfsl" ] || fail "a refused conversion wrote its output"
cp -r "$dir/hierarchical" "$dir/incomplete"
rm -rf "$dir/incomplete/processor2"
expect_refusal "a missing subdomain" "processor2 is missing" \
    mpirun -np 2 "$convert" "$dir/incomplete" -o "$dir/incomplete.tsfsl" --parallel
[ ! -e "$dir/incomplete.tsfsl" ] || fail "a refused conversion wrote its output"
before=$(sha256sum < "$dir/manual-2.tsfsl")
expect_refusal "an existing output" "overwrite" \
    mpirun -np 2 "$convert" "$dir/manual" -o "$dir/manual-2.tsfsl" --parallel
[ "$(sha256sum < "$dir/manual-2.tsfsl")" = "$before" ] || fail "an existing output was changed"
ls "$dir" | grep -q 'tsfsl-tmp' && fail "a temporary was left behind"

# sort-last rendering: mpirun -np N tsfsl-render --parallel against tsfsl-render, PSNR >= 60 dB,
# on the serial file and on files the distributed build wrote (other bricks, the same image: the
# default density counts each cell once, whatever the bricks)
"$convert" "$serial" -o "$dir/points.tsfsl" --cell-to-point -q || fail "the --cell-to-point conversion failed"
n=0
compare() { # compare NP SERIAL_FILE PARALLEL_FILE OUT_EXT RENDER-ARGS...
    local np=$1 a=$2 b=$3 ext=$4; shift 4
    n=$((n + 1))
    local s=$dir/render-$n-serial p=$dir/render-$n-parallel
    local sout=$s.png pout=$p.png extra_s=() extra_p=()
    if [ "$ext" = pfm ]; then extra_s=(--pfm "$s.pfm"); extra_p=(--pfm "$p.pfm"); sout=$s.pfm; pout=$p.pfm; fi
    "$render" "$a" -o "$s.png" "${extra_s[@]}" --width 160 --height 120 -q "$@" ||
        fail "render $n: the serial render failed ($*)"
    mpirun -np "$np" "$render" "$b" -o "$p.png" "${extra_p[@]}" --width 160 --height 120 -q \
        --parallel "$@" > "$p.log" 2>&1 || { cat "$p.log" >&2; fail "render $n: mpirun -np $np failed ($*)"; }
    "$match" "$sout" "$pout" 60 "$s.json" "$p.json" > "$dir/match-$n.log" 2>&1 ||
        { cat "$dir/match-$n.log" >&2; fail "render $n ($np ranks, $*): not the serial image"; }
    grep -h "PSNR" "$dir/match-$n.log"
}
compare 2 "$dir/serial.tsfsl" "$dir/serial.tsfsl" pfm --field V
compare 3 "$dir/serial.tsfsl" "$dir/manual-4.tsfsl" pfm --field V
compare 4 "$dir/serial.tsfsl" "$dir/hierarchical-4.tsfsl" pfm --field Cx --projection perspective \
    --view 30 20 1.5 --background 0.2 0.3 0.4 --density 2000 --boundary surface --shading
compare 2 "$dir/serial.tsfsl" "$dir/manual-4.tsfsl" png --mode thickness
# (cells: the same file; a cell held by two bricks counts in each, so the count follows the bricks)
compare 4 "$dir/manual-2.tsfsl" "$dir/manual-2.tsfsl" png --mode cells --projection perspective
compare 3 "$dir/points.tsfsl" "$dir/points.tsfsl" pfm --field Cx_point --optical-model iso \
    --iso-values 0 0.2 0.4 --sampling linear
expect_refusal "--parallel with the tets engine" "engine tsfsl only" \
    mpirun -np 2 "$render" "$dir/serial.tsfsl" -o "$dir/tets.png" --engine tets --parallel
echo "parallel-tools: passed"
