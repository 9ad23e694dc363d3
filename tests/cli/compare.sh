#!/bin/bash
# compare.sh TABLETSIM SOURCE_DIR WORKDIR — `tabletsim compare` as a user runs it:
#   the same case on 1 and 2 threads is the same result (exit 0 at the default, exact tolerance);
#   another seed differs (exit 1, the table names the quantities outside);
#   a tolerance file decides per quantity (patterns, an exact name over a pattern, ignore, and
#   --rtol over its [default]);
#   two series compare tablet by tablet;
#   bad input exits 2 naming the problem (not a run, a run against a series, an unknown key, a
#   negative tolerance, a bad --align).
set -u
bin=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
status=0
fail() { echo "FAIL: $*"; status=1; }
case=$src/tests/viz/small_die.toml
"$bin" run "$case" --out "$work/a" --threads 1 --quiet || { echo "FAIL: run a"; exit 1; }
"$bin" run "$case" --out "$work/b" --threads 2 --quiet || { echo "FAIL: run b"; exit 1; }
sed 's/^name = .*/&\nseed = 99/' "$case" > "$work/other_seed.toml"
"$bin" run "$work/other_seed.toml" --out "$work/c" --quiet || { echo "FAIL: run c"; exit 1; }

# 1 and 2 threads: the same bits, every quantity.
"$bin" compare "$work/a" "$work/b" > "$work/ab.txt"; rc=$?
[ $rc -eq 0 ] || fail "1 vs 2 threads: exit $rc"; grep -q " 0 outside their tolerance" "$work/ab.txt" || fail "1 vs 2 threads: not 0 outside"
for q in summary.max_upper_force_N series.upper_force bonds.final_strength_sum_N \
         fields.max_compression.solid_fraction.l2_difference; do
    "$bin" compare "$work/a" "$work/b" --rows 1000 | grep -q "^$q " || fail "the table lacks $q"
done

# Another seed: exit 1, the differences named.
"$bin" compare "$work/a" "$work/c" --rows 1000 > "$work/ac.txt"; rc=$?
[ $rc -eq 1 ] || fail "another seed: exit $rc, expected 1"
grep -q "^summary.max_upper_force_N .*OUTSIDE" "$work/ac.txt" || fail "another seed: max_upper_force_N not outside"
grep -q "^summary.wall_time_s .*ignored" "$work/ac.txt" || fail "wall time not ignored"

# A tolerance file: loose patterns pass; an exact name beats them; --rtol beats [default]. (The
# fills of two seeds end at different times: their series are matched along the loading branch.)
cat > "$work/loose.toml" <<'TOML'
[default]
rtol = 1000.0
atol = 1000.0

["*warnings*"]
ignore = true
TOML
"$bin" compare "$work/a" "$work/c" --tolerances "$work/loose.toml" --align position > /dev/null; rc=$?
[ $rc -eq 0 ] || fail "loose tolerances: exit $rc"
{ cat "$work/loose.toml"; printf '\n["summary.max_upper_force_N"]\nrtol = 0.0\n'; } > "$work/strict_one.toml"
"$bin" compare "$work/a" "$work/c" --tolerances "$work/strict_one.toml" --align position > "$work/strict.txt"; rc=$?
[ $rc -eq 1 ] || fail "an exact name's tolerance: exit $rc"
grep -q "^summary.max_upper_force_N .*OUTSIDE" "$work/strict.txt" || fail "the exact name was not judged by its own tolerance"
[ "$(grep -c OUTSIDE "$work/strict.txt")" = 1 ] || fail "more than the one strict quantity outside"
"$bin" compare "$work/a" "$work/c" --tolerances "$work/loose.toml" --align position --rtol 0 --atol 0 > /dev/null; rc=$?
[ $rc -eq 1 ] || fail "--rtol 0 --atol 0 over the file's default: exit $rc"

# Two series, tablet by tablet.
"$bin" series "$src/tests/cli/configs/tiny_series.toml" --out "$work/s1" --quiet || fail "series 1"
"$bin" series "$src/tests/cli/configs/tiny_series.toml" --out "$work/s2" --quiet || fail "series 2"
"$bin" compare "$work/s1" "$work/s2" --rows 1000 > "$work/series.txt"; rc=$?
[ $rc -eq 0 ] || fail "two equal series: exit $rc"
grep -q "^series_table\[0\].max_force_kN " "$work/series.txt" || fail "series table not compared"
grep -q "/summary.S_t " "$work/series.txt" || fail "tablets not compared"

# Bad input.
expect() { local want=$1 text=$2; shift 2; local out; out=$("$@" 2>&1); local rc=$?
    [ $rc -eq "$want" ] || fail "$* → exit $rc, expected $want: $out"
    grep -qF -- "$text" <<<"$out" || fail "$* → message lacks '$text': $out"; }
expect 2 "is neither a run directory" "$bin" compare "$work/a" "$src/tests"
expect 2 "compare two runs or two series" "$bin" compare "$work/a" "$work/s1"
printf '["summary.S_t"]\nrtl = 0.1\n' > "$work/typo.toml"
expect 2 "unknown key \`rtl\`; expected rtol, atol or ignore" "$bin" compare "$work/a" "$work/b" --tolerances "$work/typo.toml"
printf '["series.*"]\natol = -1.0\n' > "$work/negative.toml"
expect 2 "expected a number ≥ 0" "$bin" compare "$work/a" "$work/b" --tolerances "$work/negative.toml"
expect 2 "expected time or position" "$bin" compare "$work/a" "$work/b" --align speed
"$bin" compare "$work/a" "$work/b" --align position > /dev/null || fail "--align position: exit $?"
[ $status -eq 0 ] && echo "OK: compare judges every quantity by its tolerance; bad input exits 2"
exit $status
