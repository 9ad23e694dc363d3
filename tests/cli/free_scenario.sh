#!/bin/bash
# free_scenario.sh TABLETSIM SOURCE_DIR WORKDIR — the free scenario gets the die run's guards:
#   - SIGTERM and SIGHUP stop it with a checkpoint (exit 5 and the resume hint), and `resume`
#     ends it exactly as the run that never stopped (trajectories.csv and the frame indexes byte
#     for byte);
#   - particles that would diverge or write without end are refused by `check` (exit 2), naming
#     the key: a NaN, a centre behind or within a plane, pellets overlapping or coincident, a
#     speed the time step cannot follow, an output beyond free.max_output_mb, a die section;
#   - a run that diverges stops with exit 4 and a summary.json that says so.
source "$(dirname "${BASH_SOURCE[0]}")/script_start.sh"
drop=$src/examples/free/drop.toml
# A 1.5 s drop (about 3 s of a core), checkpoints every 0.2 s of wall time.
sed 's/^duration = .*/duration = 1.5/; s/^trajectory_interval = .*/trajectory_interval = 1e-3/' "$drop" > "$work/long.toml"
printf '\n[output]\ninterval = 0.05\ncheckpoint_interval = 0.2\n' >> "$work/long.toml"
"$bin" run "$work/long.toml" --out "$work/whole" --quiet 2>/dev/null || fail "the uninterrupted run failed"
for sig in TERM HUP; do
    "$bin" run "$work/long.toml" --out "$work/cut_$sig" 2> "$work/cut_$sig.log" &
    pid=$!
    for _ in $(seq 1 300); do grep -q "checkpoint written (running" "$work/cut_$sig.log" 2>/dev/null && break; sleep 0.05; done
    kill -$sig $pid
    wait $pid
    rc=$?
    [ $rc -eq 5 ] || fail "SIG$sig: exit $rc, expected 5"
    grep -q "Continue with: tabletsim resume $work/cut_$sig" "$work/cut_$sig.log" || fail "SIG$sig: no resume hint"
    [ -e "$work/cut_$sig/trajectories.csv" ] && fail "SIG$sig: trajectories.csv under its final name before the end"
    "$bin" resume "$work/cut_$sig" --quiet 2>/dev/null || fail "SIG$sig: resume failed"
    for f in trajectories.csv particles.pvd walls.pvd; do
        cmp -s "$work/whole/$f" "$work/cut_$sig/$f" || fail "SIG$sig: $f of the resumed run differs"
    done
done

# Refused by check, naming the key.
refuse() {  # NAME SED_EXPRESSION EXPECTED_TEXT
    sed "$2" "$drop" > "$work/$1.toml"
    out=$("$bin" check "$work/$1.toml" 2>&1); rc=$?
    [ $rc -eq 2 ] && grep -qF -- "$3" <<<"$out" || fail "$1: exit $rc, expected 2 with \"$3\": $out"
}
refuse nan 's/^velocity = .*/velocity = [0.0, nan, 0.0]/' "free.particle[0].velocity = [0, nan, 0]: expected finite numbers"
refuse within_plane 's/^position = .*/position = [0.0, 0.0, 1.0e-4]/' "free.particle[0].position: the centre is 0.1 mm from free.plane[0], an overlap of 0.766082 of its radius"
refuse behind_plane 's/^position = .*/position = [0.0, 0.0, -1.0e-3]/' "free.particle[0].position: the centre lies 1 mm behind free.plane[0]"
refuse too_fast 's/^velocity = .*/velocity = [0.0, 0.0, -1.0e6]/' "free.particle[0].velocity: 1e+06 m/s moves it"
refuse output_budget 's/^duration = .*/duration = 20.0/; s/^trajectory_interval = .*/trajectory_interval = 0/' "free.trajectory_interval = 0 s would write about"
refuse die_section 's/^\[free\]/[particles]\ncount = 5\n\n[free]/' "[particles] belongs to the die scenario, and this config has scenario = \"free\""
cat "$drop" > "$work/pair.toml"
printf '\n[[free.particle]]\nposition = [0.0, 0.0, 5.2e-3]\nradius = 0.4275e-3\n\n[[free.particle]]\nposition = [0.0, 0.0, 5.2e-3]\nradius = 0.4275e-3\n' >> "$work/pair.toml"
out=$("$bin" check "$work/pair.toml" 2>&1); rc=$?
[ $rc -eq 2 ] && grep -qF "free.particle[1] and free.particle[0] overlap by 1.53216 of the smaller radius" <<<"$out" \
    && grep -qF "free.particle[2] and free.particle[1] overlap by 2 of the smaller radius (centres 0 mm apart" <<<"$out" || fail "overlapping pellets: exit $rc: $out"

# A run that diverges: two pellets colliding with a guard limit far below their overlap.
cat > "$work/collide.toml" <<'TOML'
name = "collide"
scenario = "free"
[time]
max_overlap_fraction = 0.001
[free]
duration = 0.002
[[free.particle]]
position = [0.0, 0.0, 0.0]
velocity = [1.0, 0.0, 0.0]
radius = 0.4e-3
[[free.particle]]
position = [1.0e-3, 0.0, 0.0]
velocity = [-1.0, 0.0, 0.0]
radius = 0.4e-3
TOML
out=$("$bin" run "$work/collide.toml" --out "$work/collide" --quiet 2>&1); rc=$?
[ $rc -eq 4 ] && grep -q "error: the run diverged: particles 0 and 1 overlap by" <<<"$out" || fail "diverging free run: exit $rc: $out"
grep -q '"status": "diverged"' "$work/collide/summary.json" 2>/dev/null || fail "the diverged free run's summary.json does not say so"
[ $status -eq 0 ] && echo "OK: the free scenario stops, resumes, refuses and guards as die runs do"
exit $status
