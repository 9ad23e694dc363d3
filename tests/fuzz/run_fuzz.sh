#!/bin/bash
# tests/fuzz/run_fuzz.sh TARGET SECONDS [SEED...] — builds the fuzzers (clang, libFuzzer, ASan,
# UBSan) in build-fuzz/ and runs fuzz_TARGET for SECONDS:
#   config       on every config in examples/ and tests/ (and the TOML dictionary);
#   diameters    on a few diameter lists;
#   checkpoint   on the SEED files (checkpoint.h5 and fill_state.h5 of a small run).
# With FUZZ_RUNS=N in the environment it runs N inputs instead (bench/fuzz_readers.sh).
# Exits non-zero on a crash, a hang (> 10 s on one input), a leak or a sanitizer report.
# tests/fuzz/run_fuzz.sh build — only builds the three (scripts/test, before ctest).
set -euo pipefail
target=$1
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="$root/build-fuzz"
mkdir -p "$out"
log="$out/build.log"
cmake -S "$root/tests/fuzz" -B "$out" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$log" 2>&1 || { cat "$log"; exit 1; }
only=(--target "fuzz_$target")
[ "$target" = build ] && only=()
cmake --build "$out" "${only[@]}" >> "$log" 2>&1 || { tail -30 "$log"; exit 1; }
[ "$target" = build ] && exit 0
seconds=$2
shift 2
corpus="$out/corpus_$target"
rm -rf "$corpus" && mkdir -p "$corpus"
extra=()
case $target in
  config)
    find "$root/examples" "$root/tests/cli/configs" "$root/tests/viz" -name '*.toml' -exec cp {} "$corpus/" \;
    extra=(-dict="$root/tests/fuzz/toml.dict") ;;
  diameters)
    printf 'diameter_m\n0.00071\n0.0009\n1.0e-3\n' > "$corpus/header.csv"
    printf '0.0008, 1\n# comment\n\n0.00085;2\n' > "$corpus/cells.csv"
    printf '1e-3\n-1\nnan\ninf\n1e400\n' > "$corpus/bad.csv" ;;
  checkpoint)
    for seed in "$@"; do cp "$seed" "$corpus/$(basename "$seed")"; done ;;
  *) echo "unknown fuzz target $target (config, diameters, checkpoint)"; exit 2 ;;
esac
cd "$out"
# -rss_limit_mb: the readers must never need much memory; -timeout: a hang is a failure.
budget=(-max_total_time="$seconds")
[ -n "${FUZZ_RUNS:-}" ] && budget=(-runs="$FUZZ_RUNS")
"$out/fuzz_$target" "$corpus" "${budget[@]}" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 "${extra[@]}" 2>&1 | grep -E "DONE|ERROR|SUMMARY|crash|timeout|stat::|INFO: Seed" | tail -20
