#!/bin/bash
# interrupt_resume.sh TABLETSIM CONFIG WORKDIR MODE — a run stopped mid-compression and resumed
# ends exactly like one that never stopped: series.csv, broken_bonds.csv and every index
# byte for byte (no gaps, no duplicates), the summary's results equal.
#   MODE term: SIGTERM after a mid-compression checkpoint; expects exit code 5 and the hint
#              "tabletsim resume".
#   MODE kill: SIGKILL after a mid-compression checkpoint (no clean-up at all).
set -u
bin=$1 config=$2 work=$3 mode=$4
rm -rf "$work" && mkdir -p "$work"
"$bin" run "$config" --out "$work/whole" --quiet || { echo "FAIL: reference run failed"; exit 1; }

"$bin" run "$config" --out "$work/cut" 2> "$work/cut.log" &
pid=$!
for _ in $(seq 1 600); do  # up to 60 s for a checkpoint inside the compaction
    grep -q "checkpoint written (compressing" "$work/cut.log" 2>/dev/null && break
    sleep 0.1
done
grep -q "checkpoint written (compressing" "$work/cut.log" || { echo "FAIL: no mid-compression checkpoint"; kill -9 $pid; exit 1; }
if [ "$mode" = term ]; then kill -TERM $pid; else kill -9 $pid; fi
wait $pid
rc=$?
if [ "$mode" = term ]; then
    [ $rc -eq 5 ] || { echo "FAIL: exit code $rc after SIGTERM, expected 5"; cat "$work/cut.log"; exit 1; }
    grep -q "Continue with: tabletsim resume $work/cut" "$work/cut.log" || { echo "FAIL: no resume hint"; cat "$work/cut.log"; exit 1; }
else
    [ $rc -eq 137 ] || { echo "FAIL: exit code $rc after SIGKILL, expected 137"; exit 1; }
fi
[ -f "$work/cut/summary.json" ] && { echo "FAIL: an interrupted run wrote summary.json"; exit 1; }
"$bin" resume "$work/cut" --quiet || { echo "FAIL: resume failed"; exit 1; }

status=0
for f in series.csv broken_bonds.csv particles.pvd bonds.pvd walls.pvd rh_maps.pvd fields.vdbseries events.json; do
    cmp -s "$work/whole/$f" "$work/cut/$f" || { echo "FAIL: $f differs"; status=1; }
done
# Every frame file the index lists exists and no extra frames are left over.
for d in particles bonds walls fields; do
    [ "$(ls "$work/whole/$d" | wc -l)" = "$(ls "$work/cut/$d" | wc -l)" ] || { echo "FAIL: $d/ holds a different number of files"; status=1; }
done
strip() { grep -v -E 'wall_time|"threads"' "$1"; }
diff <(strip "$work/whole/summary.json") <(strip "$work/cut/summary.json") || { echo "FAIL: summary differs"; status=1; }
# The resumed run's wall time counts both parts, so it exceeds its compaction's.
/usr/bin/python3 -c "import json,sys; s=json.load(open('$work/cut/summary.json')); sys.exit(0 if s['wall_time_s'] > s['compression_wall_time_s'] > 0 else 1)" \
    || { echo "FAIL: wall_time_s of the resumed run is not above its compression_wall_time_s"; status=1; }
[ $status -eq 0 ] && echo "OK: $mode mid-compression, resumed run identical to the uninterrupted one"
exit $status
