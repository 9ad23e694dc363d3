// scenario/run_control.h — how a caller steers a scenario's long phases: stop requests, periodic
// checkpoints, progress.
#pragma once

#include <csignal>
#include <cstdint>
#include <functional>
#include <string>

namespace tabletsim {

/// How a caller steers a long phase from outside: a stop request (set by a signal handler) and
/// periodic checkpoints. `checkpoint` is called every `checkpointInterval` seconds of wall time,
/// and once more when a stop request ends the phase early.
struct RunControl {
    const volatile std::sig_atomic_t* stopRequested = nullptr;
    double checkpointInterval = 0.0;  ///< [s of wall time]; 0 = never periodically
    std::function<void()> checkpoint;
    std::int64_t stopAfterStep = -1;  ///< tests: request a stop at this State::steps (−1 = never)
};

/// Progress callback: phase, simulated time, end time (for the ETA), steps so far.
using ProgressFn =
    std::function<void(const std::string& phase, double t, double tEnd, std::int64_t steps)>;

}  // namespace tabletsim
