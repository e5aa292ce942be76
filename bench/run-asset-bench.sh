#!/usr/bin/env bash
# run-asset-bench.sh [-n RUNS] [-o OUT_DIR] NAME=MESH...
#
# The boundary as glTF (issue 17): size and time of
#   - the raw .glb (tsfsl-convert MESH -o OUT.glb --no-draco),
#   - gzip -9 of that raw file,
#   - tsfsl-convert's Draco .glb at three quantisations (position/normal bits 11/8, 14/10 = our
#     default, 16/12),
#   - `gltf-transform draco` (npm @gltf-transform/cli, pinned below) applied to our raw .glb at the
#     same three quantisations,
# and, for each Draco file, the largest position error against the raw file (world space, the
# nodes' translations applied) over the mesh's bounding-box diagonal. One file of each variant is
# checked by the Khronos glTF-Validator (tests/validate_gltf.js).
#
# RUNS processes of each variant (default 5), the variants alternating within each round (each
# round starting one variant further on) so that machine noise hits all alike; wall time of the
# whole process (tsfsl-convert: reading the mesh included; gltf-transform: node's start-up
# included), median (min–max), and for tsfsl-convert also its own "(surface) in Y s": building
# and writing the surface, without the read. Prints one Markdown table per mesh (and writes them
# to OUT_DIR/tables.md).
#
# MESH: an OpenFOAM case directory or a .tsfsl file (docs/benchmarks.md ran the corpus's
# flange-poly-20k, elbow and twoSolids-poly cases and flange-poly-1500k as .tsfsl). A mesh that
# does not convert is skipped, and said so.
#
# Environment:
#   TSFSL_CONVERT      the converter (default build/release/tools/tsfsl-convert/tsfsl-convert of
#                      this tree); copy it elsewhere first if the tree is being rebuilt meanwhile
#   ASSET_BENCH_OUT    OUT_DIR when -o is not given (default a new $TMPDIR/asset-bench.XXXXXX); it
#                      keeps one file of each variant, the per-run numbers and the validator's
#                      reports; it must not lie inside the repository
#   GLTF_TRANSFORM_PREFIX  npm prefix of @gltf-transform/cli (default .cache/npm-bench of this
#                      tree, installed there with `npm install --prefix` when missing)
#   VALIDATOR_DIR      npm prefix holding gltf-validator (default .cache/npm, scripts/setup.sh)
#
# Example:
#   bench/run-asset-bench.sh -o OUT flange-poly-20k=CASE elbow=CASE2 big=MESH.tsfsl
set -euo pipefail
gltf_transform_version=4.5.1
runs=5
out=${ASSET_BENCH_OUT:-}
while [ $# -gt 0 ]; do
    case $1 in
        -n) runs=$2; shift 2 ;;
        -o) out=$2; shift 2 ;;
        -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
        -*) echo "usage: $0 [-n RUNS] [-o OUT_DIR] NAME=MESH..." >&2; exit 2 ;;
        *) break ;;
    esac
