// scenario/parallel_runner.h — independent runs shared among worker threads: the series' fills and
// tablets and the calibration's trials.
#pragma once

#include <cstddef>
#include <functional>

namespace tabletsim {

/// Runs job(0), …, job(count − 1) on `workers` threads (at least one), each taking the next job
/// as it finishes one and running it on one OpenMP thread (a run per core; no result depends on
/// the thread count). The first exception a job throws stops the handing out of jobs and is
/// rethrown once every worker has stopped.
void runInParallel(std::size_t count, int workers, const std::function<void(std::size_t)>& job);

}  // namespace tabletsim
