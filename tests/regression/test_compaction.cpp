// tests/regression/test_compaction.cpp — a small fill + compaction cycle against a golden file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <tuple>

#include "analysis/fields.h"
#include "analysis/statistics.h"
#include "scenario/calibration.h"
#include "scenario/die.h"
#include "support/golden.h"

using namespace tabletsim;
using namespace tabletsim::testing;

namespace {

/// 150 pellets in a 5 mm die pressed to 3.0 mm in a 0.1 s cycle (5× the paper's punch speed), with
/// its own constants, so the golden values do not move when the defaults do.
RunConfig smallCase() {
    RunConfig c;
    c.name = "golden_small";
    c.seed = 7;
    c.particles.count = 150;
    c.die.diameter = 5e-3;
    c.die.depth = 5.5e-3;
    c.compression.minSeparation = 3.0e-3;
    c.compression.halfPeriod = 0.05;
    for (MaterialConfig& m : c.materials) {
        m.material.law.k = 230.0;
        m.material.law.a = 20000.0;
        m.material.law.A = 0.002;
    }
    c.bonds.law.minForce = 0.015;
    c.bonds.law.coefficient = 1e6;
    c.bonds.law.relaxation = 0.5;
    c.output.seriesInterval = 1e-4;
    return c;
}

/// The golden quantities of one run of a case: scalars, the loading curve at fixed punch
/// positions, and the final tablet's field integral and (r, h) map as radial band means (inner,
/// middle and outer third of the radius, all heights). Tolerances: see below.
/// `fill`: compress this saved fill instead of filling the die first.
std::vector<GoldenQuantity> goldenQuantities(const RunConfig& c, CompressionReport* out = nullptr,
                                             const State* fill = nullptr) {
    DieSimulation sim(c);
    if (fill)
        sim.adoptFill(*fill);
    else
        sim.fill({});
    const CompressionReport r = sim.compress({});
    if (out) *out = r;
    std::vector<double> z, f;
    for (const SeriesRow& row : r.series) {
        if (row.time > r.timeOfMaxForce) break;  // the loading branch only
        z.push_back(row.upperPunchZ);
        f.push_back(row.upperForce);
    }
    std::vector<double> curve;
    for (double at : {3.8e-3, 3.5e-3, 3.3e-3, 3.1e-3, 3.0e-3})
        curve.push_back(forceAtPosition(z, f, at));
    const State& s = sim.state();
    const BondFields fields = coarseGrain(s, {});
    double top = 0.0;
    for (int i = 0; i < s.particles.size(); ++i)
        top = std::max(top, s.particles.position(2, i) + s.particles.radius[i]);
    const RhMap map = azimuthalMap(fields, s, 0.0, 0.0, 2.5e-3, 0.0, top);
    auto bands = [&](int m) {
        std::vector<double> sum(3, 0.0), n(3, 0.0);
        for (int j = 0; j < map.nh; ++j)
            for (int i = 0; i < map.nr; ++i) {
                const int band = std::min(2, 3 * i / map.nr);
                sum[band] += map.values[m][j * map.nr + i];
                n[band] += 1.0;
            }
        for (int b = 0; b < 3; ++b) sum[b] /= n[b];
        return sum;
    };
    // rtol = 3 × the relative sd over a round-off ensemble (GoldenSpreadStudy below: gravity
    // changed by 1e-13 … 5e-13, which a granular run amplifies like another compiler would),
    // rounded up to a percent; the largest element's sd for vectors.
    return {
        {"max_upper_force_N", {r.maxUpperForce}, 0.12, 0.0},
        {"max_lower_force_N", {r.maxLowerForce}, 0.14, 0.0},
        {"bonds_at_max", {static_cast<double>(r.bondsAtMax)}, 0.11, 0.0},
        {"bonds_final", {static_cast<double>(r.bondsFinal)}, 0.10, 0.0},
        {"S_t_final_N", {r.strengthFinal}, 0.07, 0.0},
        {"loading_force_at_3.8_3.5_3.3_3.1_3.0_mm_N", curve, 0.17, 1e-3},
        {"rh_mean_bond_strength_inner_middle_outer_N", bands(2), 0.08, 0.0},
        {"rh_nearest_bonds_strength_inner_middle_outer_N", bands(4), 0.11, 0.0},
        {"rh_solid_fraction_inner_middle_outer", bands(3), 0.07, 0.0},
        {"field_integral_bond_strength_N",
         {integrate(fields.grid, fields.bondStrengthDensity)},
         0.07,
         0.0},
    };
}

}  // namespace

