#!/bin/bash
# breaking_test.sh TABLETSIM SOURCE WORKDIR — the phases after the cycle on a small tablet
# (tests/cli/configs/breaking_case.toml): ejection, relaxation and two diametral tests.
#   - the summary's breaking force is breaking.csv's peak before the drop (press-equivalent =
#     simulated / 0.001); after the drop the platen travels on 2 % of D or to its stroke's end;
#     σ_t is Fell–Newton's 2F/(πDt) of the summary's F, D and t, the peak ejection force is
#     ejection.csv's;
#   - the share of the loaded plane's bonds broken by the peak and by the end is the frames' and
#     breaking_bonds.csv's; a test that did not break is warned of, naming the keys;
#   - the relaxed tablet is at rest: the "relaxed" frame's translational kinetic energy per
#     particle, from its velocities and radii, is below fill.ke_threshold;
#   - 1 and 2 threads give the same bytes (this tablet lies below the force pass's team
#     threshold, so both step on one thread; a team's bits after the cycle are shown by
#     Determinism.EjectionRelaxationAndABreakingTestAreTheSameOnOneAndTwoThreads); a run stopped
#     in the ejection (exit 5) and resumed from the end-of-cycle checkpoint ends byte for byte as
#     the uninterrupted one;
#   - a platen speed whose inertial number exceeds 1e-3 exits 2 naming the key and a speed;
#   - a tablet not at rest within ejection.relaxation_max_time is tested as it is, with a warning.
set -u
bin=$1 src=$2 work=$3
config=$src/tests/cli/configs/breaking_case.toml
rm -rf "$work" && mkdir -p "$work"
status=0
fail() { echo "FAIL: $*"; status=1; }

"$bin" run "$config" --out "$work/one" --quiet --threads 1 2> "$work/one.log" || { cat "$work/one.log"; echo "FAIL: run failed"; exit 1; }
"$bin" run "$config" --out "$work/two" --quiet --threads 2 2> /dev/null || { echo "FAIL: 2-thread run failed"; exit 1; }

for f in breaking.csv breaking_bonds.csv ejection.csv series.csv broken_bonds.csv events.json particles.pvd bonds.pvd walls.pvd; do
    [ -f "$work/one/$f" ] || fail "$f missing"
    cmp -s "$work/one/$f" "$work/two/$f" || fail "$f differs between 1 and 2 threads"
done
for d in particles bonds walls; do
    diff -rq "$work/one/$d" "$work/two/$d" > /dev/null || fail "$d/ differs between 1 and 2 threads"
done
strip() { grep -v -E 'wall_time|"threads"' "$1"; }
diff <(strip "$work/one/summary.json") <(strip "$work/two/summary.json") > /dev/null || fail "summary.json differs between 1 and 2 threads"

/usr/bin/python3 - "$work/one" <<'PY' || status=1
import csv, json, math, sys
run = sys.argv[1]
s = json.load(open(f"{run}/summary.json"))
rows = list(csv.DictReader(open(f"{run}/breaking.csv")))
ok = True
def check(cond, what):
    global ok
    if not cond:
        print("FAIL:", what); ok = False
tests = s["breaking_tests"]
events = json.load(open(f"{run}/events.json"))["events"]
check(len(tests) == 2, f"{len(tests)} tests, expected 2 orientations")
check(any(t["broke"] for t in tests), "no test broke")
peaks = []
for t in tests:
    mine = [r for r in rows if float(r["orientation_deg"]) == t["orientation_deg"]]
    check(len(mine) > 10, f"orientation {t['orientation_deg']}: {len(mine)} rows")
    if t["broke"]:
        # The platen travels on after_break_strain (0.02) of D after the drop, or to the end of
        # its stroke (max_strain·D + gap), and the breaking force is the peak before the drop.
        tb, v, D = t["time_of_break_s"], 0.005, s["tablet_diameter_m"]
        after = float(mine[-1]["t"]) - tb
        stroke_done = float(mine[-1]["platen_travel"]) >= 0.1 * D + 2e-5 - v * 1e-4
        check(after <= 0.02 * D / v + 1e-4 and (after >= 0.02 * D / v - 1e-4 or stroke_done),
              f"orientation {t['orientation_deg']}: the test ran {after:.4g} s after the drop, "
              f"expected {0.02 * D / v:.4g} s or to the end of the stroke")
        mine = [r for r in mine if float(r["t"]) <= tb + 1e-12]
        names = [e["event"] for e in events if tb - 1e-12 <= e["time"]]
        check(names[:2] == ["broken", "test_end"], f"events after the drop: {names[:2]}")
    peak = max(float(r["platen_force"]) for r in mine)
    check(abs(peak - t["breaking_force_simulated_N"]) <= 1e-9 * peak,
          f"summary's breaking force {t['breaking_force_simulated_N']} is not breaking.csv's peak {peak}")
    check(abs(t["breaking_force_N"] - peak / 0.001) <= 1e-6 * t["breaking_force_N"], "press-equivalent force is not simulated / force_scale")
    check(peak > 0, "no platen force")
    peaks.append(t["breaking_force_N"])
