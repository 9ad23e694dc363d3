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

/// Runs the free scenario for free.duration; hands a frame to the sinks at t = 0, every
/// free.trajectory_interval (every step when 0) and at the end. Returns the final state.
struct FreeRunResult {
    std::int64_t steps = 0;
    double simulatedTime = 0.0;
    double wallTime = 0.0;
};
FreeRunResult runFree(const RunConfig& config, Model& model, State& state, Workspace& ws,
                      const std::vector<FrameSink*>& sinks);

}  // namespace tabletsim
