#!/bin/bash
# series_mpi.sh TABLETSIM CONFIG WORKDIR MODE [REFERENCE] — a series shared by MPI ranks gives the
# one-process series byte for byte (series_table.csv and every tablet's series.csv):
#   MODE ranks: mpirun -n 2, and -n 5 (more ranks than the 4 tablets);
#   MODE term:  SIGTERM to mpirun mid-study, then `series --resume` (without MPI): the tablets
#               that were running continue from their checkpoints;
#   MODE kill:  one rank killed (SIGKILL) mid-study, then `mpirun -n 2 … series --resume`.
# MODE calibrate: `mpirun -n 2 tabletsim calibrate` (two starts) fits the one-process constants to
# the bit.
# REFERENCE (optional, the series modes): a directory holding CONFIG's one-process series, which
# is then compared against instead of being run again.
set -u
bin=$1 config=$2 work=$3 mode=$4 one=${5:-}
if [ "$(id -u)" -eq 0 ]; then export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1; fi
mpi=(mpirun --oversubscribe)
rm -rf "$work" && mkdir -p "$work"
if [ "$mode" = calibrate ]; then
    measured="$(dirname "$config")/resume_series_measured.csv"
    cal=(calibrate "$config" --measured "$measured" --fit k,a,A --starts 2 --max-trials 5 --quiet)
    "$bin" "${cal[@]}" --out "$work/one" > /dev/null || { echo "FAIL: one-process calibration failed"; exit 1; }
    "${mpi[@]}" -n 2 "$bin" "${cal[@]}" --out "$work/p2" > /dev/null || { echo "FAIL: mpirun -n 2 calibrate failed"; exit 1; }
    python3 - "$work/one/calibration.json" "$work/p2/calibration.json" <<'EOF'
import json, sys
one, p2 = (json.load(open(f)) for f in sys.argv[1:])
fit = ["fitted", "residual_log_rms", "simulated_force_N", "starts", "stages"]
ok = all(one[k] == p2[k] for k in fit) and p2["ranks"] == 2 and len(p2["tablets_per_rank"]) == 2 and sum(p2["tablets_per_rank"]) == p2["tablets"] == one["tablets"]
print("OK: calibrate — the ranks' fit is the one-process fit to the bit" if ok else f"FAIL: {one} vs {p2}")
sys.exit(0 if ok else 1)
EOF
    exit $?
fi
if [ -z "$one" ]; then
    one="$work/one"
    "$bin" series "$config" --out "$one" --quiet 2> /dev/null || { echo "FAIL: one-process series failed"; exit 1; }
fi
tablets=$(cd "$one" && ls -d seed*/)

same_as_one() {  # DIR: the table and every tablet's series.csv equal the one-process run's
    local status=0
    cmp -s "$one/series_table.csv" "$1/series_table.csv" || { echo "FAIL: $1/series_table.csv differs"; status=1; }
    for t in $tablets; do
        cmp -s "$one/${t}series.csv" "$1/${t}series.csv" || { echo "FAIL: $1/${t}series.csv differs"; status=1; }
    done
    return $status
}

# Waits (up to 60 s) until a tablet has finished and another has a checkpoint but no summary.
wait_mid_study() {
    for _ in $(seq 1 600); do
        if ls "$1"/seed*/summary.json > /dev/null 2>&1; then
            for d in "$1"/seed*/; do
                [ -f "$d/checkpoint.h5" ] && [ ! -f "$d/summary.json" ] && return 0
            done
        fi
        sleep 0.1
    done
    echo "FAIL: no tablet mid-compression in $1"; return 1
}

status=0
case $mode in
ranks)
    for p in 2 5; do
        "${mpi[@]}" -n $p "$bin" series "$config" --out "$work/p$p" --quiet 2> /dev/null || { echo "FAIL: mpirun -n $p failed"; exit 1; }
        same_as_one "$work/p$p" || status=1
        python3 - "$work/p$p/series_summary.json" $p <<'EOF' || status=1
import json, sys
s = json.load(open(sys.argv[1])); p = int(sys.argv[2])
ok = s["ranks"] == p and s["tablets"] == 4 and len(s["tablets_per_rank"]) == p \
     and sum(s["tablets_per_rank"]) == 4 and s["wall_time_s"] > 0
print("series_summary.json:", s) if not ok else None
sys.exit(0 if ok else 1)
EOF
    done ;;
term)
    "${mpi[@]}" -n 2 "$bin" series "$config" --out "$work/cut" 2> "$work/cut.log" &
    pid=$!
    wait_mid_study "$work/cut" || { kill -9 $pid; exit 1; }
    kill -TERM $pid
    wait $pid
    grep -q "tabletsim series --resume $work/cut" "$work/cut.log" || { echo "FAIL: no resume hint"; cat "$work/cut.log"; exit 1; }
    "$bin" series --resume "$work/cut" 2> "$work/resume.log" > /dev/null || { echo "FAIL: resume failed"; cat "$work/resume.log"; exit 1; }
    grep -q "continues from its checkpoint" "$work/resume.log" || { echo "FAIL: no tablet continued from its checkpoint"; cat "$work/resume.log"; status=1; }
    same_as_one "$work/cut" || status=1 ;;
kill)
    "${mpi[@]}" -n 2 "$bin" series "$config" --out "$work/cut" 2> "$work/cut.log" &
    pid=$!
    wait_mid_study "$work/cut" || { kill -9 $pid; exit 1; }
    rank=$(pgrep -P $pid -f "series $config" | tail -1)
    [ -n "$rank" ] || { echo "FAIL: no rank process found under mpirun $pid"; kill -9 $pid; exit 1; }
    kill -9 "$rank"
    wait $pid
    finished=$(ls "$work"/cut/seed*/summary.json 2> /dev/null | wc -l)
    [ "$finished" -lt 4 ] || { echo "FAIL: the study finished before the kill"; exit 1; }
    "${mpi[@]}" -n 2 "$bin" series --resume "$work/cut" --quiet 2> "$work/resume.log" > /dev/null || { echo "FAIL: resume failed"; cat "$work/resume.log"; exit 1; }
    python3 -c "import json,sys; s=json.load(open('$work/cut/series_summary.json')); sys.exit(0 if s['tablets_kept'] == $finished and s['resumed'] else 1)" \
        || { echo "FAIL: series_summary.json does not keep the $finished finished tablets"; status=1; }
    same_as_one "$work/cut" || status=1 ;;
*)
    echo "unknown mode $mode"; exit 2 ;;
esac
[ $status -eq 0 ] && echo "OK: $mode — the ranks' series is the one-process series byte for byte"
exit $status
