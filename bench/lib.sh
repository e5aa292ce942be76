# lib.sh: what the benchmark scripts share (sourced, not run).
# median: "median (min-max)" of the numbers on stdin, one per line; mid: the median alone.
median() { sort -g | awk '{v[NR] = $1} END {printf "%.3f (%.3f-%.3f)", (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2, v[1], v[NR]}'; }
mid() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
# jget FILE KEY.PATH: a value of a JSON file (one JSON object, or the last line of JSON lines)
jget() { python3 -c "import json,sys
t=open(sys.argv[1]).read().strip()
try: d=json.loads(t)
except ValueError: d=json.loads(t.splitlines()[-1])
for k in sys.argv[2].split('.'): d=d[int(k)] if isinstance(d, list) else d[k]
print(d)" "$1" "$2"; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {if (b > 0) printf "%.2fx", a / b; else printf "n/a"}'; }
# timed NAME CMD...: runs CMD, appends "wall_s rss_kib" to $tmp/NAME, stdout to $tmp/NAME.stdout
timed() {
    local tname=$1; shift
    /usr/bin/time -f '%e %M' -o "$tmp/time" "$@" > "$tmp/$tname.stdout" 2> "$tmp/err" ||
        { echo "failed: $*" >&2; cat "$tmp/err" >&2; return 1; }
    cat "$tmp/time" >> "$tmp/$tname"
}
# gl_runner: the prefix the GL tools (tsfsl-view) run under: $GL_RUN if set, else "xvfb-run -a"
# where there is no display, else nothing (the caller word-splits it: $gl "$view" ...)
gl_runner() {
    if [ -n "${GL_RUN-}" ]; then echo "$GL_RUN"; elif [ -z "${DISPLAY:-}" ]; then echo "xvfb-run -a"; fi
}
