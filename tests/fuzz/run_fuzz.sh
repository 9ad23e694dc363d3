#!/bin/bash
# tests/fuzz/run_fuzz.sh SECONDS — builds the config fuzzer (clang, libFuzzer, ASan, UBSan) in
# build-fuzz/ and runs it for SECONDS on a seed corpus of every config in examples/ and tests/cli/.
# Exits non-zero on a crash, a hang (> 10 s on one input), a leak or a sanitizer report.
set -euo pipefail
seconds=${1:-60}
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
out="$root/build-fuzz"
mkdir -p "$out"
log="$out/build.log"
cmake -S "$root/tests/fuzz" -B "$out" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$log" 2>&1 || { cat "$log"; exit 1; }
cmake --build "$out" >> "$log" 2>&1 || { tail -30 "$log"; exit 1; }
corpus="$out/corpus"
mkdir -p "$corpus"
find "$root/examples" "$root/tests/cli/configs" "$root/tests/viz" -name '*.toml' -exec cp {} "$corpus/" \;
cd "$out"
# -rss_limit_mb: the loader must never need much memory; -timeout: a hang is a failure.
"$out/fuzz_config" "$corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -dict="$root/tests/fuzz/toml.dict" 2>&1 | grep -E "DONE|ERROR|SUMMARY|crash|timeout|stat::|INFO: Seed" | tail -20
