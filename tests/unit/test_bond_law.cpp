// tests/unit/test_bond_law.cpp — the bond model of docs/model.md §4 against its formulas, and a
// pair pressed then pulled apart through the engine.
#include <gtest/gtest.h>

#include <cmath>

#include "support/scenes.h"

using namespace tabletsim;
using namespace tabletsim::testing;

namespace {
const ContactLaw kLaw{900.0, 60000.0, 0.00032, 0.1};
const double R1 = 0.45e-3, R2 = 0.40e-3, S = R1 + R2;

BondShape shapeAt(double relaxation, double r) {
    BondParams p;
    p.relaxation = relaxation;
    p.coefficient = 2e6;
    return shapeBond(p, R1, R2, r);
}
}  // namespace

TEST(BondLaw, IntersectionAreaIsTheClosedForm) {
    // Equal radii: ρ² = R² − (d/2)².
    EXPECT_NEAR(intersectionArea(R1, R1, 0.8e-3), kPi * (R1 * R1 - 0.16e-6), 1e-20);
    // Unequal: ρ = √(4d²R1² − (d² − R2² + R1²)²)/(2d).
    for (double d : {0.80e-3, 0.83e-3, 0.849e-3}) {
        const double rho =
            std::sqrt(4 * d * d * R1 * R1 - std::pow(d * d - R2 * R2 + R1 * R1, 2)) / (2 * d);
        EXPECT_NEAR(intersectionArea(R1, R2, d), kPi * rho * rho, 1e-12 * kPi * rho * rho) << d;
    }
    EXPECT_EQ(intersectionArea(R1, R2, S), 0.0);
    EXPECT_EQ(intersectionArea(R1, R2, S + 1e-6), 0.0);
}

TEST(BondLaw, ShapeFollowsEq2AndEq5) {
    const double rf = S - 6e-5;
    const BondShape b = shapeAt(0.4, rf);
    EXPECT_EQ(b.formDistance, rf);
    EXPECT_DOUBLE_EQ(b.relaxedDistance, rf + (S - rf) * 0.4);  // Eq. 2
    EXPECT_DOUBLE_EQ(b.area, intersectionArea(R1, R2, rf));
    EXPECT_DOUBLE_EQ(b.breakForce, 2e6 * b.area);            // Eq. 5
    EXPECT_DOUBLE_EQ(shapeAt(1.0, rf).relaxedDistance, S);   // k_rel = 1: fully relaxed
    EXPECT_DOUBLE_EQ(shapeAt(0.0, rf).relaxedDistance, rf);  // k_rel = 0: no relaxation
}

TEST(BondLaw, FourBranchesAreTheFormulas) {
    const BondShape b = shapeAt(0.5, S - 8e-5);
    const double rf = b.formDistance, rr = b.relaxedDistance, w = rr - rf, dr = S - rr;
    auto f = [](double d) { return kLaw.force(d); };
    const double r1 = rf - 1e-5;  // r ≤ R_f
    EXPECT_DOUBLE_EQ(bondForce(kLaw, S, b, r1).force, f(S - r1));
    const double r2 = rf + 0.3 * w;  // R_f < r ≤ R_r
    EXPECT_NEAR(bondForce(kLaw, S, b, r2).force, f(S - r2) * (rr - r2) / w, 1e-15);
    const double r3 = rr + 0.6 * w;  // R_r < r < R_r + w
    EXPECT_NEAR(bondForce(kLaw, S, b, r3).force, -f(dr + (r3 - rr)) * (r3 - rr) / w, 1e-15);
    const double r4 = rr + 1.7 * w;  // r ≥ R_r + w
    EXPECT_DOUBLE_EQ(bondForce(kLaw, S, b, r4).force, -f(dr + (r4 - rr)));
}