done
[ "$runs" -ge 1 ] 2> /dev/null || { echo "RUNS must be a positive number" >&2; exit 2; }
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
. "$root/bench/lib.sh"
conv=${TSFSL_CONVERT:-$root/build/release/tools/tsfsl-convert/tsfsl-convert}
gtprefix=$(realpath -m "${GLTF_TRANSFORM_PREFIX:-$root/.cache/npm-bench}")
valdir=${VALIDATOR_DIR:-$root/.cache/npm}
[ -x "$conv" ] || { echo "$conv: not an executable (build it, or set TSFSL_CONVERT)" >&2; exit 2; }
[ $# -gt 0 ] || { echo "usage: $0 [-n RUNS] [-o OUT_DIR] NAME=MESH..." >&2; exit 2; }
[ -n "$out" ] || out=$(mktemp -d -t asset-bench.XXXXXX)
mkdir -p "$out"
out=$(cd "$out" && pwd)
case $out/ in "$root"/*) echo "$out: inside the repository; put the work files elsewhere" >&2; exit 2 ;; esac

# gltf-transform, pinned
gt=$gtprefix/node_modules/.bin/gltf-transform
have=$([ -x "$gt" ] && "$gt" --version 2> /dev/null || true)
if [ "$have" != "$gltf_transform_version" ]; then
    echo "installing @gltf-transform/cli@$gltf_transform_version into $gtprefix" >&2
    npm install --prefix "$gtprefix" --no-audit --no-fund --silent \
        "@gltf-transform/cli@$gltf_transform_version" >&2
fi
have=$("$gt" --version)
dracojs=$(node -p "require('$gtprefix/node_modules/draco3dgltf/package.json').version")
ourdraco=$(dpkg-query -W -f '${Version}' libdraco-dev 2> /dev/null || echo unknown)

# poserr.cjs: the position error of a Draco file against the raw one (see its comment)
cat > "$out/poserr.cjs" << 'EOF'
// node poserr.cjs NPM_PREFIX RAW.glb DRACO.glb POSITION_BITS: the largest distance of a decoded
// Draco vertex (world space: positions through the node transforms) from its vertex in the raw
// file, and that over the raw mesh's bounding-box diagonal. Draco reorders the vertices, so each
// decoded vertex is matched to the nearest raw vertex of the patch (node) of the same name;
// Draco's own bound on the error, B = sqrt(3)/2 * range / (2^bits - 1) (range: the patch's
// largest extent), says when that match is certain: when a single raw position lies within B
// ("ambiguous" counts the others, "unmatched" those with no raw vertex within 2B). One JSON line.
const path = require('path');
const [prefix, rawFile, dracoFile, bitsArg] = process.argv.slice(2);
const req = m => require(path.resolve(prefix, 'node_modules', m));
const {NodeIO} = req('@gltf-transform/core');
const {ALL_EXTENSIONS} = req('@gltf-transform/extensions');
const draco3d = req('draco3dgltf');

function patches(doc) { // "node#primitive" -> {world xyz (float64), local range, triangles}
    const out = new Map();
    for (const node of doc.getRoot().listNodes()) {
        const mesh = node.getMesh();
        if (!mesh) continue;
        const m = node.getWorldMatrix();
        for (const [k, prim] of mesh.listPrimitives().entries()) {
            const a = prim.getAttribute('POSITION');
            const n = a.getCount(), v = [0, 0, 0], w = new Float64Array(3 * n);
            const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
            for (let i = 0; i < n; ++i) {
                a.getElement(i, v);
                for (let c = 0; c < 3; ++c) {
                    lo[c] = Math.min(lo[c], v[c]), hi[c] = Math.max(hi[c], v[c]);
                    w[3 * i + c] = m[c] * v[0] + m[4 + c] * v[1] + m[8 + c] * v[2] + m[12 + c];
                }
            }
            const idx = prim.getIndices();
            out.set(`${node.getName()}#${k}`, {
                world: w, range: Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]),
                triangles: (idx ? idx.getCount() : n) / 3,
            });
        }
    }
    return out;
}

(async () => {
    const io = new NodeIO().registerExtensions(ALL_EXTENSIONS)
        .registerDependencies({'draco3d.decoder': await draco3d.createDecoderModule()});
    const raw = patches(await io.read(rawFile)), dec = patches(await io.read(dracoFile));
    const bits = Number(bitsArg);
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const {world} of raw.values())
        for (let i = 0; i < world.length; ++i)
            lo[i % 3] = Math.min(lo[i % 3], world[i]), hi[i % 3] = Math.max(hi[i % 3], world[i]);
    const diagonal = Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    let maxErr = 0, ambiguous = 0, unmatched = 0, maxBound = 0;
    const points = [0, 0], triangles = [0, 0], problems = [];
    for (const name of dec.keys())
        if (!raw.has(name)) problems.push(`no patch ${name} in the raw file`);
    for (const [name, r] of raw) {
        const d = dec.get(name);
        if (!d) { problems.push(`no patch ${name} in the Draco file`); continue; }
        points[0] += r.world.length / 3, points[1] += d.world.length / 3;
        triangles[0] += r.triangles, triangles[1] += d.triangles;
        const bound = Math.sqrt(3) / 2 * r.range / (2 ** bits - 1) * 1.001 + 2 ** -40 * r.range;
        maxBound = Math.max(maxBound, bound);
        const cell = 2 * bound, rw = r.world, dw = d.world, o = [Infinity, Infinity, Infinity];
        for (let i = 0; i < rw.length; ++i) o[i % 3] = Math.min(o[i % 3], rw[i]);
        let K = 0;
        for (let i = 0; i < rw.length; ++i) K = Math.max(K, Math.floor((rw[i] - o[i % 3]) / cell));
        K += 4; // (cells 0..K-1 per axis: shifted by 1, as a decoded point may lie below o)
        const cellOf = (x, c) => Math.min(Math.max(Math.floor((x - o[c]) / cell) + 1, 0), K - 1);
        const key = (x, y, z) => (x * K + y) * K + z, grid = new Map();
        for (let i = 0; i < rw.length / 3; ++i) {
            const k = key(cellOf(rw[3 * i], 0), cellOf(rw[3 * i + 1], 1), cellOf(rw[3 * i + 2], 2));
            const list = grid.get(k);
            if (list) list.push(i); else grid.set(k, [i]);
        }
        for (let j = 0; j < dw.length / 3; ++j) {
            const x = dw[3 * j], y = dw[3 * j + 1], z = dw[3 * j + 2];
            const cx = cellOf(x, 0), cy = cellOf(y, 1), cz = cellOf(z, 2);
            let best = Infinity, first = -1, distinct = 0;
            for (let a = -1; a <= 1; ++a) for (let b = -1; b <= 1; ++b) for (let c = -1; c <= 1; ++c) {
                const list = grid.get(key(cx + a, cy + b, cz + c));
                if (list) for (const i of list) {
                    const e = Math.hypot(rw[3 * i] - x, rw[3 * i + 1] - y, rw[3 * i + 2] - z);
                    best = Math.min(best, e);
                    if (e > bound) continue;
                    if (first < 0) first = i, distinct = 1;
                    else if (distinct === 1 && (rw[3 * i] !== rw[3 * first] ||
                             rw[3 * i + 1] !== rw[3 * first + 1] || rw[3 * i + 2] !== rw[3 * first + 2]))
                        distinct = 2;
                }
            }
            if (best > cell) ++unmatched;
            else maxErr = Math.max(maxErr, best);
            if (distinct > 1) ++ambiguous;
        }
    }
    console.log(JSON.stringify({
        max_error: maxErr, diagonal, relative: maxErr / diagonal, bound_relative: maxBound / diagonal,
        points, triangles,
        ambiguous, unmatched, problems,
    }));
    process.exit(problems.length || unmatched ? 1 : 0);
})();
EOF

now() { echo "$EPOCHREALTIME"; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN {printf "%.4f\n", b - a}'; }
group() { sed ':a;s/\B[0-9]\{3\}\>/ &/;ta' <<< "$1"; } # 2257776 -> 2 257 776 (as docs/benchmarks.md)
dash() { median | sed 's/-/–/'; }                          # lib.sh's median, with the docs' dash
bytes() { stat -c %s "$1"; }
smaller() { awk -v a="$1" -v b="$2" 'BEGIN {printf (a / b < 100 ? "%#.3g" : "%.0f") "× smaller", a / b}'; }
dracobytes() { python3 -c "import json,struct,sys # the Draco streams' bytes of a .glb
b=open(sys.argv[1],'rb').read(); n=struct.unpack('<I',b[12:16])[0]; j=json.loads(b[20:20+n])
print(sum(j['bufferViews'][p['extensions']['KHR_draco_mesh_compression']['bufferView']]['byteLength']
          for m in j.get('meshes', []) for p in m['primitives']))" "$1"; }

# run VARIANT: one timed process of a variant; appends its wall seconds to $d/t.VARIANT,
# its output's bytes to $d/b.VARIANT, tsfsl-convert's surface and read seconds to $d/s.VARIANT
# and $d/r.VARIANT. Variants: raw, gzip, ours-P-N, gt-P-N, and gtstart: gltf-transform --version,
# node's and the CLI's start-up alone (no output file).
run() {
    local v=$1 f log=$d/log.$1 t0 p n
    case $v in
        raw)
            f=$d/run-raw.glb; rm -f "$f"; t0=$(now)
            "$conv" "$mesh" -o "$f" --no-draco --overwrite > "$log" 2>&1 || { cat "$log" >&2; return 1; } ;;
        gzip)
            f=$d/raw.glb.gz; rm -f "$f"; t0=$(now)
            gzip -9 -n -c "$d/raw.glb" > "$f" ;; # (-n: no name nor time in the header)
        ours-*)
            IFS=- read -r _ p n <<< "$v"
            f=$d/$v.glb; rm -f "$f"; t0=$(now)
            "$conv" "$mesh" -o "$f" --quantize-position "$p" --quantize-normal "$n" --overwrite \
                > "$log" 2>&1 || { cat "$log" >&2; return 1; } ;;
        gtstart)
            t0=$(now)
            "$gt" --version > "$log" 2>&1 || { cat "$log" >&2; return 1; }
            since "$t0" >> "$d/t.$v"
            return ;;
        gt-*)
            IFS=- read -r _ p n <<< "$v"
            f=$d/$v.glb; rm -f "$f"; t0=$(now)
            "$gt" draco "$d/raw.glb" "$f" --quantize-position "$p" --quantize-normal "$n" \
                > "$log" 2>&1 || { cat "$log" >&2; return 1; } ;;
    esac
    since "$t0" >> "$d/t.$v"
    bytes "$f" >> "$d/b.$v"
    case $v in raw | ours-*)
        sed -n 's/.*(surface) in \([0-9.]*\) s.*/\1/p' "$log" >> "$d/s.$v"
        sed -n 's/^ *read \([0-9.]*\) s,.*/\1/p' "$log" >> "$d/r.$v" ;;
    esac
}

