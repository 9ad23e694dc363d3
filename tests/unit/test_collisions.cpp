// tests/unit/test_collisions.cpp — restitution √B, energy, peak overlap and C_c convergence of
// impacts.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "support/scenes.h"

using namespace tabletsim;
using namespace tabletsim::testing;

namespace {
const ContactLaw kPaper{900.0, 60000.0, 0.00032, 0.1};
ContactLaw withB(ContactLaw law, double B) {
    law.B = B;
    return law;
}
ContactLaw linear(double B) {
    return ContactLaw{900.0, 0.0, 0.0, B};
}
}  // namespace

// docs/model.md §2: a collision returns the fraction B of the work done on it, so e = √B whatever
// k, a, A. Checked for B ∈ {0.1, 0.25, 0.5, 0.81}, both unloading variants, Eq. 1 at pellet scale
// and a linear law, particle–particle and particle–wall, speeds 0.01–1 m/s, default time-step rule.
TEST(Restitution, EqualsSqrtBWithin1e3) {
    for (Unloading u : {Unloading::kPaper, Unloading::kPlastic})
        for (double B : {0.1, 0.25, 0.5, 0.81})
            for (bool isLinear : {false, true})
                for (bool wall : {false, true})
                    for (double v0 : {0.01, 0.1, 1.0}) {
                        const ContactLaw law = isLinear ? linear(B) : withB(kPaper, B);
                        const Collision c = collide(modelWith(law, u), v0, wall);
                        EXPECT_NEAR(c.restitution, std::sqrt(B), 1e-3)
                            << (u == Unloading::kPaper ? "paper" : "plastic") << " B=" << B
                            << (isLinear ? " linear" : " Eq.1") << (wall ? " wall" : " pair")
                            << " v0=" << v0 << " steps=" << c.steps;
                    }
}

// With B = 1 no energy is lost: kinetic energy after the collision equals before to 1e-4. The
// integrator's error is ∝ C_c² (about 1e-3 at the default C_c = 0.1, the scale of the restitution
// tolerance above), so this closed-form check runs at C_c = 0.03.
TEST(Restitution, ElasticCollisionConservesEnergy) {
    for (Unloading u : {Unloading::kPaper, Unloading::kPlastic})
        for (double v0 : {0.01, 0.3, 1.0}) {
            const Collision c = collide(modelWith(withB(kPaper, 1.0), u, 0, 0, 0.03), v0, false);
            EXPECT_NEAR(c.energyRatio, 1.0, 1e-4) << "v0=" << v0;
        }
}

// Linear spring (A = 0): the peak overlap is v0·√(m*/k), m* the effective mass (pair: m/2); to
// 1e-3 at C_c = 0.03 (the sampled peak is within (C_c)²/8 of the true one).
TEST(Restitution, LinearPeakOverlapIsClosedForm) {
    const double m = kPelletDensity * sphereVolume(kPelletRadius);
    for (bool wall : {false, true})
        for (double v0 : {0.01, 0.1, 1.0}) {
            const double mEff = wall ? m : 0.5 * m;
            const Collision c =
                collide(modelWith(linear(1.0), Unloading::kPlastic, 0, 0, 0.03), v0, wall);
            EXPECT_NEAR(c.peakOverlap, v0 * std::sqrt(mEff / 900.0),
                        1e-3 * v0 * std::sqrt(mEff / 900.0))
                << (wall ? "wall" : "pair") << " v0=" << v0;
        }
}

// docs/model.md §6: results converge as C_c is lowered. The error of one impact depends on where
// the steps fall at first touch, so each level takes the worst of 8 phases (initial gaps): that
// envelope shrinks at every halving of C_c (by ~C_c²) until it is below 5e-5, and the peak overlap
// converges alike.
TEST(Restitution, ConvergesAsStiffnessFactorIsLowered) {
    const double v0 = 0.3, B = 0.25;
    for (Unloading u : {Unloading::kPaper, Unloading::kPlastic}) {
        const double c0 = u == Unloading::kPaper ? 0.08 : 0.2;
        const Model fine = modelWith(withB(kPaper, B), u, 0, 0, c0 / 64);
        const double refOverlap = collide(fine, v0, false).peakOverlap;
        std::vector<double> errE, errOverlap;
        for (double cc = c0; cc > c0 / 16; cc /= 2) {
            double worstE = 0, worstOverlap = 0;
            for (int phase = 0; phase < 8; ++phase) {
                const double gap = v0 * 1e-7 * (1 + phase) * cc / c0;
                const Collision c =
                    collide(modelWith(withB(kPaper, B), u, 0, 0, cc), v0, false, gap);
                worstE = std::max(worstE, std::abs(c.restitution - std::sqrt(B)));
                worstOverlap =
                    std::max(worstOverlap, std::abs(c.peakOverlap - refOverlap) / refOverlap);
            }
            errE.push_back(worstE);
            errOverlap.push_back(worstOverlap);
        }
        for (size_t k = 1; k < errE.size(); ++k) {
            EXPECT_TRUE(errE[k] < errE[k - 1] || errE[k] < 5e-5)
                << "level " << k << ": " << errE[k];
            EXPECT_TRUE(errOverlap[k] < errOverlap[k - 1] || errOverlap[k] < 5e-5)
                << "level " << k << ": " << errOverlap[k];
        }
        EXPECT_LT(errE.back(), errE.front() / 8);
        EXPECT_LT(errE.back(), 2e-4);
        EXPECT_LT(errOverlap.back(), 1e-3);
    }
}
