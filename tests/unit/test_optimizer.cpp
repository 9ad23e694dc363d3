// tests/unit/test_optimizer.cpp — the bounded minimizer's results and its stop rules, on functions
// whose minimum is known.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "scenario/optimizer.h"

namespace tabletsim {
namespace {

double bowl(const std::vector<double>& x) {
    // minimum 0 at (0.3, 0.7)
    return std::pow(x[0] - 0.3, 2) + 4.0 * std::pow(x[1] - 0.7, 2);
}

TEST(Optimizer, FindsTheMinimumOfABowlAndSaysItConverged) {
    StopRules rules;
    rules.fTolerance = 0.0;  // (only the x tolerance may stop it)
    rules.maxEvaluations = 200;
    const MinimizeResult r = minimizeInUnitBox(bowl, {0.9, 0.1}, rules);
    EXPECT_EQ(r.stop, StopReason::kConverged);
    EXPECT_NEAR(r.x[0], 0.3, 2 * rules.xTolerance);
    EXPECT_NEAR(r.x[1], 0.7, 2 * rules.xTolerance);
    EXPECT_LT(r.value, 1e-5);
    EXPECT_LT(r.evaluations, rules.maxEvaluations);
    EXPECT_EQ(stopReasonName(r.stop), "converged");
}

TEST(Optimizer, StopsAtTheTrialLimitWithTheBestPointSoFar) {
    StopRules rules;
    rules.maxEvaluations = 6;
    int calls = 0;
    double lowest = 1e300;
    const MinimizeResult r = minimizeInUnitBox(
        [&](const std::vector<double>& x) {
            ++calls;
            const double v = bowl(x);
            lowest = std::min(lowest, v);
            return v;
        },
        {0.9, 0.1}, rules);
    EXPECT_EQ(r.stop, StopReason::kEvaluationLimit);
    EXPECT_EQ(stopReasonName(r.stop), "trial_limit");
    EXPECT_EQ(r.evaluations, 6);
    EXPECT_EQ(calls, 6);
    EXPECT_EQ(r.value, lowest);
    EXPECT_EQ(r.value, bowl(r.x));
}

TEST(Optimizer, StopsWhenTheObjectiveNoLongerImproves) {
    // A flat plateau around the start: no step gains more than the f tolerance.
    StopRules rules;
    rules.fTolerance = 1e-3;
    rules.xTolerance = 0.0;
    rules.maxEvaluations = 200;
    const MinimizeResult r = minimizeInUnitBox(
        [](const std::vector<double>& x) { return 1.0 + 1e-6 * (x[0] + x[1]); }, {0.5, 0.5}, rules);
    EXPECT_EQ(r.stop, StopReason::kNoProgress);
    EXPECT_EQ(stopReasonName(r.stop), "no_progress");
    EXPECT_LT(r.evaluations, 20);
}

TEST(Optimizer, KeepsToTheBoxAndFindsAMinimumOnItsEdge) {
    StopRules rules;
    rules.maxEvaluations = 200;
    bool outside = false;
    const MinimizeResult r = minimizeInUnitBox(
        [&](const std::vector<double>& x) {
            if (x[0] < 0.0 || x[0] > 1.0) outside = true;
            return std::pow(x[0] + 0.5, 2);  // minimum at −0.5, outside: the edge 0 within the box
        },
        {0.8}, rules);
    EXPECT_FALSE(outside);
    EXPECT_NEAR(r.x[0], 0.0, 1e-3);
}

TEST(Optimizer, AnObjectivesErrorStopsItAndReachesTheCaller) {
    int calls = 0;
    EXPECT_THROW(minimizeInUnitBox(
                     [&](const std::vector<double>&) -> double {
                         if (++calls == 3) throw std::runtime_error("simulation failed");
                         return 1.0;
                     },
                     {0.5, 0.5}, StopRules{}),
                 std::runtime_error);
    EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace tabletsim
