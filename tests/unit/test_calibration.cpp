// tests/unit/test_calibration.cpp — the calibration's residuals, search ranges and stage plan, on
// curves whose misfit is known by construction.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "scenario/calibration.h"

namespace tabletsim {
namespace {

/// A press record: the punch from 5 mm down to 3 mm (force 1000·(5 − z/mm)² N), then back up to
/// 3.5 mm with the force falling linearly to zero over that recovery; lower force = 0.8 × upper.
SimulatedCurve cycle(double forceScale = 1.0, double recoveryScale = 1.0) {
    SimulatedCurve c;
    for (int i = 0; i <= 200; ++i) {
        const double z = 5.0 - 2.0 * i / 200.0;
        c.position.push_back(1e-3 * z);
        c.upper.push_back(forceScale * 1000.0 * std::pow(5.0 - z, 2));
        c.lower.push_back(0.8 * c.upper.back());
    }
    c.turn = c.position.size() - 1;
    const double top = c.upper.back();
    for (int i = 1; i <= 100; ++i) {
        const double rise = 0.5e-3 * i / 100.0;
        c.position.push_back(3e-3 + recoveryScale * rise);
        c.upper.push_back(std::max(0.0, top * (1.0 - rise / 0.5e-3)));
        c.lower.push_back(0.8 * c.upper.back());
    }
    return c;
}

/// The curve's rows as measured data.
CalibrationData asData(const SimulatedCurve& c) {
    CalibrationData d;
    d.curveHasLower = true;
    for (std::size_t i = 0; i < c.position.size(); i += 5) {  // (the turn among them)
        CurvePoint p;
        p.row = static_cast<int>(i) + 2;
        p.position = c.position[i];
        p.upperForce = c.upper[i];
        p.lowerForce = c.lower[i];
        p.branch = i <= c.turn ? Branch::kLoading : Branch::kUnloading;
        d.curve.push_back(p);
    }
    return d;
}

TEST(Calibration, ACurveAgainstItselfLeavesNoResidual) {
    const SimulatedCurve c = cycle();
    const CalibrationData d = asData(c);
    for (Evidence e : {Evidence::kLoading, Evidence::kUnloading, Evidence::kForceRatio}) {
        const std::vector<double> r = residuals(c, d, e);
        EXPECT_FALSE(r.empty()) << evidenceName(e);
        EXPECT_LT(logRms(r), 1e-9) << evidenceName(e);
    }
}

TEST(Calibration, ForcesTenPerCentHighGiveLnOnePointOneOnLoadingOnly) {
    const CalibrationData d = asData(cycle());
    const SimulatedCurve high = cycle(1.1);
    for (double r : residuals(high, d, Evidence::kLoading)) EXPECT_NEAR(r, std::log(1.1), 1e-9);
    // the force ratio and the recovery at an equal share of the max force do not see a scale
    EXPECT_LT(logRms(residuals(high, d, Evidence::kForceRatio)), 1e-9);
    EXPECT_LT(logRms(residuals(high, d, Evidence::kUnloading)), 1e-9);
}

TEST(Calibration, ARecoveryTwentyPerCentLongerGivesLnOnePointTwoOnUnloading) {
    const CalibrationData d = asData(cycle());
    const std::vector<double> r = residuals(cycle(1.0, 1.2), d, Evidence::kUnloading);
    ASSERT_FALSE(r.empty());
    for (double x : r) EXPECT_NEAR(x, std::log(1.2), 1e-9);
    // only points from 5 % to 80 % of the max force count
    const double top = cycle().upper[cycle().turn];
    std::size_t counted = 0;
    for (const CurvePoint& p : d.curve)
        if (p.branch == Branch::kUnloading && p.upperForce >= 0.05 * top &&
            p.upperForce <= 0.8 * top)
            ++counted;
    EXPECT_EQ(r.size(), counted);
    EXPECT_LT(logRms(residuals(cycle(1.0, 1.2), d, Evidence::kLoading)), 1e-9);
}

TEST(Calibration, PointsBelowFivePerCentOfTheMaxForceAreLeftOut) {
    const SimulatedCurve c = cycle();
    const CalibrationData d = asData(c);
    const double top = c.upper[c.turn];
    std::size_t expected = 0;
    for (const CurvePoint& p : d.curve)
        if (p.branch == Branch::kLoading && p.upperForce >= 0.05 * top) ++expected;
    EXPECT_EQ(residuals(c, d, Evidence::kLoading).size(), expected);
    EXPECT_LT(expected, d.curve.size());
}

TEST(Calibration, AMaxForceTableIsReadOnTheLoadingBranch) {
    CalibrationData d;
    d.maxForces = {{3.5e-3, 1000.0 * 1.5 * 1.5}, {3.2e-3, 1000.0 * 1.8 * 1.8 * 1.05}};
    const std::vector<double> r = residuals(cycle(), d, Evidence::kMaxForce);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_NEAR(r[0], 0.0, 1e-3);  // (linear between rows of a parabola)
    EXPECT_NEAR(r[1], -std::log(1.05), 1e-3);
}

TEST(Calibration, SearchRangesMapOntoTheUnitBoxAndBack) {
    for (Constant c : {Constant::kK, Constant::kRate, Constant::kAmplitude, Constant::kB,
                       Constant::kWallFriction}) {
        const double start = c == Constant::kK           ? 20.7
                             : c == Constant::kRate      ? 20000.0
                             : c == Constant::kAmplitude ? 0.003105
                                                         : 0.3;
        const SearchRange range = searchRange(c, start);
        const double u = range.toUnit(start);
        EXPECT_GE(u, 0.0);
        EXPECT_LE(u, 1.0);
        EXPECT_NEAR(range.fromUnit(u) / start, 1.0, 1e-12) << constantName(c);
        const double h = 1e-6;
        EXPECT_NEAR(range.derivative(u), (range.fromUnit(u + h) - range.fromUnit(u - h)) / (2 * h),
                    1e-5 * std::abs(range.derivative(u)))
            << constantName(c);
    }
    const SearchRange k = searchRange(Constant::kK, 20.7);
    EXPECT_NEAR(k.lower, 20.7 / 30, 1e-12);
    EXPECT_NEAR(k.upper, 20.7 * 30, 1e-12);
    EXPECT_NEAR(k.toUnit(20.7), 0.5, 1e-12);  // the start in the middle of a log range
}

TEST(Calibration, StagesFollowTheData) {
    const CalibrationData d = asData(cycle());
    const std::vector<Stage> all =
        planStages(d, {Constant::kK, Constant::kRate, Constant::kAmplitude, Constant::kB,
                       Constant::kWallFriction});
    ASSERT_EQ(all.size(), 4u);
    EXPECT_EQ(all[0].evidence, Evidence::kForceRatio);
    EXPECT_EQ(all[1].evidence, Evidence::kLoading);
    EXPECT_EQ(all[1].constants.size(), 3u);
    EXPECT_EQ(all[2].evidence, Evidence::kUnloading);
    EXPECT_EQ(all[3].evidence, Evidence::kJoint);
    EXPECT_EQ(all[3].constants.size(), 5u);
    EXPECT_EQ(planStages(d, {Constant::kB}).size(), 1u);  // one stage: no joint stage
    EXPECT_EQ(planStages(d, {Constant::kK, Constant::kRate, Constant::kAmplitude}).size(), 1u);
    EXPECT_EQ(planStages(d, {Constant::kWallFriction, Constant::kB}).size(), 3u);

    CalibrationData loadingOnly = d;
    loadingOnly.curveHasLower = false;
    std::erase_if(loadingOnly.curve,
                  [](const CurvePoint& p) { return p.branch == Branch::kUnloading; });
    try {
        planStages(loadingOnly, {Constant::kB});
        FAIL() << "B fitted without an unloading branch";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("unloading branch"), std::string::npos) << e.what();
    }
    try {
        planStages(loadingOnly, {Constant::kWallFriction});
        FAIL() << "the wall friction fitted without a lower force";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find("lower_force_kN"), std::string::npos) << e.what();
    }
    EXPECT_THROW(planStages(d, {}), ConfigError);
    EXPECT_THROW(constantNamed("K_b"), ConfigError);
    EXPECT_THROW(constantNamed("stiffness"), ConfigError);
    EXPECT_EQ(constantNamed("wall_friction"), Constant::kWallFriction);
}

TEST(Calibration, ConstantsGoIntoEveryMaterialAndTheFrictionIntoTheWalls) {
    RunConfig c;
    c.materials = {MaterialConfig{"pellet", {}}, MaterialConfig{"wall", {}}};
    applyConstants(c, {30.0, 15000.0, 0.002, 0.2, 0.45});
    for (const MaterialConfig& m : c.materials) {
        EXPECT_EQ(m.material.law.k, 30.0);
        EXPECT_EQ(m.material.law.a, 15000.0);
        EXPECT_EQ(m.material.law.A, 0.002);
        EXPECT_EQ(m.material.law.B, 0.2);
    }
    EXPECT_EQ(c.material("pellet")->material.friction, Material{}.friction);
    EXPECT_EQ(c.material("wall")->material.friction, 0.45);
    const Constants back = constantsOf(c);
    EXPECT_EQ(back[4], 0.45);
    EXPECT_EQ(back[0], 30.0);
}

}  // namespace
}  // namespace tabletsim
