#!/bin/bash
# disk_full.sh TABLETSIM CONFIG WORKDIR SIZE — a run whose disk fills up mid-compression stops with
# exit 3 and a message naming the file; no file under a final name is half-written (every one
# equals the uninterrupted run's, byte for byte, or is an index that lists only frames present);
# no temporary file is left; and once there is space, `resume` finishes the run exactly as the
# uninterrupted one. The full disk is a tmpfs of SIZE (e.g. 1600k) mounted in a private mount namespace
# (unshare -rm: no root needed); where that is not possible the test is skipped (exit 77).
set -u
bin=$1 config=$2 work=$3 size=$4
rm -rf "$work" && mkdir -p "$work"
unshare -rm true 2>/dev/null || { echo "SKIP: unshare -rm is not permitted here"; exit 77; }
"$bin" run "$config" --out "$work/whole" --quiet 2>/dev/null || { echo "FAIL: reference run failed"; exit 1; }

unshare -rm bash -s "$bin" "$config" "$work" "$size" <<'INNER'
set -u
bin=$1 config=$2 work=$3 size=$4
mkdir -p "$work/small"
mount -t tmpfs -o size=$size tmpfs "$work/small" || { echo "SKIP: cannot mount a tmpfs"; exit 77; }
"$bin" run "$config" --out "$work/small/run" > "$work/full.log" 2>&1
rc=$?
status=0
[ $rc -eq 3 ] || { echo "FAIL: exit code $rc on a full disk, expected 3"; cat "$work/full.log"; exit 1; }
grep -q "No space left on device" "$work/full.log" || { echo "FAIL: the message does not give the reason"; status=1; }
grep -q "^error: $work/small/run/[a-z_/0-9]*\.[a-z0-9]*: cannot write" "$work/full.log" || { echo "FAIL: the message does not name the file"; status=1; }
grep -q "checkpoint written (compressing" "$work/full.log" || { echo "FAIL: the disk filled before a mid-compression checkpoint; make the tmpfs larger"; status=1; }
grep -q "is intact: once there is space, continue with: tabletsim resume $work/small/run" "$work/full.log" || { echo "FAIL: no resume hint"; status=1; }
cd "$work/small/run"
left=$(find . -name '*.tmp')
[ -z "$left" ] || { echo "FAIL: temporary files left: $left"; status=1; }
[ -e summary.json ] && { echo "FAIL: a stopped run wrote summary.json"; status=1; }
# Frames and fill_state.h5 under their final names are complete: the uninterrupted run's bytes.
for f in fill_state.h5 $(find . -path './particles/*' -o -path './bonds/*' -o -path './walls/*' -o -path './contacts/*' -o -path './punch_pressure/*'); do
    cmp -s "$f" "$work/whole/$f" || { echo "FAIL: $f differs from the uninterrupted run's"; status=1; }
done
# Every frame an index lists is there.
for index in $(ls particles.pvd bonds.pvd walls.pvd contacts.pvd punch_pressure.pvd 2>/dev/null); do
    for f in $(grep -o 'file="[^"]*"' "$index" | cut -d'"' -f2); do
        [ -f "$f" ] || { echo "FAIL: $index lists $f, which is missing"; status=1; }
    done
done
cd "$work"
# Space again: the same directory copied to a roomy disk, then resumed.
cp -a "$work/small/run" "$work/roomy"
umount "$work/small"
"$bin" resume "$work/roomy" --quiet 2> "$work/resume.log" || { echo "FAIL: resume failed"; cat "$work/resume.log"; exit 1; }
for f in series.csv broken_bonds.csv $(cd "$work/whole" && ls particles.pvd bonds.pvd walls.pvd contacts.pvd punch_pressure.pvd events.json 2>/dev/null); do
    cmp -s "$work/whole/$f" "$work/roomy/$f" || { echo "FAIL: $f of the resumed run differs"; status=1; }
done
[ "$(find "$work/whole" -type f | grep -c /particles/)" = "$(find "$work/roomy" -type f | grep -c /particles/)" ] || { echo "FAIL: particles/ holds a different number of frames"; status=1; }
[ $status -eq 0 ] && echo "OK: full disk → exit 3, nothing half-written, resumed to the uninterrupted result"
exit $status
INNER
