#!/bin/bash
# check_sees.sh TABLETSIM SOURCE_DIR WORKDIR — what `run` would fail on after starting, `check`
# refuses first (exit 2, naming the key), and `run` refuses the same before writing anything:
# constants whose time step makes the cycle endless, a voxel size whose grids cannot exist, more
# particles than this machine's memory holds, a diameter file that is a device, a name too long
# for a directory, a directory given as the config.
source "$(dirname "${BASH_SOURCE[0]}")/script_start.sh"
tablet=$src/examples/paper/tablet.toml
refused() {  # NAME EXPECTED_TEXT (config $work/NAME.toml)
    out=$("$bin" check "$work/$1.toml" 2>&1); rc=$?
    [ $rc -eq 2 ] && grep -qF -- "$2" <<<"$out" || fail "check $1: exit $rc, expected 2 with \"$2\": $out"
    out=$("$bin" run "$work/$1.toml" --out "$work/run_$1" --quiet 2>&1); rc=$?
    [ $rc -eq 2 ] && grep -qF -- "$2" <<<"$out" || fail "run $1: exit $rc, expected 2 with \"$2\": $out"
    [ -e "$work/run_$1" ] && fail "run $1 created its directory before refusing"
}
sed 's/^a = .*/a = 1e300/' "$tablet" > "$work/stiff.toml"
refused stiff "the time step these constants give is 2.14875e-154 s"
sed 's/^\[output\]/[output]\nvoxel_size = 1e-8/' "$tablet" > "$work/voxels.toml"
refused voxels "output.voxel_size = 1e-08 m gives about 1.41407e+18 voxels over the die"
memory_gb=$(awk '/MemTotal/ {print int($2 / 1e6)}' /proc/meminfo)
if [ "$memory_gb" -lt 100 ]; then
    sed 's/^count = .*/count = 100000000/; s/^\[compression\]/[compression]\nenabled = false/' "$tablet" > "$work/memory.toml"
    refused memory "the run needs about 120.1 GB (1e+08 particles"
fi
sed 's/^size_distribution = .*/size_distribution = "file"\ndiameter_file = "\/dev\/zero"/' "$tablet" > "$work/device.toml"
refused device 'particles.diameter_file = "/dev/zero": not a regular file'
sed "s/^name = .*/name = \"$(printf 'x%.0s' $(seq 1 5000))\"/" "$tablet" > "$work/long_name.toml"
refused long_name "has 5000 characters: expected a plain name of 1 to 200 characters"
out=$("$bin" check "$work" 2>&1); rc=$?
[ $rc -eq 2 ] && grep -qF "a directory, not a config file" <<<"$out" || fail "check DIRECTORY: exit $rc: $out"
[ $status -eq 0 ] && echo "OK: check refuses what run would fail on, and run refuses it before writing"
exit $status
