// scenario/free_run.h — the free scenario: explicit particles and planes, for drop and impact
// tests.
#pragma once

#include <vector>

#include "engine/engine.h"
#include "scenario/frame.h"
#include "scenario/run_config.h"

namespace tabletsim {

/// Builds the particles (ids in config order) and planes of the free scenario.
State buildFreeState(const RunConfig& config);

/// What a free run did: the model it ran (resolved) and its counts.
struct FreeRunResult {
    Model model;
    std::int64_t steps = 0;
    double simulatedTime = 0.0;
    double wallTime = 0.0;
};

/// Runs the free scenario for free.duration, leaving the final state in `state`; hands a frame to
/// the sinks at t = 0, every free.trajectory_interval (every step when 0) and at the end.
FreeRunResult runFree(const RunConfig& config, State& state, Workspace& ws,
                      const std::vector<FrameSink*>& sinks);

}  // namespace tabletsim