TEST(BondLaw, ContinuousZeroAtRestAndPointSymmetric) {
    const BondShape b = shapeAt(0.5, S - 8e-5);
    const double rf = b.formDistance, rr = b.relaxedDistance, w = rr - rf;
    const double eps = 1e-13;
    for (double at : {rf, rr, rr + w}) {
        const double below = bondForce(kLaw, S, b, at - eps).force,
                     above = bondForce(kLaw, S, b, at + eps).force;
        EXPECT_NEAR(below, above, 1e-6 * std::max(1.0, std::abs(below)) * 1e-3) << "at " << at;
    }
    EXPECT_EQ(bondForce(kLaw, S, b, rr).force, 0.0);
    for (double x : {0.1 * w, 0.5 * w, 0.99 * w, 1.5 * w, 3.0 * w})
        EXPECT_NEAR(bondForce(kLaw, S, b, rr + x).force, -bondForce(kLaw, S, b, rr - x).force,
                    1e-12 * std::abs(bondForce(kLaw, S, b, rr - x).force))
            << "x = " << x;
}

// bonds.repulsion = "plastic": above R_f the pressed branch is the plastic variant's unloading
// line from (S − R_f, f(S − R_f)) to zero at the residual overlap δ_p = δ_f − 2·B·W(δ_f)/f(δ_f),
// zero from there to R_r; the branch below R_f and the pulled one are the elastic law's. Released
// from R_f, the bond gives back B·W(δ_f), the work an unbonded contact returns.
TEST(BondLaw, PlasticRepulsionUnloadsAlongTheContactLineAndReturnsBOfTheWork) {
    const BondShape b = shapeAt(0.5, S - 8e-5);
    const double rf = b.formDistance, rr = b.relaxedDistance, w = rr - rf, df = S - rf;
    const double ff = kLaw.force(df), span = 2.0 * kLaw.B * kLaw.work(df) / ff;
    ASSERT_LT(span, 0.2 * w);  // (the line reaches zero well before R_r for these constants)
    auto plastic = [&](double r) { return bondForce(kLaw, S, b, r, true); };
    for (double r : {rf - 1e-5, rf - 1e-7, rr + 0.3 * w, rr + 2.0 * w})
        EXPECT_EQ(plastic(r).force, bondForce(kLaw, S, b, r).force) << r;
    for (double x : {0.1, 0.5, 0.9})
        EXPECT_NEAR(plastic(rf + x * span).force, ff * (1.0 - x), 1e-9 * ff) << x;
    EXPECT_NEAR(plastic(rf + 1e-13).force, ff, 1e-6 * ff);  // continuous at R_f
    for (double r : {rf + 1.01 * span, 0.5 * (rf + rr), rr - 1e-9})
        EXPECT_EQ(plastic(r).force, 0.0);
    EXPECT_NEAR(plastic(rf + 0.5 * span).stiffness, ff / span, 1e-9 * ff / span);
    // The work given back from R_f to R_r, trapezoids on 200 000 intervals.
    const int n = 200000;
    double work = 0.0;
    for (int i = 0; i < n; ++i) {
        const double r0 = rf + w * i / n, r1 = rf + w * (i + 1) / n;
        work += 0.5 * (plastic(r0).force + plastic(r1).force) * (r1 - r0);
    }
    EXPECT_NEAR(work / kLaw.work(df), kLaw.B, 1e-6);
    // The elastic repulsion gives back several times more (0.46·W here): it springs the pair apart.
    double elastic = 0.0;
    for (int i = 0; i < n; ++i) {
        const double r0 = rf + w * i / n, r1 = rf + w * (i + 1) / n;
        elastic +=
            0.5 * (bondForce(kLaw, S, b, r0).force + bondForce(kLaw, S, b, r1).force) * (r1 - r0);
    }
    EXPECT_GT(elastic / kLaw.work(df), 4.0 * kLaw.B);
}

TEST(BondLaw, NoSmoothingZoneWhenKrelIsZero) {
    const BondShape b = shapeAt(0.0, S - 8e-5);
    const double rr = b.relaxedDistance, dr = S - rr;
    ASSERT_EQ(rr, b.formDistance);
    EXPECT_DOUBLE_EQ(bondForce(kLaw, S, b, rr).force,
                     kLaw.force(dr));  // at R_r = R_f: collision force
    EXPECT_NEAR(bondForce(kLaw, S, b, rr + 1e-6).force, -kLaw.force(dr + 1e-6),
                1e-14);  // just beyond: its mirror
}

