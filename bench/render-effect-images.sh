#!/usr/bin/env bash
# render-effect-images.sh FILE.tsfsl FIELD_POINT OUT_DIR [WxH]
#
# The effect images of docs/scene.md (the hybrid paper's Fig. 4 style): one PNG per optical model
# (dvr, shaded-cell-faces, smooth-iso, iso) × boundary technique (none, silhouette,
# shaded-backface, surface), OUT_DIR/effects-<model>-<boundary>.png, 16 in all, and one
# focus+context image, OUT_DIR/effects-doi.png: DVR, a smooth DOI brush over the middle third of
# the range [lo + r/3, lo + 2r/3] (smooth r/10), context luminance 0.6, silhouette boundary.
# All at WxH (default 320x240), the same camera (--view 30 25 1.2), FIELD_POINT sampled
# mean-value (1 sample), the default transfer function; iso at lo + 25/50/75% of the range
# r = hi - lo (OUT.json's field.range of a first render). Only the PNGs go to OUT_DIR (the
# OUT.json files and the DOI scene stay in a temporary directory). Prints a Markdown table for
# docs (models as rows, boundaries as columns; image paths images/<name>, as seen from docs/)
# and the size of each PNG on stderr.
# Environment: BUILD (default build/release).
set -euo pipefail
[ $# -eq 3 ] || [ $# -eq 4 ] || { echo "usage: $0 FILE.tsfsl FIELD_POINT OUT_DIR [WxH]" >&2; exit 2; }
input=$(realpath "$1")
pfield=$2
size=${4:-320x240}
[[ $size =~ ^[0-9]+x[0-9]+$ ]] || { echo "size must be WxH, got $size" >&2; exit 2; }
w=${size%x*} h=${size#*x}
mkdir -p "$3"
outdir=$(realpath "$3")
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD:-$root/build/release}
render=$build/tools/tsfsl-render/tsfsl-render
[ -x "$render" ] || { echo "$render missing: cmake --build $build" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
. "$root/bench/lib.sh" # jget

view=(--field "$pfield" --view 30 25 1.2 --width "$w" --height "$h" -q)
common=("${view[@]}" --sampling mean-value)
# one render into $tmp, then only the PNG into OUT_DIR; exit code 4 (rays lost) is kept, with a
# warning
r() {
    local name=$1 rc=0; shift
    "$render" "$input" -o "$tmp/$name.png" "${common[@]}" "$@" 2> "$tmp/err" || rc=$?
    if [ "$rc" = 4 ]; then
        echo "warning: $name: $(jget "$tmp/$name.json" rays.lost) rays lost" >&2
    elif [ "$rc" != 0 ]; then
        echo "failed ($rc): $name: $render $input ${common[*]} $*" >&2; cat "$tmp/err" >&2; return 1
    fi
    cp "$tmp/$name.png" "$outdir/$name.png"
    echo "$name.png: $(stat -c %s "$outdir/$name.png") bytes" >&2
}

"$render" "$input" -o "$tmp/first.png" "${view[@]}" --sampling linear
lo=$(jget "$tmp/first.json" field.range.0) hi=$(jget "$tmp/first.json" field.range.1)
num() { awk "BEGIN {printf \"%.9g\", $1}"; }
isos=("$(num "$lo + 0.25 * ($hi - $lo)")" "$(num "$lo + 0.5 * ($hi - $lo)")" "$(num "$lo + 0.75 * ($hi - $lo)")")

models='dvr shaded-cell-faces smooth-iso iso'
boundaries='none silhouette shaded-backface surface'
for m in $models; do
    margs=(--optical-model "$m")
    [ "$m" = iso ] && margs+=(--iso-values "${isos[@]}")
    for b in $boundaries; do
        r "effects-$m-$b" "${margs[@]}" --boundary "$b"
    done
done
cat > "$tmp/doi.json" << EOF
{
  "optical_model": "dvr",
  "boundary": "silhouette",
  "doi": {"field": "$pfield", "range": [$(num "$lo + ($hi - $lo) / 3"), $(num "$lo + 2 * ($hi - $lo) / 3")], "smooth": $(num "($hi - $lo) / 10")},
  "focus_context": {"context_luminance": 0.6}
}
EOF
r effects-doi --scene "$tmp/doi.json"

echo "$(basename "$input"), $pfield in [$lo, $hi], $size, --view 30 25 1.2, mean-value sampling; iso values ${isos[*]}:"
echo
printf '| optical model |'; for b in $boundaries; do printf ' boundary %s |' "$b"; done; echo
printf '|---|'; for b in $boundaries; do printf -- '---|'; done; echo
for m in $models; do
    printf '| %s |' "$m"
    for b in $boundaries; do printf ' ![%s, %s](images/effects-%s-%s.png) |' "$m" "$b" "$m" "$b"; done
    echo
done
echo
echo "Focus+context (DVR, DOI brush over the middle third of the range, smooth 1/10 of it, context luminance 0.6, silhouette):"
echo
echo "![DOI focus+context](images/effects-doi.png)"
