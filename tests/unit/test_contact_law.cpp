// tests/unit/test_contact_law.cpp — Eq. 1 and both unloading variants against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "model/contact_law.h"

using namespace tabletsim;

namespace {
const ContactLaw kPaperLaw{900.0, 60000.0, 0.00032, 0.1};
}

TEST(ContactLaw, ForceIsEq1AndZeroAtZeroOverlap) {
    EXPECT_EQ(kPaperLaw.force(0.0), 0.0);
    const double d = 3e-5;
    EXPECT_DOUBLE_EQ(kPaperLaw.force(d), 900.0 * d + 0.00032 * (std::exp(60000.0 * d) - 1.0));
}

TEST(ContactLaw, StiffnessIsDerivativeOfForce) {
    for (double d : {1e-7, 1e-5, 5e-5, 1e-4}) {
        const double h = 1e-9;
        const double numeric = (kPaperLaw.force(d + h) - kPaperLaw.force(d - h)) / (2 * h);
        EXPECT_NEAR(kPaperLaw.stiffness(d), numeric, 1e-6 * numeric) << "delta " << d;
    }
}

TEST(ContactLaw, WorkIsIntegralOfForce) {
    for (double d : {1e-8, 1e-6, 2e-5, 1e-4}) {
        // Simpson's rule with 2000 intervals.
        const int n = 2000;
        double s = kPaperLaw.force(0) + kPaperLaw.force(d);
        for (int i = 1; i < n; ++i) s += (i % 2 ? 4 : 2) * kPaperLaw.force(d * i / n);
        const double integral = s * d / (3.0 * n);
        EXPECT_NEAR(kPaperLaw.work(d), integral, 1e-9 * integral) << "delta " << d;
    }
}

TEST(ContactLaw, PaperVariantSwitchesWithOverlapRate) {
    const double d = 2e-5;
    EXPECT_DOUBLE_EQ(paperNormalForce(kPaperLaw, d, +1.0).force, kPaperLaw.force(d));
    EXPECT_DOUBLE_EQ(paperNormalForce(kPaperLaw, d, -1.0).force, kPaperLaw.B * kPaperLaw.force(d));
    EXPECT_EQ(paperNormalForce(kPaperLaw, -1e-6, 1.0).force, 0.0);
}

TEST(ContactLaw, PlasticResidualOverlapIsClosedForm) {
    // Linear law: W = kδ²/2, f = kδ, so δ_p = δ_max·(1 − B).
    const ContactLaw linear{1000.0, 0.0, 0.0, 0.25};
    EXPECT_NEAR(linear.plasticResidual(1e-4), 0.75e-4, 1e-18);
    for (double dMax : {1e-6, 3e-5, 1e-4}) {
        const double expected =
            dMax - 2.0 * kPaperLaw.B * kPaperLaw.work(dMax) / kPaperLaw.force(dMax);
        EXPECT_DOUBLE_EQ(kPaperLaw.plasticResidual(dMax), expected);
    }
}

TEST(ContactLaw, PlasticForceIsContinuousThroughTheTurningPoint) {
    double dMax = 0.0;
    const double peak = 5e-5;
    for (int i = 1; i <= 50; ++i) plasticNormalForce(kPaperLaw, peak * i / 50, dMax);
    EXPECT_DOUBLE_EQ(dMax, peak);
    const double atPeak = plasticNormalForce(kPaperLaw, peak, dMax).force;
    EXPECT_DOUBLE_EQ(atPeak, kPaperLaw.force(peak));
    // Just below the turning point the force follows the unloading line: f_max − slope·ε.
    const double slope = kPaperLaw.force(peak) / (peak - kPaperLaw.plasticResidual(peak));
    const double eps = 1e-10;
    const double justBelow = plasticNormalForce(kPaperLaw, peak - eps, dMax).force;
    EXPECT_NEAR(justBelow, atPeak - slope * eps, 1e-12 * atPeak);
    EXPECT_LT(atPeak - justBelow, 1e-4 * atPeak);  // continuous: no jump at the turn
    // Zero force at and below δ_p, positive just above it.
    const double dp = kPaperLaw.plasticResidual(peak);
    EXPECT_EQ(plasticNormalForce(kPaperLaw, dp * (1 - 1e-12), dMax).force, 0.0);
    EXPECT_GT(plasticNormalForce(kPaperLaw, dp + 1e-9, dMax).force, 0.0);
}

TEST(ContactLaw, PlasticUnloadingReturnsFractionBOfTheWork) {
    const double peak = 8e-5;
    double dMax = peak;
    const double dp = kPaperLaw.plasticResidual(peak);
    const int n = 20000;
    double returned = 0.0;
    for (int i = 0; i < n; ++i) {
        const double d0 = dp + (peak - dp) * i / n, d1 = dp + (peak - dp) * (i + 1) / n;
        returned += 0.5 *
                    (plasticNormalForce(kPaperLaw, d0, dMax).force +
                     plasticNormalForce(kPaperLaw, d1, dMax).force) *
                    (d1 - d0);
    }
    EXPECT_NEAR(returned, kPaperLaw.B * kPaperLaw.work(peak), 1e-9 * kPaperLaw.work(peak));
}

TEST(ContactLaw, ZeroForceOverlapInverse) {
    for (double d : {1e-7, 2e-5, 7e-5}) {
        const double dMax = maxOverlapForZeroForce(kPaperLaw, d);
        EXPECT_NEAR(kPaperLaw.plasticResidual(dMax), d, 1e-12 * d);
    }
}
