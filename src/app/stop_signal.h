// app/stop_signal.h — SIGINT, SIGTERM and SIGHUP turned into a stop request that the step loops
// read: they finish their step, write a checkpoint and stop (exit 5).
#pragma once

#include <csignal>

namespace tabletsim {

/// Set by SIGINT/SIGTERM/SIGHUP while a StopOnSignal lives.
extern volatile std::sig_atomic_t gStopRequested;

/// Installs the handlers for its lifetime (and clears the request).
struct StopOnSignal {
    StopOnSignal();
    ~StopOnSignal();
    StopOnSignal(const StopOnSignal&) = delete;
    StopOnSignal& operator=(const StopOnSignal&) = delete;
};

}  // namespace tabletsim
