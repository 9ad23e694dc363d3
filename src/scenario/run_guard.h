// scenario/run_guard.h — the divergence guard of a scenario's step loop (docs/model.md §10), and
// the check of a state read from a file before its first step.
#pragma once

#include <string>

#include "engine/engine.h"
#include "scenario/run_config.h"

namespace tabletsim {

/// Checks the state every 100 steps with findDivergence (engine/guards.h), the kinetic energy
/// against its value at the last check.
class RunGuard {
  public:
    explicit RunGuard(const TimeConfig& time) : mTime(time) {}
    /// After a step: every 100th, throws Diverged naming what went wrong and its likely cause.
    void afterStep(const State& state, const Workspace& ws);

  private:
    TimeConfig mTime;
    double mEnergy = -1.0;  ///< kinetic energy at the last check [J] (−1: none yet)
};

/// A state read from `file` (a fill_state.h5 or checkpoint.h5), before any step: one that is
/// already broken (non-finite values, overlaps beyond time.max_overlap_fraction, particles
/// through a wall) throws ConfigError blaming the file, not the time step.
void refuseBrokenSavedState(const State& state, const TimeConfig& time, const std::string& file);

}  // namespace tabletsim
