// tests/regression/test_fill.cpp — die fill: the paper's 616 pellets, volume fill with scrape-off,
// warnings.
#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "scenario/die.h"

using namespace tabletsim;

namespace {

void expectInsideDie(const DieSimulation& sim) {
    const ParticleStore& p = sim.state().particles;
    const double dieR = sim.dieRadius();
    for (int i = 0; i < p.size(); ++i) {
        const double rho = std::hypot(p.position(0, i), p.position(1, i));
        // Soft spheres may press into the wall by a small overlap, never beyond 10 % of a radius.
        ASSERT_LT(rho + p.radius[i], dieR + 0.1 * p.radius[i]) << "particle " << p.id[i];
        ASSERT_GT(p.position(2, i) - p.radius[i], -0.1 * p.radius[i]) << "particle " << p.id[i];
    }
}

}  // namespace

// The paper's case: 616 pellets, 0.71–1.00 mm, 9 mm die. A settled pour of frictional spheres at
// D/d ≈ 10.5 packs at ~0.58 in its core (a LAMMPS pour of this case: 0.58 in the central slab,
// 0.49 over the whole bed by the top of its highest particle, which stood at 6.6 mm).
TEST(DieFill, PaperPourSettlesWithCorePackingOfRandomPacking) {
    RunConfig c;  // defaults are the paper's case
    DieSimulation sim(c);
    const FillReport r = sim.fill({});
    EXPECT_EQ(r.particles, 616);
    expectInsideDie(sim);
    EXPECT_GE(r.bed.corePackingFraction, 0.55);
    EXPECT_LE(r.bed.corePackingFraction, 0.62);
    EXPECT_LT(r.bed.packingFraction, r.bed.corePackingFraction);
    EXPECT_GT(r.bed.packingFraction, 0.44);
    EXPECT_GT(r.bed.fillHeight, 5.5e-3);
    EXPECT_LT(r.bed.fillHeight, 7.5e-3);
    EXPECT_GT(r.bed.meanCoordination, 3.0);
    // Settled: translational kinetic energy per particle below the threshold.
    EXPECT_LT(kineticEnergy(sim.state(), sim.workspace()).translational / r.particles,
              c.fill.keThreshold);
    RecordProperty("fill_height_mm", std::to_string(1e3 * r.bed.fillHeight));
    RecordProperty("packing_fraction", std::to_string(r.bed.packingFraction));
    RecordProperty("core_packing_fraction", std::to_string(r.bed.corePackingFraction));
    std::printf(
        "paper fill: height %.3f mm, packing %.3f (core %.3f), coordination %.2f, %lld steps, %.3f "
        "s simulated, %.1f s wall\n",
        1e3 * r.bed.fillHeight, r.bed.packingFraction, r.bed.corePackingFraction,
        r.bed.meanCoordination, static_cast<long long>(r.steps), r.simulatedTime, r.wallTime);
}

// Volume mode fills as a press does: overfill, scrape off everything above the die table.
TEST(DieFill, VolumeModeScrapesOffAboveTheTable) {
    RunConfig c;
    c.particles.fillMode = FillMode::kVolume;
    c.die.diameter = 5e-3;
    c.die.depth = 2.5e-3;
    c.compression.minSeparation = 1.5e-3;
    DieSimulation sim(c);
    const FillReport r = sim.fill({});
    EXPECT_GT(r.removed, 0);
    EXPECT_EQ(r.particles + r.removed, r.generated);
    expectInsideDie(sim);
    const ParticleStore& p = sim.state().particles;
    for (int i = 0; i < p.size(); ++i)
        EXPECT_LE(p.position(2, i) + p.radius[i], c.die.depth * 1.001);
    EXPECT_FALSE(r.bedAboveTable);
    EXPECT_TRUE(r.warnings.empty());
    // The die is full: the bed reaches near the table.
    EXPECT_GT(r.bed.fillHeight, 0.8 * c.die.depth);
}

// A fixed count whose bed stands above the table is reported with the numbers.
namespace {
/// Sphere volume / die area: the height of the bed at 100 % solid fraction [m].
double solidHeight(const DieSimulation& sim) {
    double v = 0.0;
    for (double r : sim.state().particles.radius) v += sphereVolume(r);
    return v / (kPi * sim.dieRadius() * sim.dieRadius());
}
}  // namespace

TEST(DieFill, BedAboveTheTableWarnsWithNumbers) {
    RunConfig c;
    c.particles.count = 150;
    c.die.diameter = 5e-3;
    c.die.depth = 2.5e-3;
    c.compression.minSeparation = 2.3e-3;  // 88 % of the solid height (2.62 mm): allowed
    c.compression.halfPeriod = 0.004;      // a quick stroke: only its start is checked
    DieSimulation sim(c);
    const FillReport r = sim.fill({});
    ASSERT_TRUE(r.bedAboveTable);
    ASSERT_EQ(r.warnings.size(), 1u);
    EXPECT_NE(r.warnings[0].find("above the die table"), std::string::npos) << r.warnings[0];
    EXPECT_NE(r.warnings[0].find("die.depth = 2.5 mm"), std::string::npos) << r.warnings[0];
    // The compaction then starts the upper punch just above the bed, never inside particles.
    const CompressionReport cr = sim.compress({});
    EXPECT_DOUBLE_EQ(cr.startZ, r.bedTop + c.compression.startGap);
    ASSERT_FALSE(cr.series.empty());
    EXPECT_EQ(cr.series.front().upperForce, 0.0);
    EXPECT_GT(cr.startZ, c.die.depth);
    // Pressed to 88 % of the spheres' solid height: allowed, with a warning giving the numbers.
    ASSERT_EQ(cr.warnings.size(), 1u);
    char expected[128];
    std::snprintf(expected, sizeof expected, "h_min = 2.3 mm is %.3g %% of the bed's solid height",
                  100.0 * 2.3e-3 / solidHeight(sim));
    EXPECT_NE(cr.warnings[0].find(expected), std::string::npos) << cr.warnings[0];
}

// Far below the solid height the compaction is refused before it starts (exit code 2 in the CLI).
TEST(DieFill, CompressionFarBelowTheSolidHeightIsRefused) {
    RunConfig c;
    c.particles.count = 150;
    c.die.diameter = 5e-3;
    c.die.depth = 2.5e-3;
    c.compression.minSeparation = 2.0e-3;  // 76 % of 2.62 mm
    DieSimulation sim(c);
    sim.fill({});
    char expected[128];
    std::snprintf(expected, sizeof expected, "is %.3g %% of the bed's solid height",
                  100.0 * 2.0e-3 / solidHeight(sim));
    try {
        sim.compress({});
        FAIL() << "expected a ConfigError";
    } catch (const ConfigError& e) {
        EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
}

// Generation that cannot fit the particles fails with a message naming the keys to change.
TEST(DieFill, UnplaceableParticlesAreAModelError) {
    RunConfig c;
    c.fill.regionHeight = 3e-3;  // 616 pellets cannot fit without overlap in 3 mm
    DieSimulation sim(c);
    try {
        sim.fill({});
        FAIL() << "expected a ModelError";
    } catch (const ModelError& e) {
        EXPECT_NE(std::string(e.what()).find("raise fill.region_height"), std::string::npos)
            << e.what();
    }
}
