// scenario/optimizer.h — bounded minimization without derivatives (NLopt's BOBYQA) for objectives
// each evaluation of which is a simulation.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace tabletsim {

/// When a minimization stops. The coordinates are those of the unit box [0, 1]^n the caller maps
/// its parameters onto, so the tolerances are fractions of each parameter's range.
struct StopRules {
    double initialStep = 0.1;  ///< first trust-region radius (fraction of the range)
    double xTolerance = 1e-3;  ///< converged once a step moves every coordinate less than this
    double fTolerance = 1e-5;  ///< … or improves the objective by less than this (absolute)
    int maxEvaluations = 40;   ///< objective evaluations at most
};

enum class StopReason { kConverged, kNoProgress, kEvaluationLimit, kFailed };

/// "converged" (x tolerance), "no_progress" (f tolerance), "trial_limit", "failed".
std::string stopReasonName(StopReason reason);

struct MinimizeResult {
    std::vector<double> x;  ///< the best point found, in the unit box
    double value = 0.0;     ///< the objective there
    int evaluations = 0;
    StopReason stop = StopReason::kFailed;
};

/// Minimizes f over the unit box from `start` (clamped into it) with BOBYQA. f is called
/// sequentially; an exception it throws stops the minimization and is rethrown.
MinimizeResult minimizeInUnitBox(const std::function<double(const std::vector<double>&)>& f,
                                 std::vector<double> start, const StopRules& rules);

}  // namespace tabletsim
