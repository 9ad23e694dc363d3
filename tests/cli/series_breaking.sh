#!/bin/bash
# series_breaking.sh TABLETSIM SOURCE WORKDIR — a series with diametral tests: series_table.csv's
# breaking force and σ_t per thickness are the mean and sample sd of every test of every packing
# at that thickness (read from the tablets' summary.json), and series_table.md shows them beside
# the measured table's breaking forces; each warning a tablet gives is printed with its name, and
# a tablet refused (a platen too fast) is named in the series' error.
set -u
bin=$1 src=$2 work=$3
rm -rf "$work"
"$bin" series "$src/tests/cli/configs/tiny_series_breaking.toml" --out "$work" --quiet 2> "$work.stderr" || { echo "FAIL: series failed"; cat "$work.stderr"; exit 1; }
/usr/bin/python3 - "$work" "$work.stderr" <<'PY'
import csv, glob, json, os, statistics, sys
work = sys.argv[1]
printed = open(sys.argv[2]).read().splitlines()
rows = {round(float(r["thickness_mm"]), 2): r for r in csv.DictReader(open(f"{work}/series_table.csv"))}
ok = True
for h in (2.10, 1.90):
    forces, sigmas, broke = [], [], 0
    for f in glob.glob(f"{work}/seed*_h{h:.2f}mm/summary.json"):
        for t in json.load(open(f))["breaking_tests"]:
            forces.append(t["breaking_force_N"]); sigmas.append(t["tensile_strength_MPa"]); broke += t["broke"]
    r = rows[h]
    for name, values in (("breaking_force", forces), ("tensile_strength", sigmas)):
        unit = "N" if name == "breaking_force" else "MPa"
        mean, sd = statistics.mean(values), statistics.stdev(values)
        got_mean, got_sd = float(r[f"{name}_{unit}"]), float(r[f"{name}_sd_{unit}"])
        if abs(got_mean - mean) > 1e-5 * abs(mean) + 1e-12 or abs(got_sd - sd) > 1e-5 * sd + 1e-12:
            print(f"FAIL: {h} mm {name}: table {got_mean} ± {got_sd}, tests {mean} ± {sd}"); ok = False
    if int(r["tests"]) != len(forces) or len(forces) != 4 or int(r["tests_broken"]) != broke:
        print(f"FAIL: {h} mm: {r['tests']} tests ({r['tests_broken']} broken) in the table, {len(forces)} ({broke}) in the summaries"); ok = False
warned = 0
for f in glob.glob(f"{work}/seed*/summary.json"):
    tablet = os.path.basename(os.path.dirname(f))
    for w in json.load(open(f))["warnings"]:
        warned += 1
        if f"warning: {tablet}: {w}" not in printed:
            print(f"FAIL: {tablet}'s warning was not printed with its name: {w}"); ok = False
if warned == 0:
    print("FAIL: no tablet warned (the tests' travel of 0.05·D should leave them unbroken)"); ok = False
sys.exit(0 if ok else 1)
PY
status=$?
grep -q '^| 2.10 | [0-9.]* ± [0-9.]* | [0-9.]* ± [0-9.]* | [0-4] of 4 | 22 ± 4 |$' "$work/series_table.md" || { echo "FAIL: no breaking row at 2.10 mm beside the measured 22 ± 4 N"; cat "$work/series_table.md"; status=1; }
# A tablet whose test would not be quasi-static stops the series with exit 2, its message naming
# the tablet (the thinnest run first, both packings at once), the key and a speed that passes.
fast=$work.fast
rm -rf "$fast" && mkdir -p "$fast"
sed 's/^platen_speed = 0.005$/platen_speed = 0.5/' "$src/tests/cli/configs/tiny_series_breaking.toml" > "$fast/series.toml"
cp "$src/tests/cli/configs/tiny_measured.csv" "$fast/"
"$bin" series "$fast/series.toml" --out "$fast/out" --quiet 2> "$fast/log"
code=$?
[ $code -eq 2 ] || { echo "FAIL: a series with a platen too fast exited $code, expected 2"; status=1; }
grep -q "^error: seed[12]_h1.90mm: breaking_test.platen_speed = 0.5 m/s: .* above 0.001.* use at most" "$fast/log" || { echo "FAIL: the refusal does not name its tablet: $(cat "$fast/log")"; status=1; }
"$bin" report "$work" > /dev/null || { echo "FAIL: report failed"; status=1; }
[ -s "$work/figures/breaking_vs_thickness.png" ] || { echo "FAIL: report: no figures/breaking_vs_thickness.png"; status=1; }
[ $status -eq 0 ] && echo "OK: the series' breaking forces are its tests' mean ± sd; a refused tablet is named"
exit $status
