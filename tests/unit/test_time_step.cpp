// tests/unit/test_time_step.cpp — the adaptive step rule's pieces (docs/model.md §6): the running
// minimum of m_eff/k_eff the engine keeps over a step's contacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "model/time_step.h"

using namespace tabletsim;

namespace {

bool sameBits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace

// StepLimitMinimum divides only for a contact whose products say it may lower the minimum; the
// result must be the minimum of the rounded quotients bit for bit, also among near-ties: contacts
// whose quotients differ by a few units in the last place, where the products can rank them the
// other way round.
TEST(TimeStep, StepLimitMinimumIsTheMinimumQuotientBitForBit) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> logMass(std::log(1e-8), std::log(1e-5));     // [kg]
    std::uniform_real_distribution<double> logStiffness(std::log(1.0), std::log(1e6));  // [N/m]
    std::uniform_real_distribution<double> scale(0.5, 2.0);
    std::uniform_int_distribution<int> ulps(-3, 3);
    int nearTieUpdates = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        StepLimitMinimum tracked;
        double expected = std::numeric_limits<double>::infinity();
        double m0 = std::exp(logMass(rng)), k0 = std::exp(logStiffness(rng));
        for (int c = 0; c < 40; ++c) {
            double m, k;
            if (c % 2 == 1) {
                // A near-tie of the best so far: both scaled alike, then nudged by a few ulps.
                const double s = scale(rng);
                m = m0 * s * (1.0 + ulps(rng) * std::numeric_limits<double>::epsilon());
                k = k0 * s * (1.0 + ulps(rng) * std::numeric_limits<double>::epsilon());
            } else {
                m = std::exp(logMass(rng));
                k = std::exp(logStiffness(rng));
            }
            if (c % 7 == 3) k = 0.0;  // a contact that sets no limit
            const double before = expected;
            expected = std::min(expected, massPerStiffness(m, k));
            tracked.add(m, k);
            ASSERT_TRUE(sameBits(tracked.massPerStiffness, expected))
                << "trial " << trial << ", contact " << c << ": " << tracked.massPerStiffness
                << " instead of " << expected;
            if (expected < before && c % 2 == 1) ++nearTieUpdates;
            if (expected < before) {
                m0 = m;
                k0 = k;
            }
        }
    }
    EXPECT_GT(nearTieUpdates, 1000) << "the near-ties should often lower the minimum by an ulp";
}

TEST(TimeStep, StepLimitMinimumIgnoresContactsWithoutStiffness) {
    StepLimitMinimum tracked;
    tracked.add(1e-7, 0.0);
    tracked.add(1e-7, -5.0);
    EXPECT_TRUE(std::isinf(tracked.massPerStiffness));
    tracked.add(2e-7, 1e3);
    EXPECT_TRUE(sameBits(tracked.massPerStiffness, 2e-7 / 1e3));
}
