#!/usr/bin/env bash
# run-scene-bench.sh [-n RUNS] [--size WxH] [--frames F] [--out DIR] FILE.tsfsl FIELD_POINT
#
# The scene and effect benchmark (docs/benchmarks.md, "Scenes and effects"; docs/scene.md; the
# hybrid paper's §3.2-§4): what each effect of a scene costs on top of plain DVR, what image
# error it brings against a converged render of the same effect, and what brick classification
# saves. Inputs: a .tsfsl file with a point field FIELD_POINT (bench/make-scene-cases.sh makes
# flange-T.tsfsl with T_point and elbow-pU.tsfsl with p_point and |U_point|).
#
# First a plain render (1 frame) gives the camera (the default framing, or --view) and
# FIELD_POINT's range [lo, hi] (OUT.json "field.range"), r = hi - lo. Every render below is one
# tsfsl-render process on one scene file (FILE --scene S.json), written into --out and kept:
# rerun one with `tsfsl-render FILE --scene OUT/scene-….json -o x.png`. Each scene holds the
# camera, the field, the size and its effect.
#  (a) Per effect on/off at --size (default 1024x768). Baseline: plain DVR, sampling linear on
#      FIELD_POINT. Each effect alone on top of it: shading; a DOI (smooth brush over
#      [lo + r/3, lo + 2r/3], smooth r/10, default focus+context); the boundary techniques
#      silhouette, shaded-backface, surface; the optical models shaded-cell-faces, smooth-iso,
#      iso (iso_values at lo + 25/50/75% of r); a clip plane through the mesh centre (the
#      default camera target) with normal +x; the quality presets interaction (linear at half
#      the width and height: the preset's size, given explicitly so that it follows --size),
#      static, presentation (no sampling key: the preset chooses); and sampling mean-value, 1
#      sample, the "full quality" variant. RUNS processes per variant, alternating between the
#      variants, --frames F frames each; the frame time of a process is OUT.json's time.frame_s
#      (the median of its frames); the table shows the median (min-max) over the processes and
#      the ratio of the medians against plain. Error: image-diff of the variant's PFM against
#      the same scene with sampling mean-value, mv_samples --ref-samples (8), 1 process, 1 frame
#      (ref-*.json; a quality preset's reference keeps the preset except static, which with
#      explicit sampling is the same render as plain): RMSE and max abs over all channels.
#  (b) Brick classification: plain DVR with a hard DOI brush over the top 15% of the range,
#      [hi - 0.15 r, hi]: bricks.skip_empty true (the default) and false, frame time,
#      bricks.empty / bricks.total, classify_s (median over the processes), and the image error
#      of skip_empty true against false (must be ~0). If the build accepts the scene key
#      bricks.unstructured_memory_mib (probed: a 16x12 render with it exits 0), also the
#      resampled bricks: unstructured_memory_mib 0 with structured_resolution 16 and 32, and a
#      budget of half the file's bytes, each against all-unstructured (a budget of 1 TiB);
#      otherwise a line says that the key is refused. OUT.json's "bricks" object of each
#      variant is printed under the table (whatever keys the build writes there).
# Options: -n RUNS (5) | --size WxH (1024x768) | --frames F (3) | --out DIR (default: a new
#   mktemp -d directory, kept) | --view "AZ EL ZOOM" | --ref-samples K (8) | --threads N
# Environment: BUILD (default build/release).
# Cost: mean-value sampling of polyhedra is slow on the CPU (flange-T at 1024x768, 2 cores:
# ~1.7 s a frame linear, ~170 s with 8 samples), so the references and the mean-value, static
# and presentation rows dominate the run time. Prints Markdown tables.
set -euo pipefail
runs=5 size=1024x768 frames=3 out='' view='' ref_samples=8 threads=''
while [ $# -gt 0 ]; do
    case $1 in
        -n) runs=$2; shift 2 ;;
        --size) size=$2; shift 2 ;;
        --frames) frames=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        --view) view=$2; shift 2 ;;
        --ref-samples) ref_samples=$2; shift 2 ;;
        --threads) threads=$2; shift 2 ;;
        -*) echo "unknown option $1 (see the head of $0)" >&2; exit 2 ;;
        *) break ;;
    esac