mean = sum(peaks) / len(peaks)
check(abs(s["breaking_force_N"] - mean) <= 1e-9 * mean, "breaking_force_N is not the mean over orientations")
sd = math.sqrt(sum((p - mean) ** 2 for p in peaks) / (len(peaks) - 1))
check(abs(s["breaking_force_sd_N"] - sd) <= 1e-6 * max(sd, 1e-12), "breaking_force_sd_N is not the sample sd")
D, t = s["tablet_diameter_m"], s["tablet_thickness_m"]
check(abs(s["tensile_strength_MPa"] - 2 * mean / (math.pi * D * t) / 1e6) <= 1e-9 * s["tensile_strength_MPa"], "σ_t is not 2F/(πDt)")
check(4.9e-3 < D < 8e-3 and 2.9e-3 < t < 6e-3, f"ejected tablet {D*1e3:.3f} × {t*1e3:.3f} mm")
ej = list(csv.DictReader(open(f"{run}/ejection.csv")))
peak_ej = max(float(r["lower_force"]) for r in ej)
# (the peak is taken every step, the table's rows every millisecond)
check(peak_ej <= s["ejection_force_max_simulated_N"] <= 1.02 * peak_ej, "peak ejection force is not ejection.csv's")
check(float(ej[-1]["lower_punch_z"]) == 6e-3 or abs(float(ej[-1]["lower_punch_z"]) - 6e-3) < 1e-12, "the lower punch does not end at the die table")
check(s["inertial_number_max"] < 1e-3, "inertial number above 1e-3")
# The loaded plane's bonds broken, from the frames and breaking_bonds.csv: the bonds of the
# test_start frame whose ends lie on the two sides of the plane x = the mass centre's x (the load
# along z, the axis along y), and the share of them in the broken-bond log by the peak and in all.
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
def read(path):
    r = vtkXMLPolyDataReader(); r.SetFileName(path); r.Update(); return r.GetOutput()
starts = [e["frame"] for e in events if e["event"] == "test_start"]
logged = list(csv.DictReader(open(f"{run}/breaking_bonds.csv")))
for t, frame in zip(tests, starts):
    p = read(f"{run}/particles/particles_{frame:06d}.vtp")
    x = vtk_to_numpy(p.GetPoints().GetData())[:, 0]
    w = vtk_to_numpy(p.GetPointData().GetArray("radius")) ** 3
    xc = float((x * w).sum() / w.sum())
    side = dict(zip(vtk_to_numpy(p.GetPointData().GetArray("id")).tolist(), (x < xc).tolist()))
    cd = read(f"{run}/bonds/bonds_{frame:06d}.vtp").GetCellData()
    ends = zip(vtk_to_numpy(cd.GetArray("id_a")).tolist(), vtk_to_numpy(cd.GetArray("id_b")).tolist())
    plane = {tuple(sorted(e)) for e in ends if side[e[0]] != side[e[1]]}
    mine = [r for r in logged if float(r["orientation_deg"]) == t["orientation_deg"]]
    def share(rows):
        return len(plane & {tuple(sorted((int(r["id_a"]), int(r["id_b"])))) for r in rows}) / len(plane)
    at_peak = share([r for r in mine if float(r["t"]) <= t["time_of_peak_s"] + 1e-12])
    check(len(plane) > 10, f"orientation {t['orientation_deg']}: {len(plane)} bonds across the loaded plane")
    check(abs(t["plane_bonds_broken_at_peak"] - at_peak) <= 1e-12,
          f"orientation {t['orientation_deg']}: plane_bonds_broken_at_peak {t['plane_bonds_broken_at_peak']} is not the frames' and log's {at_peak}")
    check(abs(t["plane_bonds_broken"] - share(mine)) <= 1e-12,
          f"orientation {t['orientation_deg']}: plane_bonds_broken {t['plane_bonds_broken']} is not the frames' and log's {share(mine)}")
# A test that did not break is said so, naming the keys that would follow it further.
unbroken = sum(not t["broke"] for t in tests)
said = [w for w in s["warnings"] if "breaking tests did not break" in w]
check(len(said) == (1 if unbroken else 0), f"{unbroken} tests unbroken, warnings: {said}")
if said:
    check(said[0].startswith(f"{unbroken} of {len(tests)} breaking tests") and "breaking_test.max_strain = 0.1" in said[0]
          and "breaking_test.force_drop" in said[0], f"warning: {said[0]}")
