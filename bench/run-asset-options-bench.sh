#!/usr/bin/env bash
# run-asset-options-bench.sh [-n RUNS] MESH FIELD ISO [DECIMATE...]: what the glTF options of
# issue 17 cost, each against the plain Draco boundary, on one mesh: --field FIELD (COLOR_0 and
# the attribute _FIELD, exact, and quantised to 16 bits), --iso FIELD=ISO (through the centroid
# tetrahedralisation; ISO "-": none), --decimate R for each R given (default 0.25 0.1). RUNS processes of each (default 5), alternating, wall time
# of the whole conversion, tsfsl-convert's own surface time ("(surface) in Y s", the read left
# out) and peak RSS, median (min–max); the bytes and the triangles of the file. Every file is
# checked by the Khronos glTF-Validator (tests/validate_gltf.js). Prints a Markdown table.
#   TSFSL_CONVERT  the converter (default build/release/tools/tsfsl-convert/tsfsl-convert)
#   READ_ARGS      more arguments for reading MESH (e.g. "--time constant")
set -euo pipefail
runs=5
[ "${1:-}" = -n ] && { runs=$2; shift 2; }
[ $# -ge 3 ] || { echo "usage: $0 [-n RUNS] MESH FIELD ISO [DECIMATE...]" >&2; exit 2; }
mesh=$1 field=$2 iso=$3
shift 3
decimations=("$@")
[ ${#decimations[@]} -gt 0 ] || decimations=(0.25 0.1)
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$root/bench/lib.sh"
conv=${TSFSL_CONVERT:-$root/build/release/tools/tsfsl-convert/tsfsl-convert}
read -r -a readArgs <<< "${READ_ARGS:-}"
tmp=$(mktemp -d -t asset-options.XXXXXX)
declare -A args=([boundary]="" [field]="--field $field" [field16]="--field $field --quantize-field 16"
                 [iso]="--field $field --iso $field=$iso")
names=(boundary field field16)
[ "$iso" = - ] || names+=(iso)
for r in "${decimations[@]}"; do args[dec$r]="--decimate $r"; names+=("dec$r"); done

for ((i = 0; i < runs; ++i)); do
    for ((k = 0; k < ${#names[@]}; ++k)); do
        v=${names[(i + k) % ${#names[@]}]}
        read -r -a extra <<< "${args[$v]}"
        timed "$v" "$conv" "$mesh" "${readArgs[@]}" -o "$tmp/$v.glb" --overwrite "${extra[@]}"
        sed -n 's/.*(surface) in \([0-9.]*\) s.*/\1/p' "$tmp/$v.stdout" >> "$tmp/$v.surface"
    done
done
files=()
for v in "${names[@]}"; do files+=("$tmp/$v.glb"); done
node "$root/tests/validate_gltf.js" "$root/.cache/npm" "${files[@]}" > "$tmp/validate" ||
    { cat "$tmp/validate" >&2; echo "a file fails the validator" >&2; exit 1; }
triangles() { python3 -c "import json,struct,sys
b=open(sys.argv[1],'rb').read(); n=struct.unpack('<I',b[12:16])[0]; j=json.loads(b[20:20+n])
print(sum(j['accessors'][p['indices']]['count'] // 3 for m in j.get('meshes', []) for p in m['primitives']))" "$1"; }
echo "$("$conv" --version | head -1); $(basename "$mesh") ${READ_ARGS:-}; $runs runs each, alternating"
echo
echo "| options | bytes | triangles | wall s | surface s | peak RSS MiB |"
echo "|---|---:|---:|---:|---:|---:|"
for v in "${names[@]}"; do
    b=$(stat -c %s "$tmp/$v.glb" | sed ':a;s/\B[0-9]\{3\}\>/ &/;ta')
    rss=$(awk '{print $2 / 1024}' "$tmp/$v" | median)
    echo "| \`${args[$v]:-(none)}\` | $b | $(triangles "$tmp/$v.glb") | $(awk '{print $1}' "$tmp/$v" | median) |" \
        "$(median < "$tmp/$v.surface") | $rss |"
done
echo
echo "glTF-Validator: $(grep -c '"errors":0,' "$tmp/validate") of ${#names[@]} files with 0 errors"
rm -rf "$tmp"
