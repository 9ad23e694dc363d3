// scenario/free_run.h — the free scenario: explicit particles and planes, for drop and impact
// tests.
#pragma once

#include <vector>

#include "engine/engine.h"
#include "scenario/build.h"
#include "scenario/frame.h"
#include "scenario/run_config.h"
#include "scenario/run_control.h"

namespace tabletsim {

/// Where a free run stands between steps: what a checkpoint keeps besides the state.
struct FreeRunProgress {
    double nextOutput = 0.0;  ///< simulated time of the next trajectory row [s]
    bool started = false;     ///< the t = 0 frame was handed out (a resumed run skips it)
};

/// What a free run did: its counts.
struct FreeRunResult {
    std::int64_t steps = 0;
    double simulatedTime = 0.0;
    double wallTime = 0.0;
    bool interrupted = false;  ///< a stop request ended it (after control.checkpoint)
};

/// Runs the free scenario with `model` (freeRunModel of the config and the state it started from)
/// until free.duration from `state` (built or continued from a checkpoint with `progress`), leaving
/// the final state there; hands a frame to the sinks at t = 0, every free.trajectory_interval
/// (every step when 0) and at the end. Checks the state for divergence every 100 steps (Diverged,
/// docs/model.md §10) and a continued state before the first (ConfigError: it came from a file).
/// Steered by `control` as the die's compaction is.
FreeRunResult runFree(const Model& model, const RunConfig& config, State& state, Workspace& ws,
                      const std::vector<FrameSink*>& sinks, FreeRunProgress& progress,
                      const RunControl& control = {}, const ProgressFn& onProgress = {});

}  // namespace tabletsim