TEST(BondLaw, StiffnessIsTheDerivativeMagnitude) {
    const BondShape b = shapeAt(0.5, S - 8e-5);
    const double w = b.relaxedDistance - b.formDistance;
    for (double r : {b.formDistance - 1e-5, b.formDistance + 0.5 * w, b.relaxedDistance + 0.5 * w,
                     b.relaxedDistance + 2 * w}) {
        const double h = 1e-10;
        const double numeric =
            std::abs(bondForce(kLaw, S, b, r + h).force - bondForce(kLaw, S, b, r - h).force) /
            (2 * h);
        const double k = bondForce(kLaw, S, b, r).stiffness;
        // The L branches report f'·L + f/w, an upper bound of |dF/dr| (equal where f' and f/w add).
        EXPECT_GE(k, numeric * (1 - 1e-6)) << r;
        EXPECT_LE(k, 2 * numeric + kLaw.stiffness(0)) << r;
    }
}

TEST(BondLaw, ThresholdsAreExact) {
    BondParams p;
    p.minForce = 0.02;
    EXPECT_FALSE(bondForms(p, 0.02));  // exactly F_mb: not exceeded
    EXPECT_TRUE(bondForms(p, std::nextafter(0.02, 1.0)));
    const double rf = S - 5e-5;
    const double boundary = p.reformLimit * rf + (1 - p.reformLimit) * S;  // Eq. 4
    EXPECT_FALSE(bondReforms(p, rf, S, boundary));
    EXPECT_TRUE(bondReforms(p, rf, S, std::nextafter(boundary, 0.0)));
    EXPECT_NEAR(S - boundary, 1.05 * (S - rf), 1e-18);  // overlap 5 % beyond the forming overlap
    EXPECT_FALSE(bondBreaks(-0.5, 0.5));                // exactly F_BMax: holds
    EXPECT_TRUE(bondBreaks(std::nextafter(-0.5, -1.0), 0.5));
    EXPECT_FALSE(bondBreaks(+10.0, 0.5));  // compression never breaks a bond
}

namespace {

/// Two very heavy spheres (their momentum swamps every force) moved kinematically along x: the
/// separation follows the prescribed path exactly while the engine evaluates the bond.
struct DrivenPair {
    Model model;
    State s;
    Workspace ws;
    DrivenPair(double startDistance, const BondParams& bond) {
        model = modelWith(kLaw, Unloading::kPlastic);
        model.materials[0].density = 1e18;
        model.timeStep.maxStep = 2e-8;
        model.bondsForm = true;
        model.bond = bond;
        s.particles.add(0, Vec3(-0.5 * startDistance, 0, 0), R1, 1e18, 0);
        s.particles.add(1, Vec3(0.5 * startDistance, 0, 0), R2, 1e18, 0);
        model = resolveModel(model, s.particles, s.walls);
        initialize(model, s, ws);
    }
    double distance() const { return s.particles.position(0, 1) - s.particles.position(0, 0); }
    /// Moves the pair at relative speed `rate` (> 0 apart) for one step.
    void stepAt(double rate) {
        s.particles.velocity.col(0) = Vec3(-0.5 * rate, 0, 0);
        s.particles.velocity.col(1) = Vec3(0.5 * rate, 0, 0);
        step(model, s, ws);
    }
    int bond() const { return s.pairs.size() ? s.pairs.bond[0] : -1; }
};

}  // namespace

