// tests/unit/test_compaction_analysis.cpp — Heckel, Kawakita and work of compaction on synthetic
// curves with known answers; the lens-volume correction against the closed form.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/compaction.h"

using namespace tabletsim;

TEST(CompactionAnalysis, HeckelRecoversTheYieldPressureAboveTheRearrangement) {
    // ln(1/(1 − D)) = P/P_y + A above 30 % of P_max (P_y = 80 MPa, A = 0.5); below it a
    // rearrangement regime that is not Heckel-linear (and must be left out by the window).
    const double py = 80e6, a = 0.5, pMax = 200e6;
    std::vector<CompactionPoint> curve;
    for (int k = 1; k <= 400; ++k) {
        const double p = pMax * k / 400.0;
        double y = p / py + a;
        if (p < 0.3 * pMax) y = 0.2 + 3.0 * std::sqrt(p / pMax);
        curve.push_back({0.0, p, 1.0 - std::exp(-y)});
    }
    const HeckelResult h = heckel(curve);
    EXPECT_NEAR(h.yieldPressure / py, 1.0, 5e-3);  // issue 7: within 0.5 %
    EXPECT_NEAR(h.line.intercept, a, 1e-6);
    EXPECT_GT(h.line.r2, 0.999999);
    // The whole curve, rearrangement included, would not give P_y: the window matters.
    const HeckelResult all = heckel(curve, {0.0, 1.0});
    EXPECT_GT(std::abs(all.yieldPressure / py - 1.0), 0.05);
}

TEST(CompactionAnalysis, KawakitaRecoversAAndOneOverB) {
    // C = a·b·P/(1 + b·P) with a = 0.4, 1/b = 20 MPa; the bed height follows h = h0·(1 − C).
    const double a = 0.4, oneOverB = 20e6, h0 = 6e-3;
    std::vector<CompactionPoint> curve{{h0, 0.0, 0.5}};
    for (int k = 1; k <= 200; ++k) {
        const double p = 150e6 * k / 200.0, b = 1.0 / oneOverB;
        curve.push_back({h0 * (1.0 - a * b * p / (1.0 + b * p)), p, 0.5});
    }
    const KawakitaResult r = kawakita(curve);
    EXPECT_NEAR(r.a / a, 1.0, 1e-9);
    EXPECT_NEAR(r.oneOverB / oneOverB, 1.0, 1e-9);
}

TEST(CompactionAnalysis, TriangularLoopGivesTheExactWorks) {
    // Down from 5 to 3 mm while F rises linearly to 10 N: ½·2 mm·10 N = 10 mJ. Back up 0.5 mm
    // while F falls to 0: ½·0.5 mm·10 N = 2.5 mJ. Then 1 mm more at F = 0: nothing.
    std::vector<double> z, f;
    for (int k = 0; k <= 20; ++k) {
        z.push_back(5e-3 - 2e-3 * k / 20.0);
        f.push_back(10.0 * k / 20.0);
    }
    for (int k = 1; k <= 5; ++k) {
        z.push_back(3e-3 + 0.5e-3 * k / 5.0);
        f.push_back(10.0 * (1.0 - k / 5.0));
    }
    z.push_back(4.5e-3);
    f.push_back(0.0);
    const CompactionWork w = compactionWork(z, f);
    EXPECT_NEAR(w.loading, 10e-3, 1e-15);
    EXPECT_NEAR(w.unloading, 2.5e-3, 1e-15);
    EXPECT_NEAR(w.net, 7.5e-3, 1e-15);
    EXPECT_NEAR(w.plasticity, 0.75, 1e-12);
}

TEST(CompactionAnalysis, LensVolumeMatchesTheTwoCapsClosedForm) {
    // The lens is two caps of heights h1 = (r2 − r1 + d)(r2 + r1 − d)/(2d) and
    // h2 = (r1 − r2 + d)(r1 + r2 − d)/(2d); equal radii: π(4r + d)(2r − d)²/12.
    const double r = 0.4e-3;
    for (double d : {0.79e-3, 0.6e-3, 0.3e-3}) {
        EXPECT_NEAR(lensVolume(r, r, d) / (kPi * (4 * r + d) * std::pow(2 * r - d, 2) / 12.0), 1.0,
                    1e-12);
    }
    for (double d : {0.85e-3, 0.7e-3, 0.5e-3}) {
        const double r1 = 0.5e-3, r2 = 0.38e-3;
        const double h1 = (r2 - r1 + d) * (r2 + r1 - d) / (2 * d);
        const double h2 = (r1 - r2 + d) * (r1 + r2 - d) / (2 * d);
        EXPECT_NEAR(lensVolume(r1, r2, d) / (capVolume(r1, h1) + capVolume(r2, h2)), 1.0, 1e-12);
    }
    EXPECT_EQ(lensVolume(r, r, 0.8e-3), 0.0);                                    // touching
    EXPECT_DOUBLE_EQ(lensVolume(0.5e-3, 0.1e-3, 0.2e-3), sphereVolume(0.1e-3));  // contained
    EXPECT_NEAR(capVolume(r, 2 * r) / sphereVolume(r), 1.0, 1e-12);
}

TEST(CompactionAnalysis, SolidVolumeRemovesLensesAndWallCaps) {
    // Two spheres overlapping each other, the lower one also through the floor by 0.05 mm.
    State s;
    s.particles.add(0, Vec3(0.0, 0.0, 0.35e-3), 0.4e-3, 1530.0, 0);
    s.particles.add(1, Vec3(0.7e-3, 0.0, 0.45e-3), 0.4e-3, 1530.0, 0);
    s.pairs.first = {0};
    s.pairs.second = {1};
    const double d = std::hypot(0.7e-3, 0.1e-3);
    const double expected =
        2 * sphereVolume(0.4e-3) - lensVolume(0.4e-3, 0.4e-3, d) - capVolume(0.4e-3, 0.05e-3);
    EXPECT_NEAR(solidVolumeInDie(s, 4e-3, 0.0, 10e-3) / expected, 1.0, 1e-12);
}
