// scenario/run_guard.cpp — the divergence guard of a scenario's step loop (docs/model.md §10),
// and the check of a state read from a file before its first step.
#include "scenario/run_guard.h"

#include "core/errors.h"
#include "engine/guards.h"

namespace tabletsim {

void RunGuard::afterStep(const State& s, const Workspace& ws) {
    constexpr int kGuardInterval = 100;
    if (s.steps % kGuardInterval != 0) return;
    const EnergySummary e = kineticEnergy(s, ws);
    const double energy = e.translational + e.rotational;
    double mass = 0.0;
    for (double m : s.particles.mass) mass += m;
    // No jump is reported below the energy of every particle moving at 10 cm/s: far faster than
    // a punch (≤ 12 mm/s here), slower than a fall through a die's depth.
    const GuardLimits limits{mTime.maxOverlapFraction, mTime.energyJump, 0.5 * mass * 0.1 * 0.1};
    const auto d = findDivergence(s, limits, energy, mEnergy);
    mEnergy = energy;
    if (d) throw Diverged(d->message);
}

void refuseBrokenSavedState(const State& s, const TimeConfig& time, const std::string& file) {
    if (const auto d = findDivergence(s, {time.maxOverlapFraction}, 0.0, -1.0))
        throw ConfigError(file + ": " + d->description +
                          ", as read, before any step: it is not a state this run can continue "
                          "(damaged, edited, or made with another config); rerun the case, or "
                          "use a file tabletsim wrote for this config");
}

}  // namespace tabletsim