sys.exit(0 if ok else 1)
PY

# The relaxed frame: at rest by the fill's criterion, from the frame's own velocities.
relaxed=$(/usr/bin/python3 -c "import json; e=[x for x in json.load(open('$work/one/events.json'))['events'] if x['event']=='relaxed']; print('%06d' % e[0]['frame'])")
pvpython - "$work/one/particles/particles_$relaxed.vtp" <<'PY' 2>/dev/null || status=1
import math, sys
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
r = vtkXMLPolyDataReader(); r.SetFileName(sys.argv[1]); r.Update()
pd = r.GetOutput().GetPointData()
v = vtk_to_numpy(pd.GetArray("velocity")); rad = vtk_to_numpy(pd.GetArray("radius"))
mass = 1530.0 * 4.0 / 3.0 * math.pi * rad ** 3
ke = float((0.5 * mass * (v ** 2).sum(axis=1)).mean())
if not ke < 1e-13:
    print(f"FAIL: relaxed frame's kinetic energy per particle {ke:.3g} J, not below 1e-13 J"); sys.exit(1)
PY

# Stopped in the ejection (at a step between the end of the cycle and the ejected tablet), resumed.
stop=$(/usr/bin/python3 -c "import json; s=json.load(open('$work/one/summary.json')); print(s['fill_steps'] + s['compression_steps'] + s['ejection_steps'] // 2)")
"$bin" run "$config" --out "$work/cut" --quiet --stop-after-step "$stop" 2> "$work/cut.log"
rc=$?
[ $rc -eq 5 ] || fail "exit $rc when stopped in the ejection, expected 5"
grep -q "tabletsim resume $work/cut" "$work/cut.log" || fail "no resume hint: $(cat "$work/cut.log")"
[ -f "$work/cut/summary.json" ] && fail "a stopped run wrote summary.json"
"$bin" resume "$work/cut" --quiet 2> /dev/null || fail "resume failed"
for f in breaking.csv breaking_bonds.csv ejection.csv series.csv events.json particles.pvd bonds.pvd walls.pvd; do
    cmp -s "$work/one/$f" "$work/cut/$f" || fail "$f of the resumed run differs"
done
for d in particles bonds walls; do
    diff -rq "$work/one/$d" "$work/cut/$d" > /dev/null || fail "$d/ of the resumed run differs"
done
diff <(strip "$work/one/summary.json") <(strip "$work/cut/summary.json") > /dev/null || fail "summary.json of the resumed run differs"

# A platen fast enough to make the test dynamic is refused with the key and a speed that is not.
sed 's/^platen_speed = 0.005$/platen_speed = 0.5/' "$config" > "$work/fast.toml"
"$bin" run "$work/fast.toml" --out "$work/fast" --quiet 2> "$work/fast.log"
rc=$?
[ $rc -eq 2 ] || fail "exit $rc for a platen at 0.5 m/s, expected 2"
grep -q "breaking_test.platen_speed = 0.5 m/s: the test's inertial number is .* above 0.001.*use at most" "$work/fast.log" || fail "message: $(cat "$work/fast.log")"
[ -f "$work/fast/series.csv" ] || fail "the refused test lost the cycle's series.csv"

# A tablet given too little time to come to rest is measured and tested as it is, with a warning.
sed 's/^speed = 0.1 .*$/speed = 0.1\nrelaxation_max_time = 0.001/' "$config" > "$work/restless.toml"
"$bin" run "$work/restless.toml" --out "$work/restless" --quiet --from-fill "$work/one/fill_state.h5" 2> "$work/restless.log" || fail "a restless tablet stopped the run: $(cat "$work/restless.log")"
grep -q "did not come to rest within ejection.relaxation_max_time = 0.001 s.*measured and tested as it is" "$work/restless.log" || fail "no warning: $(cat "$work/restless.log")"
/usr/bin/python3 -c "import json,sys; s=json.load(open('$work/restless/summary.json')); sys.exit(0 if s['relaxed_at_rest'] is False and len(s['breaking_tests']) == 2 and any('come to rest' in w for w in s['warnings']) else 1)" || fail "summary of the restless tablet"

# The report shows the test: its force–travel figure and the breaking force among the results.
"$bin" report "$work/one" > /dev/null || fail "report failed"
[ -s "$work/one/figures/breaking_test.png" ] || fail "report: no figures/breaking_test.png"
grep -q "breaking force, mean over orientations" "$work/one/report.md" || fail "report.md lacks the breaking force"

[ $status -eq 0 ] && echo "OK: ejection, relaxation and tests consistent, same bytes on 1 and 2 threads and after a resume"
exit $status
