// scenario/optimizer.cpp — bounded minimization without derivatives (NLopt's BOBYQA).
#include "scenario/optimizer.h"

#include <nlopt.h>

#include <algorithm>
#include <exception>
#include <stdexcept>

namespace tabletsim {

std::string stopReasonName(StopReason reason) {
    switch (reason) {
        case StopReason::kConverged:
            return "converged";
        case StopReason::kNoProgress:
            return "no_progress";
        case StopReason::kEvaluationLimit:
            return "trial_limit";
        case StopReason::kFailed:
            break;
    }
    return "failed";
}

namespace {

struct Call {
    const std::function<double(const std::vector<double>&)>* f;
    MinimizeResult* best;
    std::exception_ptr error;
    nlopt_opt opt;
};

double objective(unsigned n, const double* x, double* /*gradient: none*/, void* data) {
    Call& call = *static_cast<Call*>(data);
    try {
        std::vector<double> point(x, x + n);
        const double value = (*call.f)(point);
        ++call.best->evaluations;
        // NLopt keeps its own best, but ties and the point of a forced stop are ours to decide:
        // the first point reaching the lowest value is the result.
        if (call.best->evaluations == 1 || value < call.best->value) {
            call.best->value = value;
            call.best->x = std::move(point);
        }
        return value;
    } catch (...) {
        // (an exception must not cross NLopt's C frames)
        call.error = std::current_exception();
        nlopt_force_stop(call.opt);
        return 0.0;
    }
}

}  // namespace

MinimizeResult minimizeInUnitBox(const std::function<double(const std::vector<double>&)>& f,
                                 std::vector<double> start, const StopRules& rules) {
    const unsigned n = static_cast<unsigned>(start.size());
    if (n == 0) throw std::invalid_argument("minimizeInUnitBox: nothing to minimize over");
    for (double& u : start) u = std::clamp(u, 0.0, 1.0);
    MinimizeResult result;
    nlopt_opt opt = nlopt_create(NLOPT_LN_BOBYQA, n);
    const std::vector<double> lower(n, 0.0), upper(n, 1.0), step(n, rules.initialStep);
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
    nlopt_set_initial_step(opt, step.data());
    nlopt_set_xtol_abs1(opt, rules.xTolerance);
    nlopt_set_ftol_abs(opt, rules.fTolerance);
    nlopt_set_maxeval(opt, rules.maxEvaluations);
    Call call{&f, &result, nullptr, opt};
    nlopt_set_min_objective(opt, objective, &call);
    double value = 0.0;
    const nlopt_result code = nlopt_optimize(opt, start.data(), &value);
    nlopt_destroy(opt);
    if (call.error) std::rethrow_exception(call.error);
    switch (code) {
        case NLOPT_XTOL_REACHED:
            result.stop = StopReason::kConverged;
            break;
        case NLOPT_FTOL_REACHED:
            result.stop = StopReason::kNoProgress;
            break;
        case NLOPT_MAXEVAL_REACHED:
            result.stop = StopReason::kEvaluationLimit;
            break;
        default:
            result.stop = code > 0 ? StopReason::kConverged : StopReason::kFailed;
    }
    return result;
}

}  // namespace tabletsim