// Pressed: the bond forms at the first step with f(S − r) > F_mb, re-forms each time Eq. 4 is met;
// pulled: it breaks at the first step where the tension exceeds F_BMax — at the separation the
// formulas predict, to within one step's travel; afterwards the pair collides as unbonded spheres.
TEST(BondLaw, PairPressedThenPulledFormsReformsAndBreaksWhereExpected) {
    BondParams bp;
    bp.minForce = 0.01;
    bp.coefficient = 3e5;
    bp.relaxation = 0.5;
    DrivenPair pair(S + 1e-6, bp);
    const double speed = 0.02;  // [m/s]
    const double stepTravel = speed * pair.model.timeStep.maxStep;
    double formedAt = 0.0;
    int reformings = 0;
    double lastFormDistance = 0.0;
    while (pair.distance() > S - 1.2e-4) {
        const double before = pair.distance();
        const int bondBefore = pair.bond();
        pair.stepAt(-speed);
        if (bondBefore < 0 && pair.bond() >= 0) {
            formedAt = pair.distance();
            // Formed at the first step where the loading force exceeded F_mb.
            EXPECT_GT(kLaw.force(S - formedAt), bp.minForce);
            EXPECT_LE(kLaw.force(S - before), bp.minForce);
            lastFormDistance = formedAt;
        }
        if (pair.bond() >= 0 && pair.s.bonds.formDistance[pair.bond()] != lastFormDistance) {
            const double rf = lastFormDistance;
            EXPECT_LT(pair.distance(),
                      bp.reformLimit * rf + (1 - bp.reformLimit) * S);  // Eq. 4 met
            EXPECT_GE(before, bp.reformLimit * rf + (1 - bp.reformLimit) * S - 1e-18);
            lastFormDistance = pair.s.bonds.formDistance[pair.bond()];
            ++reformings;
        }
    }
    ASSERT_GT(formedAt, 0.0) << "the bond never formed";
    EXPECT_GT(reformings, 3);
    EXPECT_EQ(pair.s.bonds.reformed, reformings);
    const int b = pair.bond();
    const BondShape shape = pair.s.bonds.shape(b);
    // Predicted break: F(r) = −F_BMax on the mirrored branch, by bisection.
    double lo = shape.relaxedDistance, hi = shape.relaxedDistance + 5e-4;
    for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (bondForce(kLaw, S, shape, mid).force > -shape.breakForce ? lo : hi) = mid;
    }
    const double predicted = hi;
    while (pair.bond() >= 0 && pair.distance() < predicted + 1e-4) pair.stepAt(+speed);
    ASSERT_LT(pair.bond(), 0) << "the bond did not break";
    EXPECT_NEAR(pair.distance(), predicted, 1.01 * stepTravel);
    EXPECT_EQ(pair.s.bonds.broken, 1);
    ASSERT_EQ(pair.s.bonds.brokenLog.size(), 1u);
    EXPECT_EQ(pair.s.bonds.brokenLog[0].breakForce, shape.breakForce);
    // Afterwards: apart, then pushed together again, the pair meets as unbonded spheres (Eq. 1).
    while (pair.distance() < S + 2e-6) pair.stepAt(+speed);
    pair.model.bond.minForce = 1e9;  // no new bond for this check
    while (pair.distance() > S - 1e-5) pair.stepAt(-speed);
    EXPECT_LT(pair.bond(), 0);
    const double overlap = S - pair.distance();
    // No gravity: the force on the first sphere is the pair's.
    const double pushApart = -pair.s.particles.force(0, 0);
    EXPECT_NEAR(pushApart, kLaw.force(overlap), 1e-9 * kLaw.force(overlap) + 1e-15);
}

// docs/model.md §6: a bonded pair's stiffness limits the time step, C_c·√(m_eff/k_eff) with k_eff
// the bond law's, at every step from its forming distance through its rest distance into tension,
// bit for bit as the rule's formula gives it (the bonded kernel takes this limit over its
// entries).
TEST(BondLaw, ABondedPairLimitsTheTimeStepByItsOwnStiffness) {
    BondParams bp;
    bp.minForce = 0.01;
    bp.coefficient = 3e5;
    bp.relaxation = 0.5;
    DrivenPair pair(S - 2e-5, bp);
    pair.stepAt(-0.02);
    ASSERT_GE(pair.bond(), 0) << "the bond did not form";
    const double mEff = effectiveMass(pair.s.particles.mass[0], pair.s.particles.mass[1]);
    const BondShape shape = pair.s.bonds.shape(pair.bond());
    int checked = 0, pulled = 0;
    // Pulled apart from R_f through R_r into tension, stopping short of the break.
    while (bondForce(kLaw, S, shape, pair.distance()).force > -0.5 * shape.breakForce) {
        pair.stepAt(+0.02);
        ASSERT_GE(pair.bond(), 0) << "the bond broke";
        ASSERT_EQ(pair.s.bonds.formDistance[pair.bond()], shape.formDistance);
        const double k = bondForce(kLaw, S, shape, pair.distance()).stiffness;
        EXPECT_EQ(pair.ws.forces.contactStepLimit,
                  contactStepLimit(pair.model.timeStep.stiffnessFactor, mEff, k))
            << "at r = " << pair.distance();
        ++checked;
        pulled += pair.distance() > shape.relaxedDistance;
    }
    EXPECT_GT(checked, 100);
    EXPECT_GT(pulled, 10);
}
