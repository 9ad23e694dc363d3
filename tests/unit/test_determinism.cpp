// tests/unit/test_determinism.cpp — same seed, same state: across runs, thread counts and storage
// orders.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>

#include "scenario/die.h"

using namespace tabletsim;

namespace {

RunConfig smallPour(std::uint64_t seed) {
    RunConfig c;
    c.seed = seed;
    c.particles.count = 700;  // above the engine's parallel threshold
    c.die.diameter = 7e-3;
    c.gravity = 400.0;  // a fast pour: the bed lands and packs within the test's 30000 steps
    return c;
}

/// Bytes of the final state in id order: positions, velocities, angular velocities, forces.
std::vector<double> snapshot(const State& s) {
    const std::vector<int> byId = indexById(s.particles);
    std::vector<double> out;
    for (int i : byId) {
        if (i < 0) continue;
        for (const Matrix3X* m : {&s.particles.position, &s.particles.velocity,
                                  &s.particles.angularVelocity, &s.particles.force})
            for (int c = 0; c < 3; ++c) out.push_back((*m)(c, i));
    }
    out.push_back(s.time);
    return out;
}

bool bitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// How the engine keeps its neighbours: the default Verlet list with a skin, re-sorted storage, or
/// the plain reference path (no skin: a fresh neighbour search at every step).
enum class Neighbors { kVerlet, kVerletSorted, kSearchEveryStep };

std::vector<double> pour(std::uint64_t seed, int threads, int steps, bool reorderMidway,
                         Neighbors neighbors = Neighbors::kVerlet) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    RunConfig config = smallPour(seed);
    if (neighbors == Neighbors::kSearchEveryStep) config.skin = 1e-12;  // [m]: rebuilds each step
    DieSimulation sim(config);
    sim.startFill();
    Model model = sim.model();
    if (neighbors == Neighbors::kVerletSorted) {
        model.sortMinParticles = 0;  // the pour is below the default threshold
        model.sortEveryBuilds = 3;
    }
    const std::int64_t buildsBefore = sim.state().neighborBuilds;
    for (int k = 0; k < steps; ++k) {
        if (reorderMidway && k == steps / 2) {
            // Reverse storage order, then a random-looking interleave: ids stay, storage changes.
            std::vector<int> order(sim.state().particles.size());
            for (size_t i = 0; i < order.size(); ++i)
                order[i] = static_cast<int>((i * 389) % order.size());
            reorderParticles(sim.state(), sim.workspace(), order);
        }
        step(model, sim.state(), sim.workspace());
    }
    omp_set_num_threads(saved);
    const std::int64_t builds = sim.state().neighborBuilds - buildsBefore;
    if (neighbors == Neighbors::kSearchEveryStep)
        EXPECT_EQ(builds, steps) << "the reference path searches neighbours at every step";
    else
        EXPECT_LT(builds, steps / 5) << "the Verlet list should outlive several steps";
    int touching = 0;
    for (std::uint8_t t : sim.workspace().pairTouching) touching += t;
    EXPECT_GT(touching, 300) << "the test should exercise many contacts";
    EXPECT_GT(sim.state().walls[kLowerPunch].contacts, 20);
    return snapshot(sim.state());
}

}  // namespace

constexpr int kSteps = 30000;  // the bed is landing and colliding by then: contacts everywhere

TEST(Determinism, SameSeedSameState) {
    const std::vector<double> first = pour(5, 2, kSteps, false);
    EXPECT_TRUE(bitwiseEqual(first, pour(5, 2, kSteps, false)));
    EXPECT_FALSE(bitwiseEqual(first, pour(6, 2, kSteps, false)));
}

TEST(Determinism, OneAndTwoThreadsAndZOrderResortingGiveTheSameState) {
    const std::vector<double> reference = pour(3, 1, kSteps, false);
    EXPECT_TRUE(bitwiseEqual(reference, pour(3, 2, kSteps, false)));
    EXPECT_TRUE(bitwiseEqual(reference, pour(3, 2, kSteps, false, Neighbors::kVerletSorted)));
}

// The plain reference path (a neighbour search at every step, no skin) against the Verlet list,
// and an arbitrary storage permutation midway.
TEST(Determinism, ReorderingAndTheVerletListChangeNothing) {
    const std::vector<double> reference = pour(3, 2, kSteps, false, Neighbors::kSearchEveryStep);
    EXPECT_TRUE(bitwiseEqual(reference, pour(3, 2, kSteps, false)));
    EXPECT_TRUE(bitwiseEqual(reference, pour(3, 2, kSteps, true)));
}
