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

std::vector<double> pour(std::uint64_t seed, int threads, int steps, bool reorderMidway) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    DieSimulation sim(smallPour(seed));
    sim.startFill();
    for (int k = 0; k < steps; ++k) {
        if (reorderMidway && k == steps / 2) {
            // Reverse storage order, then a random-looking interleave: ids stay, storage changes.
            std::vector<int> order(sim.state().particles.size());
            for (size_t i = 0; i < order.size(); ++i)
                order[i] = static_cast<int>((i * 389) % order.size());
            reorderParticles(sim.state(), sim.workspace(), order);
        }
        step(sim.model(), sim.state(), sim.workspace());
    }
    omp_set_num_threads(saved);
    int touching = 0;
    for (std::uint8_t t : sim.workspace().pairTouching) touching += t;
    EXPECT_GT(touching, 300) << "the test should exercise many contacts";
    EXPECT_GT(sim.state().walls[kLowerPunch].contacts, 20);
    return snapshot(sim.state());
}

}  // namespace

constexpr int kSteps = 30000;  // the bed is landing and colliding by then: contacts everywhere

TEST(Determinism, SameSeedSameState) {
    EXPECT_TRUE(bitwiseEqual(pour(5, 2, kSteps, false), pour(5, 2, kSteps, false)));
    EXPECT_FALSE(bitwiseEqual(pour(5, 2, kSteps, false), pour(6, 2, kSteps, false)));
}

TEST(Determinism, OneAndTwoThreadsGiveTheSameState) {
    EXPECT_TRUE(bitwiseEqual(pour(3, 1, kSteps, false), pour(3, 2, kSteps, false)));
}

TEST(Determinism, ReorderingParticlesInMemoryChangesNothing) {
    EXPECT_TRUE(bitwiseEqual(pour(3, 2, kSteps, false), pour(3, 2, kSteps, true)));
}
