#!/bin/bash
# bench/fuzz_readers.sh [RUNS] — the three fuzzers of tests/fuzz over RUNS inputs each (default
# 100000): the config loader, the diameter CSV and the checkpoint reader (seeded from a small run
# made here). Prints each fuzzer's final statistics; exits non-zero on a crash or a hang.
set -euo pipefail
runs=${1:-100000}
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seed="$root/build/bench_fuzz_seed"
"$root/build/src/tabletsim" run "$root/tests/cli/configs/tiny_series.toml" --out "$seed" --overwrite --quiet 2>/dev/null
for target in config diameters checkpoint; do
    echo "== fuzz_$target, $runs inputs"
    FUZZ_RUNS=$runs "$root/tests/fuzz/run_fuzz.sh" "$target" 0 "$seed/checkpoint.h5" "$seed/fill_state.h5"
done
