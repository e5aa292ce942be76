#!/usr/bin/env bash
# openfoam-solver-roundtrip.sh TSFSL_CONVERT TSFSL_RENDER DIR: what a CFD engineer does with a
# converted case, checked with OpenFOAM itself (issue 11):
#  1. pitzDaily (the simpleFoam tutorial, from openfoam-examples or $TSFSL_PITZDAILY): blockMesh,
#     20 simpleFoam iterations; tsfsl-convert the case into a new one; both cases run 5 more
#     iterations from their latest time. The new case must hold the fields of time 20 (not 0/)
#     with their dimensions and boundary conditions, the source's system/ files unchanged, and
#     the solver must reach the same time-25 fields, byte for byte, as in the source case; p's
#     units (m^2 s^-2, from its dimensions) reach a render's legend through the .tsfsl.
#  2. Converting into the existing case is refused (exit 2) and changes nothing; with --overwrite
#     the case's system/ files are kept byte for byte.
#  3. A blockMesh box with a cyclic pair: every patch dictionary entry survives (neighbourPatch),
#     and checkMesh passes the converted case as it passes the source.
set -euo pipefail
usage="usage: openfoam-solver-roundtrip.sh TSFSL_CONVERT TSFSL_RENDER DIR"
convert=${1:?$usage}
render=${2:?$usage}
dir=${3:?$usage}
tutorial=${TSFSL_PITZDAILY:-/usr/share/doc/openfoam-examples/examples/incompressible/simpleFoam/pitzDaily}
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam}
export LC_ALL=C
fail() { echo "openfoam-solver-roundtrip: FAILED: $*" >&2; exit 1; }
run() { # run DIR LOG CMD...: the log on failure
    local d=$1 lg=$2; shift 2
    (cd "$d" && "$@" > "log.$lg" 2>&1) || { tail -20 "$d/log.$lg" >&2; fail "'$*' in $d"; }
}
[ -d "$tutorial" ] || fail "no pitzDaily tutorial at $tutorial (scripts/setup.sh installs openfoam-examples)"
rm -rf "$dir"; mkdir -p "$dir"

# --- 1. solve, convert, solve again ------------------------------------------------------------
src=$dir/source new=$dir/converted
cp -r "$tutorial" "$src"
chmod -R u+w "$src"
run "$src" foamDictionary foamDictionary -entry writePrecision -set 17 system/controlDict
run "$src" foamDictionary foamDictionary -entry endTime -set 20 system/controlDict
run "$src" foamDictionary foamDictionary -entry writeInterval -set 20 system/controlDict
run "$src" blockMesh blockMesh
run "$src" simpleFoam simpleFoam
[ -d "$src/20" ] || fail "simpleFoam wrote no time 20"
"$convert" "$src" -o "$new" --quiet || fail "tsfsl-convert $src -o $new exited $?"
[ -d "$new/20" ] && [ ! -e "$new/0" ] || fail "the fields were read at time 20 but not written there"
for f in p U k epsilon nut; do
    [ -f "$new/20/$f" ] || fail "field $f missing in $new/20"
    for d in "$src/20/$f" "$new/20/$f"; do grep -h '^dimensions' "$d"; done | uniq | wc -l | grep -qx 1 ||
        fail "field $f lost its dimensions"
    diff -B <(sed -n '/^boundaryField/,$p' "$src/20/$f") <(sed -n '/^boundaryField/,$p' "$new/20/$f") >/dev/null ||
        fail "field $f lost its boundary conditions"
done
diff -r "$src/system" "$new/system" >/dev/null || fail "system/ differs from the source case's"
for c in "$src" "$new"; do
    run "$c" foamDictionary foamDictionary -entry startFrom -set latestTime system/controlDict
    run "$c" foamDictionary foamDictionary -entry endTime -set 25 system/controlDict
    run "$c" foamDictionary foamDictionary -entry writeInterval -set 5 system/controlDict
    run "$c" simpleFoam.restart simpleFoam
done
for f in p U k epsilon nut; do
    cmp -s "$src/25/$f" "$new/25/$f" || fail "time 25: $f differs between the source and the converted case"
done

# the fields' units reach a render's legend and JSON (OpenFOAM's dimensions, through .tsfsl)
"$convert" "$new" -o "$dir/p.tsfsl" --field p --quiet || fail "tsfsl-convert to .tsfsl exited $?"
"$render" "$dir/p.tsfsl" -o "$dir/p.png" --field p --legend --width 320 --height 160 -q ||
    fail "tsfsl-render exited $?"
grep -q '"units": "m^2 s^-2"' "$dir/p.json" || fail "p's units (m^2 s^-2) are not in the render's JSON"

# --- 2. an existing case is not overwritten ----------------------------------------------------
snapshot() { (cd "$1" && find . -type f ! -name 'log.*' -print0 | sort -z | xargs -0 md5sum); }
before=$(snapshot "$src")
set +e; "$convert" "$src" -o "$src" --quiet 2> "$dir/refused.err"; rc=$?; set -e
[ $rc -eq 2 ] || fail "converting into the existing case exited $rc, not 2"
grep -q -- "--overwrite" "$dir/refused.err" || fail "the refusal does not name --overwrite"
[ "$before" = "$(snapshot "$src")" ] || fail "a refused conversion changed the case"
system_before=$(snapshot "$src/system")
"$convert" "$src" -o "$src" --overwrite --quiet || fail "--overwrite into the case exited $?"
[ "$system_before" = "$(snapshot "$src/system")" ] || fail "--overwrite replaced system/ files"

# --- 3. patch dictionaries: a cyclic pair -------------------------------------------------------
cyc=$dir/cyclic
mkdir -p "$cyc/system" "$cyc/constant"
cp "$src/system/controlDict" "$src/system/fvSchemes" "$src/system/fvSolution" "$cyc/system/"
cat > "$cyc/system/blockMeshDict" <<'DICT'
FoamFile { version 2.0; format ascii; class dictionary; object blockMeshDict; }
scale 1;
vertices ( (0 0 0) (2 0 0) (2 1 0) (0 1 0) (0 0 1) (2 0 1) (2 1 1) (0 1 1) );
blocks ( hex (0 1 2 3 4 5 6 7) (8 4 4) simpleGrading (1 1 1) );
boundary
(
    left  { type cyclic; neighbourPatch right; inGroups (periodic); faces ( (0 4 7 3) ); }
    right { type cyclic; neighbourPatch left;  inGroups (periodic); faces ( (1 2 6 5) ); }
    walls { type wall; faces ( (0 1 5 4) (3 7 6 2) (0 3 2 1) (4 5 6 7) ); }
);
DICT
run "$cyc" blockMesh blockMesh
run "$cyc" checkMesh checkMesh
"$convert" "$cyc" -o "$cyc-converted" --quiet || fail "tsfsl-convert of the cyclic case exited $?"
run "$cyc-converted" checkMesh checkMesh
grep -q '^Mesh OK.' "$cyc-converted/log.checkMesh" || fail "checkMesh does not pass the converted cyclic case"
for key in neighbourPatch inGroups transform matchTolerance; do
    [ "$(grep -c "^ *$key " "$cyc/constant/polyMesh/boundary")" = "$(grep -c "^ *$key " "$cyc-converted/constant/polyMesh/boundary")" ] ||
        fail "patch entry '$key' lost in the converted boundary file"
done
grep -A3 '^ *left' "$cyc-converted/constant/polyMesh/boundary" | grep -q 'type *cyclic;' || fail "patch left is no longer cyclic"
echo "openfoam-solver-roundtrip: pitzDaily time 25 identical; refusal and --overwrite keep the case; cyclic patches kept"