done
[ $# -eq 2 ] || { echo "usage: $0 [-n RUNS] [--size WxH] [--frames F] [--out DIR] FILE.tsfsl FIELD_POINT (see the head of $0)" >&2; exit 2; }
input=$(realpath "$1")
pfield=$2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD:-$root/build/release}
render=$build/tools/tsfsl-render/tsfsl-render
imagediff=$build/bench/image-diff
for exe in "$render" "$imagediff"; do
    [ -x "$exe" ] || { echo "$exe missing: cmake --build $build" >&2; exit 2; }
done
[[ $size =~ ^[0-9]+x[0-9]+$ ]] || { echo "--size must be WxH, got $size" >&2; exit 2; }
w=${size%x*} h=${size#*x}
if [ -z "$out" ]; then out=$(mktemp -d "${TMPDIR:-/tmp}/scene-bench.XXXXXX"); fi
mkdir -p "$out"
out=$(realpath "$out")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

. "$root/bench/lib.sh" # mid, jget, ratio
common=(-q)
[ -n "$threads" ] && common+=(--threads "$threads")

# rr TAG SCENE NFRAMES: one tsfsl-render process on SCENE; $out/TAG.{png,pfm,json}; appends
# time.frame_s to $tmp/f.TAG and bricks.classify_s to $tmp/c.TAG. Exit code 4 (rays lost) is
# reported on stderr and the render kept.
rr() {
    local tag=$1 scene=$2 nf=$3 rc=0
    "$render" "$input" --scene "$scene" -o "$out/$tag.png" --pfm "$out/$tag.pfm" --frames "$nf" \
        "${common[@]}" 2> "$tmp/err" || rc=$?
    if [ "$rc" = 4 ]; then
        echo "warning: $tag: $(jget "$out/$tag.json" rays.lost) rays lost" >&2
    elif [ "$rc" != 0 ]; then
        echo "failed ($rc): $render $input --scene $scene" >&2; cat "$tmp/err" >&2; return 1
    fi
    jget "$out/$tag.json" time.frame_s >> "$tmp/f.$tag"
    jget "$out/$tag.json" bricks.classify_s >> "$tmp/c.$tag"
}
# mkscene FILE BASE.json FRAGMENT.json: BASE with FRAGMENT's keys merged in (objects merge
# recursively; a null value removes the key).
mkscene() {
    python3 - "$@" << 'EOF'
import json, sys
def merge(a, b):
    for k, v in b.items():
        if v is None: a.pop(k, None)
        elif isinstance(v, dict) and isinstance(a.get(k), dict): merge(a[k], v)
        else: a[k] = v
    return a
base = json.load(open(sys.argv[2])) if sys.argv[2] != '-' else {}
with open(sys.argv[1], 'w') as f:
    json.dump(merge(base, json.loads(sys.argv[3])), f, indent=2)
    f.write('\n')
EOF
}
S=$'\x1f' # the separator of the rows below
num() { awk "BEGIN {printf \"%.9g\", $1}"; }
# frame TAG: "median (min-max)" of TAG's frame times, 4 significant digits (lib.sh's median
# has 3 decimals, too few for small meshes)
frame() { sort -g "$tmp/f.$1" | awk '{v[NR] = $1} END {printf "%.4g (%.4g-%.4g)", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2, v[1], v[NR]}'; }
err() { # err A B: "RMSE | max abs" of $out/A.pfm against $out/B.pfm
    "$imagediff" "$out/$1.pfm" "$out/$2.pfm" > "$out/diff-$1.json"
    printf '%.2e | %.2e' "$(jget "$out/diff-$1.json" rmse.all)" "$(jget "$out/diff-$1.json" max_abs.all)"
}

# ---- the first plain render: camera, field range, mesh centre, file size --------------------
probe=(--field "$pfield" --sampling linear --width "$w" --height "$h" -q)
[ -n "$view" ] && { read -r -a v <<< "$view"; probe+=(--view "${v[@]}"); }
rc=0
"$render" "$input" -o "$out/first.png" "${probe[@]}" || rc=$?
[ "$rc" = 0 ] || [ "$rc" = 4 ] || { echo "the first render failed ($rc)" >&2; exit 1; }
python3 - "$out/first.json" "$out/base.json" "$pfield" "$w" "$h" << 'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
c = d['camera']
for k in ('width', 'height', 'pixel_width', 'pixel_height', 'direction', 'right'):
    c.pop(k, None)  # derived or size-bound: the scene's width and height say the size
json.dump({'camera': c, 'field': sys.argv[3], 'sampling': 'linear',
           'width': int(sys.argv[4]), 'height': int(sys.argv[5])}, open(sys.argv[2], 'w'), indent=2)
EOF
lo=$(jget "$out/first.json" field.range.0) hi=$(jget "$out/first.json" field.range.1)
r=$(num "$hi - ($lo)")
read -r cx cy cz <<< "$(python3 -c "import json,sys; print(*json.load(open(sys.argv[1]))['camera']['target'])" "$out/first.json")"
file_bytes=$(stat -c %s "$input")

echo "input: $input ($file_bytes bytes); field $pfield, range [$lo, $hi]; $(nproc) cores; $size;"
echo "$runs processes per variant (alternating), $frames frames each; scenes and images in $out"
echo

# ---- (a) per effect on/off -------------------------------------------------------------------
# rows: tag, label, fragment merged into base.json, separated by S, the byte 0x1f (a field name may hold "|")
ra=("plain${S}plain DVR (linear)${S}{}"
    "shading${S}shading${S}{\"shading\": true}"
    "doi${S}DOI: smooth brush [lo+r/3, lo+2r/3], smooth r/10${S}{\"doi\": {\"field\": \"$pfield\", \"range\": [$(num "$lo + $r / 3"), $(num "$lo + 2 * $r / 3")], \"smooth\": $(num "$r / 10")}}"
    "silhouette${S}boundary silhouette${S}{\"boundary\": \"silhouette\"}"
    "shaded-backface${S}boundary shaded-backface${S}{\"boundary\": \"shaded-backface\"}"
    "surface${S}boundary surface${S}{\"boundary\": \"surface\"}"
    "shaded-cell-faces${S}optical model shaded-cell-faces${S}{\"optical_model\": \"shaded-cell-faces\"}"
    "smooth-iso${S}optical model smooth-iso${S}{\"optical_model\": \"smooth-iso\"}"
    "iso${S}optical model iso, 3 values (25/50/75%)${S}{\"optical_model\": \"iso\", \"iso_values\": [$(num "$lo + 0.25 * $r"), $(num "$lo + 0.5 * $r"), $(num "$lo + 0.75 * $r")]}"
    "clip${S}clip plane through the centre, normal +x${S}{\"clip\": [{\"origin\": [$cx, $cy, $cz], \"normal\": [1, 0, 0]}]}"
    "interaction${S}quality interaction (linear, $((w / 2 > 0 ? w / 2 : 1))x$((h / 2 > 0 ? h / 2 : 1)))${S}{\"quality\": \"interaction\", \"sampling\": null, \"width\": $((w / 2 > 0 ? w / 2 : 1)), \"height\": $((h / 2 > 0 ? h / 2 : 1))}"
    "static${S}quality static (mean-value, 4 samples)${S}{\"quality\": \"static\", \"sampling\": null}"
    "presentation${S}quality presentation (as static, no resampled bricks)${S}{\"quality\": \"presentation\", \"sampling\": null}"
    "mean-value${S}sampling mean-value, 1 sample (full quality)${S}{\"sampling\": \"mean-value\", \"mv_samples\": 1}")
declare -A refof=()
for row in "${ra[@]}"; do
    IFS=${S} read -r tag label frag <<< "$row"
    mkscene "$out/scene-a-$tag.json" "$out/base.json" "$frag"
    # its reference: the same scene, mean-value with ref_samples (static: the same as plain)
    mkscene "$tmp/ref.json" "$out/scene-a-$tag.json" \
        "{\"sampling\": \"mean-value\", \"mv_samples\": $ref_samples$( [ "$tag" = static ] && echo ', "quality": null')}"
    key=$(md5sum < "$tmp/ref.json" | cut -c1-8)
    [ -f "$out/scene-ref-$key.json" ] || cp "$tmp/ref.json" "$out/scene-ref-$key.json"
    refof[$tag]=ref-$key
done
for ((i = 0; i < runs; i++)); do
    for row in "${ra[@]}"; do
        IFS=${S} read -r tag label frag <<< "$row"
        rr "a-$tag" "$out/scene-a-$tag.json" "$frames"
    done
done
for key in $(printf '%s\n' "${refof[@]}" | sort -u); do
    rr "$key" "$out/scene-$key.json" 1
done

echo "### (a) Each effect alone on plain DVR, $size; error against the same scene with mean-value, $ref_samples samples"
echo
echo "| variant | frame s, median (min-max) | × plain | RMSE | max abs | scene | reference (1 frame) |"
echo "|---|---:|---:|---:|---:|---|---|"
base=$(mid < "$tmp/f.a-plain")
for row in "${ra[@]}"; do
    IFS=${S} read -r tag label frag <<< "$row"
    printf '| %s | %s | %s | %s | scene-a-%s.json | scene-%s.json (%.3f s) |\n' "$label" \
        "$(frame "a-$tag")" "$(ratio "$(mid < "$tmp/f.a-$tag")" "$base")" \
        "$(err "a-$tag" "${refof[$tag]}")" "$tag" "${refof[$tag]}" "$(jget "$out/${refof[$tag]}.json" time.frame_s)"
done
echo

# ---- (b) brick classification ----------------------------------------------------------------
doi="{\"field\": \"$pfield\", \"range\": [$(num "$hi - 0.15 * $r"), $hi], \"smooth\": 0}"
mkscene "$out/scene-b-skip.json" "$out/base.json" "{\"doi\": $doi, \"bricks\": {\"skip_empty\": true}}"
mkscene "$out/scene-b-noskip.json" "$out/base.json" "{\"doi\": $doi, \"bricks\": {\"skip_empty\": false}}"
# rows: tag, label, reference tag
rb=("skip${S}skip_empty true (default)${S}noskip" "noskip${S}skip_empty false${S}")
mkscene "$out/scene-probe-unstructured.json" - '{"bricks": {"unstructured_memory_mib": 0}}'
rc=0
"$render" "$input" --scene "$out/scene-probe-unstructured.json" -o "$tmp/probe.png" --field "$pfield" \
    --width 16 --height 12 -q 2> "$tmp/probe.err" || rc=$?
resampled=0
if [ "$rc" = 0 ]; then
    resampled=1
    half=$(num "$file_bytes / 2 / 1048576")
    for v in "unstructured${S}all unstructured (unstructured_memory_mib 1048576)${S}{\"unstructured_memory_mib\": 1048576}${S}" \
             "s16${S}unstructured_memory_mib 0, structured_resolution 16${S}{\"unstructured_memory_mib\": 0, \"structured_resolution\": 16}${S}unstructured" \
             "s32${S}unstructured_memory_mib 0, structured_resolution 32${S}{\"unstructured_memory_mib\": 0, \"structured_resolution\": 32}${S}unstructured" \
             "half${S}unstructured_memory_mib $half (half the file's bytes)${S}{\"unstructured_memory_mib\": $half}${S}unstructured"; do
        IFS=${S} read -r tag label frag ref <<< "$v"
        mkscene "$out/scene-b-$tag.json" "$out/base.json" "{\"doi\": $doi, \"bricks\": $frag}"
        rb+=("$tag${S}$label${S}$ref")
    done
fi
for ((i = 0; i < runs; i++)); do
    for row in "${rb[@]}"; do
        IFS=${S} read -r tag label ref <<< "$row"
        rr "b-$tag" "$out/scene-b-$tag.json" "$frames"
    done
done

echo "### (b) Brick classification, $size: DVR with a hard DOI brush over the top 15% of the range"
echo
echo "| variant | frame s, median (min-max) | × reference | bricks empty / total | classify s | RMSE vs reference | max abs vs reference | scene | reference |"
echo "|---|---:|---:|---:|---:|---:|---:|---|---|"
for row in "${rb[@]}"; do
    IFS=${S} read -r tag label ref <<< "$row"
    if [ -n "$ref" ]; then
        x=$(ratio "$(mid < "$tmp/f.b-$tag")" "$(mid < "$tmp/f.b-$ref")") e=$(err "b-$tag" "b-$ref") rl="scene-b-$ref.json"
    else
        x=1.00x e='0 | 0' rl='(is the reference)'
    fi
    printf '| %s | %s | %s | %s / %s | %.2e | %s | scene-b-%s.json | %s |\n' "$label" "$(frame "b-$tag")" \
        "$x" "$(jget "$out/b-$tag.json" bricks.empty)" "$(jget "$out/b-$tag.json" bricks.total)" \
        "$(mid < "$tmp/c.b-$tag")" "$e" "$tag" "$rl"
done
if [ "$resampled" = 0 ]; then
    echo
    echo "resampled bricks: not measured, this build refuses the scene key bricks.unstructured_memory_mib (exit $rc: $(head -1 "$tmp/probe.err"))"
fi
echo
echo "OUT.json \"bricks\" of each variant:"
echo
for row in "${rb[@]}"; do
    IFS=${S} read -r tag label ref <<< "$row"
    echo "- $tag: \`$(python3 -c "import json,sys; print(json.dumps(json.load(open(sys.argv[1]))['bricks']))" "$out/b-$tag.json")\`"
done