quants=(11-8 14-10 16-12)
variants=(raw gzip)
for q in "${quants[@]}"; do variants+=("ours-$q"); done
for q in "${quants[@]}"; do variants+=("gt-$q"); done
rows=("${variants[@]}")
variants+=(gtstart)
tables=$out/tables.md
{
    echo "tsfsl-convert: $("$conv" --version | head -1), Draco (libdraco-dev) $ourdraco"
    echo "gltf-transform: @gltf-transform/cli $have, draco3dgltf $dracojs; node $(node --version)"
    echo "$runs runs per variant, alternating; $(nproc) CPUs; $(date -u '+%Y-%m-%d %H:%M UTC')"
} | tee "$tables"

for spec in "$@"; do
    name=${spec%%=*} mesh=${spec#*=}
    [ "$name" != "$spec" ] || name=$(basename "$mesh")
    d=$out/$name
    rm -rf "$d" && mkdir -p "$d"
    echo "$name: $mesh" >&2
    # the reference raw file (gzip and gltf-transform start from it), and whether the mesh converts
    if ! "$conv" "$mesh" -o "$d/raw.glb" --no-draco --overwrite > "$d/log.first" 2>&1; then
        { echo; echo "### $name: skipped, \`tsfsl-convert $mesh -o OUT.glb --no-draco\` failed:"
          echo; sed 's/^/    /' "$d/log.first"; } | tee -a "$tables"
        continue
    fi
    for ((i = 0; i < runs; ++i)); do
        for ((k = 0; k < ${#variants[@]}; ++k)); do
            run "${variants[(i + k) % ${#variants[@]}]}"
        done
        echo "  round $((i + 1))/$runs" >&2
    done
    cmp -s "$d/run-raw.glb" "$d/raw.glb" || echo "$name: the raw .glb differs between runs" >&2
    rm -f "$d/run-raw.glb"

    # position errors, validator
    for v in "${rows[@]}"; do
        case $v in ours-* | gt-*)
            node "$out/poserr.cjs" "$gtprefix" "$d/raw.glb" "$d/$v.glb" "$(cut -d- -f2 <<< "$v")" \
                > "$d/err.$v" || echo "$name $v: position error check failed: $(cat "$d/err.$v")" >&2 ;;
        esac
    done
    files=("$d/raw.glb")
    for v in "${variants[@]}"; do case $v in ours-* | gt-*) files+=("$d/$v.glb") ;; esac; done
    valid="validator: not run ($valdir/node_modules/gltf-validator missing: scripts/setup.sh)"
    if [ -d "$valdir/node_modules/gltf-validator" ]; then
        node "$root/tests/validate_gltf.js" "$valdir" "${files[@]}" > "$d/validate.jsonl" || true
        valid=$(python3 -c "import json,sys
r=[json.loads(l) for l in open(sys.argv[1])]
bad=[x['file'] for x in r if x.get('error') or x.get('errors')]
codes=sorted({m.split()[0] for x in r for m in x.get('messages', [])})
print('glTF-Validator on one file of each Draco variant and the raw file: %d files, %d with errors%s, '
      '%d warnings, %d infos%s' % (len(r), len(bad), (' (' + ', '.join(bad) + ')') if bad else '',
      sum(x.get('warnings', 0) for x in r), sum(x.get('infos', 0) for x in r),
      ('; messages: ' + ', '.join(codes)) if codes else ''))" "$d/validate.jsonl")
    fi
    info=$(python3 -c "import json,struct,sys
b=open(sys.argv[1],'rb').read(); n=struct.unpack('<I',b[12:16])[0]; j=json.loads(b[20:20+n])
prims=[p for m in j.get('meshes',[]) for p in m['primitives']]
print('%d patch%s (nodes), %d with triangles; %d triangles, %d vertices' % (len(j['nodes']),
      '' if len(j['nodes']) == 1 else 'es', len(prims),
      sum(j['accessors'][p['indices']]['count'] for p in prims) // 3,
      sum(j['accessors'][p['attributes']['POSITION']]['count'] for p in prims)))" "$d/raw.glb")

    rawb=$(mid < "$d/b.raw")
    {
        echo
        echo "### $name: $info"
        echo
        echo "| output | bytes | of them, Draco streams | vs raw | wall s, median (min–max) | surface s (tsfsl-convert's own) | max position error / bbox diagonal |"
        echo "|---|---:|---:|---:|---:|---:|---:|"
        for v in "${rows[@]}"; do
            b=$(mid < "$d/b.$v")
            [ "$(sort -u "$d/b.$v" | wc -l)" = 1 ] || b="$b (varies: $(sort -g "$d/b.$v" | sed -n '1p;$p' | paste -sd-))"
            case $v in
                raw) label='raw .glb (`--no-draco`), tsfsl-convert'; vs='1.00×' ;;
                gzip) label='the raw .glb, `gzip -9`'; vs=$(smaller "$rawb" "$b") ;;
                ours-*) p=$(cut -d- -f2 <<< "$v") n=$(cut -d- -f3 <<< "$v")
                    label="Draco $p/$n bits, tsfsl-convert"; [ "$v" = ours-14-10 ] && label="$label (the default)"
                    vs=$(smaller "$rawb" "$b") ;;
                gt-*) p=$(cut -d- -f2 <<< "$v") n=$(cut -d- -f3 <<< "$v")
                    label="Draco $p/$n bits, \`gltf-transform draco\` of the raw .glb"; vs=$(smaller "$rawb" "$b") ;;
            esac
            s='—'; [ -s "$d/s.$v" ] && s=$(dash < "$d/s.$v")
            c='—'; case $v in ours-* | gt-*) c=$(group "$(dracobytes "$d/$v.glb")") ;; esac
            e='—'
            [ "$v" = gzip ] && e='0 (lossless)'
            if [ -s "$d/err.$v" ]; then
                e=$(python3 -c "import json,sys
r=json.load(open(sys.argv[1])); s='%.2e' % r['relative']
if r['points'][0] != r['points'][1] or r['triangles'][0] != r['triangles'][1]:
    s += ' (vertices %d vs %d, triangles %d vs %d)' % (*r['points'], *r['triangles'])
if r['ambiguous'] or r['unmatched'] or r['problems']:
    s += (' (%d vertices matched ambiguously, their error only bounded: <= %.2e; %d unmatched%s)'
          % (r['ambiguous'], r['bound_relative'], r['unmatched'], ''.join('; ' + p for p in r['problems'])))
print(s)" "$d/err.$v")
            fi
            echo "| $label | $(group "$b") | $c | $vs | $(dash < "$d/t.$v") | $s | $e |"
        done
        echo
        echo "tsfsl-convert's read of the mesh (in the raw runs): $(dash < "$d/r.raw") s;" \
            "gltf-transform's start-up alone (\`gltf-transform --version\`): $(dash < "$d/t.gtstart") s." \
            "$valid (the validator does not check the Draco streams themselves, KHR_draco_mesh_compression" \
            "being unsupported by it; the position-error check decodes them)."
    } | tee -a "$tables"
done
echo >&2
echo "tables: $tables; files: $out" >&2
