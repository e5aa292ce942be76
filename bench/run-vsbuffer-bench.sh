#!/usr/bin/env bash
# run-vsbuffer-bench.sh [-n RUNS] [--sizes "WxH ..."] [--frames F] [--sweep "VSBUFFER OPTIONS" ...]
#                       FILE.tsfsl ...
#
# The VSBUFFER baseline (tsfsl-view --engine vsbuffer, the vsbuffer paper) beside the TSFSL
# engines (docs/benchmarks.md, "The VSBUFFER baseline"). For each file and size, RUNS processes
# each, alternating, of tsfsl-render (the CPU reference, all cores), tsfsl-view (the TSFSL GL
# traversal) and tsfsl-view --engine vsbuffer, each rendering F frames of the default options; a
# process's frame time is its OUT.json time.frame_s (the median of its frames), the table gives
# the median over the processes with the range. The VSBUFFER's time is split as the paper's
# Table 1 splits it: graphics (its polygon passes, the comparison and the reads of the lists:
# "GrOps") and integration (the clipping and compositing on the CPU: "Int"). Its accuracy
# against tsfsl-render: the colour image's PSNR, and the cells it missed (--mode cells: the
# cells crossed per ray by both, summed over the rays where the VSBUFFER found fewer).
#
# With --sweep (repeatable), only the VSBUFFER runs, once per option string (e.g.
# "--vsbuffer-tree-depth 4", "--vsbuffer-rows 512"), RUNS processes each: its time, rows, cells
# drawn and cells missed per setting.
# Environment: BUILD (default build/release), GL_RUN (default "xvfb-run -a" without DISPLAY).
# Prints a Markdown table.
set -euo pipefail
runs=5 sizes='512x384 1024x768' frames=1 sweeps=()
while [ $# -gt 0 ]; do
    case $1 in
        -n) runs=$2; shift 2 ;;
        --sizes) sizes=$2; shift 2 ;;
        --frames) frames=$2; shift 2 ;;
        --sweep) sweeps+=("$2"); shift 2 ;;
        -*) echo "unknown option $1 (see the head of $0)" >&2; exit 2 ;;
        *) break ;;
    esac
