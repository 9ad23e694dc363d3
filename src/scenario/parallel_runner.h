// scenario/parallel_runner.h — a study's independent runs (the series' fills and tablets, the
// calibration's trials) shared among worker threads, or among MPI ranks through a JobSharing the
// command line gives (app/ranks.h).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace tabletsim {

/// Runs job(0), …, job(count − 1) on `workers` threads (at least one), each taking the next job
/// as it finishes one and running it on `threadsPerJob` OpenMP threads (no result depends on the
/// thread count). The first exception a job throws stops the handing out of jobs and is rethrown
/// once every worker has stopped.
void runInParallel(std::size_t count, int workers, const std::function<void(std::size_t)>& job,
                   int threadsPerJob = 1);

/// What a shared study's jobs returned, in job order.
struct JobResults {
    std::vector<std::string> output;  ///< each job's result, as bytes
    std::vector<int> rank;            ///< the MPI rank that ran each job (0 on one process)
    int ranks = 1;                    ///< how many ranks shared the jobs
    int atOnce = 1;                   ///< how many jobs ran at the same time
};

/// A way to run a study's independent jobs, each returning its result as bytes (so that it can
/// cross processes); every caller gets every result.
using JobSharing = std::function<JobResults(std::size_t count,
                                            const std::function<std::string(std::size_t)>& job)>;

/// JobSharing on `workers` threads of this process, `threadsPerJob` OpenMP threads per job.
JobSharing shareAmongThreads(int workers, int threadsPerJob = 1);

}  // namespace tabletsim
