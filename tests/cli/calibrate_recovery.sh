#!/bin/bash
# calibrate_recovery.sh TABLETSIM SOURCE_DIR WORKDIR — known constants recovered from a curve
# tabletsim made: calibrate_truth.toml pressed with k = 20.7 N/m, a = 20000 1/m, A = 0.003105 N,
# B = 0.1 and wall friction 0.3 gives the "press" curve. On the same packing:
#  1. from calibrate_start.toml (k = 40, a = 15000, A = 0.006, B = 0.2), --fit k,a,A,B must bring
#     the curve within log-rms 0.05 of the synthetic one and B within 10 % of 0.1;
#  2. from the truth with the wall friction at 0.45, --fit wall_friction must find 0.3 within 2 %;
# every stage stopped by a rule it names, calibrated.toml carrying the fitted constants, and
# `tabletsim report` drawing the calibration's three figures.
source "$(dirname "$0")/script_start.sh"
configs="$src/tests/cli/configs"
"$bin" run "$configs/calibrate_truth.toml" --out "$work/truth" --quiet --threads 1 \
    || { echo "FAIL: the synthetic press run failed"; exit 1; }
# The run's series.csv as a press would export it (position in mm, forces in kN).
python3 - "$work/truth/series.csv" "$work/curve.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
with open(sys.argv[2], "w") as out:
    out.write("punch_position_mm,upper_force_kN,lower_force_kN\n")
    for r in rows:
        out.write("%.9g,%s,%s\n" % (1e3 * float(r["upper_punch_z"]), r["upper_force_press"],
                                    r["lower_force_press"]))
PY
"$bin" calibrate "$configs/calibrate_start.toml" --curve "$work/curve.csv" --fit k,a,A,B \
    --from-fill "$work/truth/fill_state.h5" --starts 1 --out "$work/cal" --quiet > "$work/cal.txt" \
    || { echo "FAIL: calibrate exited $?"; cat "$work/cal.txt"; exit 1; }
sed 's/^name = .*/name = "calibrate_friction_start"\n[materials.wall]\nfriction = 0.45/' \
    "$configs/calibrate_truth.toml" > "$work/friction_start.toml"
"$bin" calibrate "$work/friction_start.toml" --curve "$work/curve.csv" --fit wall_friction \
    --from-fill "$work/truth/fill_state.h5" --starts 1 --out "$work/cal_friction" --quiet \
    > "$work/cal_friction.txt" || { echo "FAIL: calibrate --fit wall_friction exited $?"; exit 1; }
python3 - "$work" <<'PY' || status=1
import csv, json, math, sys
work = sys.argv[1]
j = json.load(open(f"{work}/cal/calibration.json"))
fit, ok = j["fitted"], True
def check(cond, what):
    global ok
    print(("ok:   " if cond else "FAIL: ") + what)
    ok &= cond
check(sorted(fit) == ["A", "B", "a", "k"], f"the constants asked for fitted: {sorted(fit)}")
check(j["held"]["wall_friction"] == 0.3, "the wall friction held at the config's 0.3")
check(j["residual_log_rms"] <= 0.05, f"residual log-rms {j['residual_log_rms']:.4f} <= 0.05")
check(abs(fit["B"] / 0.1 - 1) <= 0.10, f"B = {fit['B']:.4f} within 10 % of 0.1")
jf = json.load(open(f"{work}/cal_friction/calibration.json"))
mu = jf["fitted"]["wall_friction"]
check(abs(mu / 0.3 - 1) <= 0.02, f"wall friction from 0.45: {mu:.4f} within 2 % of 0.3")
for s in j["stages"] + jf["stages"]:
    check(s["stop"] in ("converged", "no_progress") and s["trials"] <= j["stop_rules"]["max_trials_per_stage"],
          f"stage {s['evidence']} stopped: {s['stop']} after {s['trials']} trials")
# Independently of the calibration's own residuals: the simulated curve it wrote against the
# synthetic one at equal punch position on the loading branch, above 5 % of the max force.
def branch(path, zkey, fkey):
    rows = [(float(r[zkey]), float(r[fkey])) for r in csv.DictReader(open(path))]
    turn = min(range(len(rows)), key=lambda i: rows[i][0])
    return rows[:turn + 1]
meas = branch(f"{work}/curve.csv", "punch_position_mm", "upper_force_kN")
sim = branch(f"{work}/cal/simulated_curve.csv", "punch_position_mm", "upper_force_kN")
top = max(f for _, f in meas)
def at(z):
    for (z0, f0), (z1, f1) in zip(sim, sim[1:]):
        if z1 <= z <= z0:
            return f0 + (f1 - f0) * (z0 - z) / (z0 - z1) if z0 > z1 else f1
    return sim[-1][1]
r = [math.log(max(at(z), 1e-3 * f) / f) for z, f in meas if f >= 0.05 * top]
rms = math.sqrt(sum(x * x for x in r) / len(r))
check(rms <= 0.05, f"simulated_curve.csv against the synthetic curve: log-rms {rms:.4f} over {len(r)} loading points <= 0.05")
sys.exit(0 if ok else 1)
PY
"$bin" check "$work/cal/calibrated.toml" > /dev/null || fail "calibrated.toml does not pass check"
python3 - "$work/cal" <<'PY' || fail "calibrated.toml does not carry the fitted constants"
import json, sys, tomllib
d = sys.argv[1]
fit = json.load(open(f"{d}/calibration.json"))["fitted"]
toml = tomllib.load(open(f"{d}/calibrated.toml", "rb"))["materials"]
for m in ("pellet", "wall"):
    for key in ("k", "a", "A", "B"):
        assert toml[m][key] == fit[key], (m, key, toml[m][key], fit[key])
assert toml["wall"]["friction"] == 0.3
PY
"$bin" report "$work/cal" > /dev/null || fail "tabletsim report on the calibration directory failed"
for figure in calibration_equal_position calibration_curves calibration_residuals; do
    /usr/bin/python3 "$src/tests/viz/check_png.py" "$work/cal/figures/$figure.png" --min-fraction 0.01 \
        > /dev/null || fail "$figure.png is missing or blank"
done
exit $status
