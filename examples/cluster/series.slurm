#!/bin/bash
# examples/cluster/series.slurm — a tabletsim series over P MPI ranks on N nodes, T OpenMP threads
# per rank (docs/cluster.md). Submit from the repository on the cluster's shared file system:
#   sbatch examples/cluster/series.slurm                       # a new series
#   OUT=runs/series_123 sbatch examples/cluster/series.slurm   # resume one that was stopped
#SBATCH --job-name=tabletsim-series
#SBATCH --nodes=2                  # N
#SBATCH --ntasks-per-node=8        # P = N × 8 ranks, each pressing one tablet at a time
#SBATCH --cpus-per-task=1          # T: 1 for tablets below ~8000 pellets (they run on one thread)
#SBATCH --time=01:00:00
#SBATCH --signal=B:TERM@120        # SIGTERM 2 min before the limit: running tablets checkpoint
set -uo pipefail

config=${CONFIG:-examples/paper/series.toml}
out=${OUT:-runs/series_${SLURM_JOB_ID}}   # must be on a file system every node sees
bin=${TABLETSIM:-build/src/tabletsim}
export OMP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

if [ -f "$out/config.resolved.toml" ]; then
    args=(series --resume "$out")
else
    args=(series "$config" --out "$out")
fi
# OpenMPI's mpirun takes the ranks and nodes from the Slurm allocation. The batch shell receives
# the SIGTERM; pass it on to mpirun, which forwards it to every rank.
mpirun --bind-to none -x OMP_NUM_THREADS "$bin" "${args[@]}" --threads "$OMP_NUM_THREADS" &
launcher=$!
trap 'kill -TERM $launcher' TERM
status=0
wait $launcher || status=$?
# (a trapped signal ends the first wait early; then wait for mpirun's own end)
if kill -0 $launcher 2> /dev/null; then status=0; wait $launcher || status=$?; fi
echo "series in $out; if it stopped, submit again with OUT=$out to resume it" >&2
exit $status
