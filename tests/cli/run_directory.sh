#!/bin/bash
# run_directory.sh TABLETSIM SOURCE_DIR WORKDIR — who may write a run directory, and what
# --overwrite removes:
#   - --overwrite removes only the files the directory's manifest lists (a free run over a die
#     run leaves no fields.vdbseries or rh_maps.pvd naming deleted files; a user's files stay,
#     also inside particles/ and fields/);
#   - a second writer (run --overwrite, resume) of a directory being written is refused with
#     exit 3, naming the holder's pid;
#   - `name = ".."` is refused by check (exit 2), and `--out RUN/new/..` is RUN: refused without
#     --overwrite (exit 3); an empty --out and a name longer than the system allows exit 2.
source "$(dirname "${BASH_SOURCE[0]}")/script_start.sh"
die_case=$src/tests/cli/configs/resume_case.toml
drop=$src/examples/free/drop.toml

# A die run, a user's files beside and inside its output folders, then a free run over it.
"$bin" run "$die_case" --out "$work/run" --quiet 2>/dev/null || fail "die run failed"
[ -f "$work/run/fields.vdbseries" ] && [ -f "$work/run/rh_maps.pvd" ] || fail "the die run wrote no fields"
echo mine > "$work/run/notes.txt"
echo mine > "$work/run/particles/my_particles.txt"
echo mine > "$work/run/fields/my_field.txt"
"$bin" run "$drop" --out "$work/run" --quiet 2>/dev/null && fail "a run into a non-empty directory without --overwrite"
"$bin" run "$drop" --out "$work/run" --overwrite --quiet 2>/dev/null || fail "free run --overwrite failed"
for f in notes.txt particles/my_particles.txt fields/my_field.txt; do
    grep -q mine "$work/run/$f" 2>/dev/null || fail "--overwrite removed the user's $f"
done
for f in fields.vdbseries rh_maps.pvd series.csv series.h5 fill_state.h5 broken_bonds.csv; do
    [ -e "$work/run/$f" ] && fail "--overwrite left the die run's $f"
done
[ "$(ls "$work/run/fields")" = "my_field.txt" ] || fail "fields/ holds more than the user's file: $(ls "$work/run/fields" | head -3)"
[ -f "$work/run/trajectories.csv" ] || fail "the free run wrote no trajectories.csv"
for f in $(grep -o 'file="[^"]*"' "$work/run/particles.pvd" | cut -d'"' -f2); do
    [ -f "$work/run/$f" ] || fail "particles.pvd lists $f, which is missing"
done

# A second writer while a run writes.
"$bin" run "$die_case" --out "$work/busy" --quiet 2>/dev/null &
pid=$!
for _ in $(seq 1 100); do [ -s "$work/busy/.tabletsim.lock" ] && break; sleep 0.05; done
out=$("$bin" run "$die_case" --out "$work/busy" --overwrite --quiet 2>&1); rc=$?
[ $rc -eq 3 ] || fail "a second run into a directory being written: exit $rc, expected 3"
grep -q "another tabletsim (pid $pid) is writing it" <<<"$out" || fail "the refusal does not name pid $pid: $out"
out=$("$bin" resume "$work/busy" --quiet 2>&1); rc=$?
[ $rc -eq 3 ] || fail "resume of a directory being written: exit $rc, expected 3"
grep -q "pid $pid" <<<"$out" || fail "the resume refusal does not name pid $pid: $out"
wait $pid || fail "the first run failed beside the refused writers"
[ -f "$work/busy/summary.json" ] || fail "the first run left no summary.json"

# Names and paths.
sed 's/^name = .*/name = ".."/' "$drop" > "$work/dotdot.toml"
out=$("$bin" check "$work/dotdot.toml" 2>&1); rc=$?
[ $rc -eq 2 ] && grep -q 'name = "..": expected a plain name' <<<"$out" || fail "name = \"..\": exit $rc: $out"
out=$("$bin" run "$drop" --out "$work/run/new/.." --quiet 2>&1); rc=$?
[ $rc -eq 3 ] && grep -q "output directory $work/run: not empty" <<<"$out" || fail "--out RUN/new/..: exit $rc: $out"
out=$("$bin" run "$drop" --out "" --quiet 2>&1); rc=$?
[ $rc -eq 2 ] && grep -qF -- '--out "": expected a directory path' <<<"$out" || fail "--out \"\": exit $rc: $out"
long="$work/$(printf 'y%.0s' $(seq 1 300))"
out=$("$bin" run "$drop" --out "$long" --quiet 2>&1); rc=$?
[ $rc -eq 2 ] && grep -qF "has 300 characters, the system allows 255" <<<"$out" || fail "--out with a 300-character name: exit $rc: $out"
[ $status -eq 0 ] && echo "OK: --overwrite removes only tabletsim's files; one writer at a time; names resolved"
exit $status