TEST(Compaction, SmallCycleMatchesGolden) {
    CompressionReport r;
    const std::vector<GoldenQuantity> quantities = goldenQuantities(smallCase(), &r);
    ASSERT_GT(r.maxUpperForce, 0.0);
    ASSERT_GT(r.bondsAtMax, 0);
    const auto problems =
        compareGolden(TABLETSIM_SOURCE_DIR "/tests/golden/compaction_small.json", quantities);
    for (const std::string& p : problems) ADD_FAILURE() << p;
    std::printf(
        "small cycle: max force %.4f N, bonds %d at max, %d final, S_t %.4g N, %lld steps, %.1f "
        "s\n",
        r.maxUpperForce, r.bondsAtMax, r.bondsFinal, r.strengthFinal,
        static_cast<long long>(r.steps), r.wallTime);
}

// How the golden tolerances were set (not part of the suite: ~1 min). Run with
//   build/tests/regression_tests --gtest_also_run_disabled_tests --gtest_filter='*Spread*'
// It prints each quantity's relative sd over 6 runs whose gravity differs by round-off.
TEST(Compaction, DISABLED_GoldenSpreadStudy) {
    std::vector<std::vector<GoldenQuantity>> runs;
    for (int k = 0; k < 6; ++k) {
        RunConfig c = smallCase();
        c.gravity *= 1.0 + 1e-13 * k;
        runs.push_back(goldenQuantities(c));
    }
    for (size_t q = 0; q < runs[0].size(); ++q) {
        double worst = 0.0;
        for (size_t e = 0; e < runs[0][q].values.size(); ++e) {
            std::vector<double> x;
            for (const auto& run : runs) x.push_back(run[q].values[e]);
            const MeanSd m = meanSd(x);
            worst = std::max(worst, m.mean != 0.0 ? m.sd / std::abs(m.mean) : 0.0);
        }
        std::printf("%-48s relative sd %.3f  (3 sd = %.3f, rtol %.2f)\n", runs[0][q].name.c_str(),
                    worst, 3 * worst, runs[0][q].rtol);
    }
}

// docs/model.md §6: forces, bond counts and the tablet's strength converge as C_c is lowered. One
// fill, compressed with C_c = 0.05 and 0.025 (half and a quarter of the plastic default): every
// golden quantity must agree within the golden tolerance, i.e. 3 sd of what round-off alone does to
// this chaotic cycle. At the default C_c = 0.10 this fast case (5 × the paper's punch speed) is not
// converged in one quantity: 11 % fewer bonds survive the unloading (docs/model.md §6).
TEST(Compaction, ResultsConvergeAsTheStiffnessFactorIsLowered) {
    DieSimulation filled(smallCase());
    filled.fill({});
    auto compressedWith = [&](double stiffnessFactor) {
        RunConfig c = smallCase();
        c.time.rule.stiffnessFactor = stiffnessFactor;
        return goldenQuantities(c, nullptr, &filled.state());
    };
    const double base = defaultStiffnessFactor(smallCase().unloading);
    const std::vector<GoldenQuantity> half = compressedWith(0.5 * base);
    const std::vector<GoldenQuantity> quarter = compressedWith(0.25 * base);
    ASSERT_EQ(half.size(), quarter.size());
    for (size_t q = 0; q < half.size(); ++q)
        for (size_t e = 0; e < half[q].values.size(); ++e)
            EXPECT_TRUE(withinTolerance(quarter[q].values[e], half[q].values[e], half[q].rtol,
                                        half[q].atol))
                << half[q].name << "[" << e << "]: C_c = " << 0.5 * base << " gives "
                << half[q].values[e] << ", C_c = " << 0.25 * base << " gives "
                << quarter[q].values[e] << " (rtol " << half[q].rtol << ")";
}