done
[ $# -ge 1 ] || { echo "usage: $0 [options] FILE.tsfsl ..." >&2; exit 2; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/lib.sh"
build=${BUILD:-build/release}
render=$build/tools/tsfsl-render/tsfsl-render view=$build/tools/tsfsl-view/tsfsl-view
gl=$(gl_runner)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# missed A.pfm B.pfm: the cells B's rays crossed beyond A's, summed, and that as a % of B's
missed() { python3 -c 'import struct, sys
def pfm(p):
    f = open(p, "rb"); f.readline(); w, h = map(int, f.readline().split()); f.readline()
    return struct.unpack("<%df" % (w * h), f.read(4 * w * h))
a, b = pfm(sys.argv[1]), pfm(sys.argv[2])
m = sum(max(0.0, y - x) for x, y in zip(a, b)); t = sum(b)
print("%d (%.3f%%)" % (m, 100 * m / t if t else 0))' "$1" "$2"; }

# vsbuffer FILE W H OPTS...: one VSBUFFER process; appends its figures to $tmp/v*
vsbuffer() {
    local file=$1 w=$2 h=$3; shift 3
    $gl "$view" "$file" --engine vsbuffer --screenshot "$tmp/vs.pfm" --width "$w" --height "$h" \
        --frames "$frames" --compare "$tmp/cpu.pfm" "$@" -q
    jget "$tmp/vs.json" time.frame_s >>"$tmp/v"
    jget "$tmp/vs.json" engine.graphics_s >>"$tmp/vg"
    jget "$tmp/vs.json" engine.integration_s >>"$tmp/vi"
}

if [ ${#sweeps[@]} -gt 0 ]; then
    echo "| mesh | size | VSBUFFER options | s/frame | graphics s | integration s | rows | tree depth | cells drawn | list entries | cells missed | PSNR dB |"
    echo "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
else
    echo "| mesh | cells (not convex) | size | tsfsl-render s/frame | TSFSL GL s/frame | VSBUFFER s/frame | graphics s | integration s | VSBUFFER / render | VSBUFFER / TSFSL GL | rows | cells drawn | cells missed | PSNR dB |"
    echo "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
fi
for file in "$@"; do
    name=$(basename "$file" .tsfsl)
    for size in $sizes; do
        w=${size%x*} h=${size#*x}
        "$render" "$file" -o "$tmp/cpu.pfm" --width "$w" --height "$h" -q
        "$render" "$file" -o "$tmp/cpuc.pfm" --width "$w" --height "$h" --mode cells -q
        if [ ${#sweeps[@]} -gt 0 ]; then
            for opts in "${sweeps[@]}"; do
                : >"$tmp/v"; : >"$tmp/vg"; : >"$tmp/vi"
                # shellcheck disable=SC2086
                for ((i = 0; i < runs; ++i)); do vsbuffer "$file" "$w" "$h" $opts; done
                # shellcheck disable=SC2086
                $gl "$view" "$file" --engine vsbuffer --mode cells --screenshot "$tmp/vc.pfm" \
                    --width "$w" --height "$h" $opts -q
                printf '| %s | %s | `%s` | %s | %.3f | %.3f | %s | %s | %s | %s | %s | %.1f |\n' \
                    "$name" "$size" "$opts" "$(median <"$tmp/v")" "$(mid <"$tmp/vg")" \
                    "$(mid <"$tmp/vi")" "$(jget "$tmp/vs.json" engine.rows)" \
                    "$(jget "$tmp/vs.json" engine.tree_depth)" \
                    "$(jget "$tmp/vs.json" engine.drawn_cells)" \
                    "$(jget "$tmp/vs.json" engine.list_entries)" \
                    "$(missed "$tmp/vc.pfm" "$tmp/cpuc.pfm")" "$(jget "$tmp/vs.json" compare.psnr_db)"
            done
            continue
        fi
        : >"$tmp/r"; : >"$tmp/g"; : >"$tmp/v"; : >"$tmp/vg"; : >"$tmp/vi"
        for ((i = 0; i < runs; ++i)); do
            "$render" "$file" -o "$tmp/cpu.pfm" --width "$w" --height "$h" --frames "$frames" -q
            jget "$tmp/cpu.json" time.frame_s >>"$tmp/r"
            $gl "$view" "$file" --screenshot "$tmp/gl.pfm" --width "$w" --height "$h" \
                --frames "$frames" -q
            jget "$tmp/gl.json" time.frame_s >>"$tmp/g"
            vsbuffer "$file" "$w" "$h"
        done
        $gl "$view" "$file" --engine vsbuffer --mode cells --screenshot "$tmp/vc.pfm" \
            --width "$w" --height "$h" -q
        vm=$(mid <"$tmp/v")
        printf '| %s | %s (%s) | %s | %s | %s | %s | %.3f | %.3f | %s | %s | %s | %s | %s | %.1f |\n' \
            "$name" "$(jget "$tmp/vs.json" engine.cells)" \
            "$(jget "$tmp/vs.json" engine.non_convex_cells)" "$size" "$(median <"$tmp/r")" \
            "$(median <"$tmp/g")" "$(median <"$tmp/v")" "$(mid <"$tmp/vg")" "$(mid <"$tmp/vi")" \
            "$(ratio "$vm" "$(mid <"$tmp/r")")" "$(ratio "$vm" "$(mid <"$tmp/g")")" \
            "$(jget "$tmp/vs.json" engine.rows)" "$(jget "$tmp/vs.json" engine.drawn_cells)" \
            "$(missed "$tmp/vc.pfm" "$tmp/cpuc.pfm")" "$(jget "$tmp/vs.json" compare.psnr_db)"
    done
done
