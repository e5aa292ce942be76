#!/usr/bin/env bash
# scripts/fuzz.sh [TARGET|all] [SECONDS]: coverage-guided fuzzing of the parsers (fuzz/README.md).
# Installs clang-15 and libFuzzer (Debian) if missing, builds the fuzz preset (ASan + UBSan), makes
# the seed corpora, and runs each target (default all: tsfsl openfoam vtk fluent json image) for
# SECONDS (default 600, the benchmark's 10 minutes) with -rss_limit_mb=2048 -timeout=10, its
# dictionary (fuzz/dict/TARGET.dict) and leak suppressions (fuzz/TARGET.lsan.supp) where it has
# them. The corpus each target grows is kept in build/fuzz/corpus/TARGET;
# a crash is written to build/fuzz/findings/TARGET/ and fails the script. Each run's last status
# line and final stats (executions, coverage, features) go to build/fuzz/report-TARGET.txt.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
targets=(tsfsl openfoam vtk fluent json image)
which=${1:-all}
seconds=${2:-600}
[ "$which" = all ] || targets=("$which")
if ! command -v clang++-15 > /dev/null || ! dpkg -s libfuzzer-15-dev > /dev/null 2>&1; then
    sudo=$([ "$(id -u)" = 0 ] || echo sudo)
    $sudo apt-get install -y --no-install-recommends clang-15 libfuzzer-15-dev
fi
cmake --preset fuzz > /dev/null
cmake --build --preset fuzz --target tsfsl_fuzz_seeds "${targets[@]/#/tsfsl_fuzz_}"
out=build/fuzz
"$out/fuzz/tsfsl_fuzz_seeds" "$out/seeds" > /dev/null
status=0
for t in "${targets[@]}"; do
    corpus=$out/corpus/$t findings=$out/findings/$t
    mkdir -p "$corpus" "$findings"
    dict=()
    [ -f "fuzz/dict/$t.dict" ] && dict=("-dict=fuzz/dict/$t.dict")
    echo "fuzz: $t for $seconds s"
    supp=
    [ -f "fuzz/$t.lsan.supp" ] && supp=suppressions=$PWD/fuzz/$t.lsan.supp
    if ! ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=$supp "$out/fuzz/tsfsl_fuzz_$t" "$corpus" "$out/seeds/$t" \
        "${dict[@]}" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
        -artifact_prefix="$findings/" -print_final_stats=1 > "$out/$t.log" 2>&1; then
        echo "fuzz: $t: a finding, in $findings (log: $out/$t.log)" >&2
        status=1
    fi
    { echo "## $t ($seconds s)"; grep -E '^#[0-9]+.*(DONE|pulse|NEW|REDUCE)' "$out/$t.log" | tail -1
      grep -E '^stat::' "$out/$t.log"; } > "$out/report-$t.txt"
    cat "$out/report-$t.txt"
done
exit $status