// docs/model.md §5, the compaction cycle: after h_min the cycle ends once the upper punch has
// touched nothing and the bed has been at rest (the fill's criterion, fill.ke_threshold) for
// compression.stop_after_release, and that tablet is the one the whole up-stroke to 2·T_c leaves:
// the same bonds, the same strength S_t. A bed that never counts as at rest (threshold 1e-300 J)
// runs the whole stroke. (This fast case rests ~0.013 s after the release, so the default 0.02 s
// would end it just before 2·T_c anyway; 0.005 s shows the rule.)
TEST(Compaction, CycleEndsOnceTheTabletIsLeftAtRestAndTheRestOfTheStrokeChangesNothing) {
    DieSimulation filled(smallCase());
    filled.fill({});
    const double t0 = filled.state().time;
    auto compressed = [&](double restEnergy) {
        RunConfig c = smallCase();
        c.fill.keThreshold = restEnergy;
        c.compression.stopAfterRelease = 0.005;
        DieSimulation sim(c);
        sim.adoptFill(filled.state());
        const CompressionReport r = sim.compress({});
        const int n = sim.state().particles.size();
        return std::make_tuple(r, sim.state().time,
                               kineticEnergy(sim.state(), sim.workspace()).translational / n);
    };
    RunConfig c = smallCase();
    c.compression.stopAfterRelease = 0.005;
    const double tEnd = t0 + 2.0 * c.compression.halfPeriod;
    const auto [early, earlyEnd, earlyEnergy] = compressed(c.fill.keThreshold);
    const auto [whole, wholeEnd, wholeEnergy] = compressed(1e-300);
    ASSERT_GT(early.releaseTime, t0 + c.compression.halfPeriod);
    EXPECT_GE(earlyEnd - early.releaseTime, c.compression.stopAfterRelease);
    EXPECT_LT(earlyEnd, tEnd - 0.1 * c.compression.halfPeriod) << "the cycle did not end early";
    EXPECT_LT(earlyEnergy, c.fill.keThreshold);
    EXPECT_GE(wholeEnd, tEnd);
    EXPECT_EQ(early.releaseTime, whole.releaseTime);
    EXPECT_EQ(early.bondsFinal, whole.bondsFinal);
    EXPECT_EQ(early.bondsReformed, whole.bondsReformed);
    EXPECT_NEAR(early.strengthFinal, whole.strengthFinal, 1e-9 * whole.strengthFinal);
    std::printf("release at %.4f s, ends at %.4f s (whole stroke %.4f s), S_t %.10g / %.10g N\n",
                early.releaseTime - t0, earlyEnd - t0, wholeEnd - t0, early.strengthFinal,
                whole.strengthFinal);
}

// Physics sanity: along the loading stroke the punch force and the bond count only rise.
TEST(Compaction, ForceAndBondsRiseAsThePunchDescends) {
    RunConfig c = smallCase();
    c.compression.unload = false;
    DieSimulation sim(c);
    sim.fill({});
    const CompressionReport r = sim.compress({});
    double lastForce = 0.0;
    int lastBonds = 0;
    for (double at : {3.6e-3, 3.4e-3, 3.2e-3, 3.05e-3}) {
        std::vector<double> z, f, b;
        for (const SeriesRow& row : r.series) {
            z.push_back(row.upperPunchZ);
            f.push_back(row.upperForce);
            b.push_back(row.bonds);
        }
        const double force = forceAtPosition(z, f, at);
        const double bonds = forceAtPosition(z, b, at);
        EXPECT_GT(force, lastForce) << "at " << at;
        EXPECT_GE(bonds, lastBonds) << "at " << at;
        lastForce = force;
        lastBonds = static_cast<int>(bonds);
    }
}

// Physics sanity on the paper case (616 pellets, default calibrated law): on the stroke to
// 3.17 mm the punch force and the bond count rise through the paper's four thicknesses, and the
// calibrated force stays within 15 % of the measured Table I at each (9.1, 9.6, 12.9, 14.8 kN).
TEST(Compaction, PaperCaseForceAndBondsRiseThroughTheFourThicknesses) {
    RunConfig c;  // the paper's tablet
    c.compression.unload = false;
    c.output.seriesInterval = 2e-4;
    DieSimulation sim(c);
    sim.fill({});
    const CompressionReport r = sim.compress({});
    std::vector<double> z, f, b;
    for (const SeriesRow& row : r.series) {
        z.push_back(row.upperPunchZ);
        f.push_back(row.upperForce);
        b.push_back(row.bonds);
    }
    const double thickness[] = {3.50e-3, 3.39e-3, 3.25e-3, 3.17e-3};
    const double measuredKn[] = {9.1, 9.6, 12.9, 14.8};
    double lastForce = 0.0, lastBonds = 0.0;
    for (int k = 0; k < 4; ++k) {
        const double force = forceAtPosition(z, f, thickness[k]);
        const double bonds = forceAtPosition(z, b, thickness[k]);
        EXPECT_GT(force, lastForce) << thickness[k];
        EXPECT_GT(bonds, lastBonds) << thickness[k];
        EXPECT_NEAR(force / c.output.forceScale / 1e3, measuredKn[k], 0.15 * measuredKn[k])
            << thickness[k];
        std::printf("h = %.2f mm: %.2f kN press-equivalent, %.0f bonds\n", 1e3 * thickness[k],
                    force / c.output.forceScale / 1e3, bonds);
        lastForce = force;
        lastBonds = bonds;
    }
}
