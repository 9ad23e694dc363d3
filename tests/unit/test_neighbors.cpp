// tests/unit/test_neighbors.cpp — the neighbor list finds exactly the brute-force pair and contact
// sets, and every variant of the neighbour kernel the scalar test's candidates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <vector>

#include "core/rng.h"
#include "engine/kernels/kernels.h"
#include "support/scenes.h"

using namespace tabletsim;
using namespace tabletsim::testing;

namespace {

/// Adds pellet i of n at x: its id shuffled (i · 7919 mod n), a radius of 0.355–0.5 mm and a
/// random velocity of up to 5 cm/s per coordinate, drawn in that order.
void addShuffledPellet(State& s, Rng& rng, int i, int n, const Vec3& x) {
    const int idx = s.particles.add(static_cast<ParticleId>((i * 7919) % n), x,
                                    rng.uniform(0.355e-3, 0.5e-3), kPelletDensity, 0);
    s.particles.velocity.col(idx) =
        Vec3(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
}

/// A random, dense box of polydisperse spheres (overlaps allowed), with random velocities.
State randomBox(int n, std::uint64_t seed, double boxEdge) {
    State s;
    Rng rng(seed);
    for (int i = 0; i < n; ++i) {
        const Vec3 x(rng.uniform(0, boxEdge), rng.uniform(0, boxEdge), rng.uniform(0, boxEdge));
        addShuffledPellet(s, rng, i, n, x);
    }
    return s;
}

/// A lattice of polydisperse spheres 0.95 mm apart (a few overlap slightly), their ids shuffled
/// and their velocities drawn as randomBox's.
State latticeBox(int edge, std::uint64_t seed) {
    State s;
    Rng rng(seed);
    const int n = edge * edge * edge;
    for (int i = 0; i < n; ++i)
        addShuffledPellet(s, rng, i, n,
                          0.95e-3 * Vec3(i % edge, (i / edge) % edge, i / (edge * edge)));
    return s;
}

/// The pairs the engine evaluated as touching at its last step, by id.
std::set<std::pair<ParticleId, ParticleId>> touchingPairs(const State& s, const Workspace& ws) {
    std::set<std::pair<ParticleId, ParticleId>> touching;
    for (int c = 0; c < s.pairs.size(); ++c)
        if (ws.forces.pairTouching[c])
            touching.insert({s.particles.id[s.pairs.first[c]], s.particles.id[s.pairs.second[c]]});
    return touching;
}

std::set<std::pair<ParticleId, ParticleId>> bruteForce(const ParticleStore& p, double extra) {
    std::set<std::pair<ParticleId, ParticleId>> out;
    for (int i = 0; i < p.size(); ++i)
        for (int j = 0; j < p.size(); ++j) {
            if (p.id[i] >= p.id[j]) continue;
            const double r = p.radius[i] + p.radius[j] + extra;
            if ((p.position.col(i) - p.position.col(j)).squaredNorm() < r * r)
                out.insert({p.id[i], p.id[j]});
        }
    return out;
}

}  // namespace

TEST(Neighbors, ListEqualsBruteForceWithinCutoff) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
        Model model = modelWith(ContactLaw{900, 60000, 0.00032, 0.1}, Unloading::kPlastic);
        State s = randomBox(600, seed, 8e-3);
        model = resolveModel(model, s.particles, s.walls);
        Workspace ws;
        initialize(model, s, ws);
        std::set<std::pair<ParticleId, ParticleId>> listed;
        for (int c = 0; c < s.pairs.size(); ++c) {
            const ParticleId a = s.particles.id[s.pairs.first[c]],
                             b = s.particles.id[s.pairs.second[c]];
            EXPECT_LT(a, b);
            EXPECT_EQ(b, s.pairs.secondId[c]);
            listed.insert({a, b});
        }
        EXPECT_EQ(listed.size(), static_cast<size_t>(s.pairs.size())) << "duplicate pairs";
        EXPECT_EQ(listed, bruteForce(s.particles, model.skin)) << "seed " << seed;
    }
}

// A particle far from the rest makes the grid cap its cell count and grow its cells: the search
// over runs of cells must still find every pair, each row in partner-id order.
TEST(Neighbors, ListEqualsBruteForceOnACoarsenedGrid) {
    Model model = modelWith(ContactLaw{900, 60000, 0.00032, 0.1}, Unloading::kPlastic);
    State s = randomBox(600, 5, 8e-3);
    s.particles.add(600, Vec3(0.3, -0.2, 0.5), 0.4e-3, kPelletDensity, 0);  // the stray one
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    std::set<std::pair<ParticleId, ParticleId>> listed;
    for (int i = 0; i < s.particles.size(); ++i)
        for (int c = s.pairs.rowStart[i]; c < s.pairs.rowStart[i + 1]; ++c) {
            EXPECT_EQ(s.pairs.first[c], i);
            if (c > s.pairs.rowStart[i]) EXPECT_LT(s.pairs.secondId[c - 1], s.pairs.secondId[c]);
            listed.insert({s.particles.id[i], s.pairs.secondId[c]});
        }
    EXPECT_EQ(listed, bruteForce(s.particles, model.skin));
    EXPECT_GT(listed.size(), 1000u);
}

// While particles move, the contacts the engine evaluates are exactly the touching pairs.
TEST(Neighbors, ContactsStayExactWhileParticlesMove) {
    Model model = modelWith(ContactLaw{900, 60000, 0.00032, 0.1}, Unloading::kPlastic);
    State s = randomBox(500, 7, 7e-3);
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    for (int k = 0; k < 3000; ++k) {
        step(model, s, ws);
        if (k % 500 != 499) continue;
        const std::set<std::pair<ParticleId, ParticleId>> touching = touchingPairs(s, ws);
        EXPECT_EQ(touching, bruteForce(s.particles, 0.0)) << "step " << k;
        EXPECT_GT(touching.size(), 200u);
    }
    EXPECT_GT(s.neighborBuilds, 1);
}

// A bed carried as a whole onto a wall: the pair list is rebuilt when the particles have moved half
// the skin about the centre of their displacements, not when they have moved half the skin, and
// the wall list when a bound on the fastest one's path since its build reaches a skin. The
// contacts evaluated, with each other and with the wall, are exactly the touching ones at every
// step checked, with far fewer rebuilds than the carrying alone would need under |d| ≤ skin / 2.
TEST(Neighbors, ABedCarriedOntoAWallKeepsItsContactsExactWithoutARebuildForTheCarrying) {
    // Linear springs (A = 0), for a step of ~1 µs.
    Model model = modelWith(ContactLaw{900, 60000, 0.0, 0.1}, Unloading::kPlastic);
    State s = latticeBox(8, 7);
    const Vec3 carried(0.0, 0.0, -4.0);  // [m/s]
    for (int i = 0; i < s.particles.size(); ++i) s.particles.velocity.col(i) += carried;
    Wall floor;
    floor.point = Vec3(0.0, 0.0, -3.5e-3);  // 3 mm below the lowest pellet
    floor.normal = Vec3::UnitZ();
    s.walls.push_back(floor);
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    const double halfSkin = 0.5 * model.skin;
    std::int64_t buildsBeforeLanding = -1;
    double carriedBeforeLanding = 0.0;  // [m]
    int mostOnTheFloor = 0;
    for (int k = 0; k < 3000; ++k) {
        step(model, s, ws);
        if (buildsBeforeLanding < 0 && s.walls[0].contacts > 0) {
            buildsBeforeLanding = s.neighborBuilds;
            carriedBeforeLanding = carried.norm() * s.time;
        }
        if (k % 50 != 49) continue;
        const std::set<std::pair<ParticleId, ParticleId>> touching = touchingPairs(s, ws);
        EXPECT_EQ(touching, bruteForce(s.particles, 0.0)) << "step " << k;
        // Every pellet that overlaps the floor, r − (x − p)·n > 0 as wallContact computes it,
        // has the floor listed (with plastic unloading, a touching pellet's force can be zero,
        // so the wall's count of contacts would not show one missing).
        int onTheFloor = 0, listedOnTheFloor = 0;
        for (int i = 0; i < s.particles.size(); ++i) {
            if (s.particles.radius[i] -
                    (s.particles.position.col(i) - floor.point).dot(floor.normal) <=
                0.0)
                continue;
            ++onTheFloor;
            const WallContactList& wc = s.wallContacts;
            listedOnTheFloor += std::count(wc.wall.begin() + wc.start[i],
                                           wc.wall.begin() + wc.start[i + 1], 0) == 1;
        }
        EXPECT_EQ(listedOnTheFloor, onTheFloor) << "step " << k;
        mostOnTheFloor = std::max(mostOnTheFloor, onTheFloor);
    }
    // |d| ≤ skin / 2 would have rebuilt the list once per half skin the bed was carried.
    EXPECT_GT(carriedBeforeLanding, 20 * halfSkin) << "the bed should be carried many half skins";
    EXPECT_LT(buildsBeforeLanding, carriedBeforeLanding / halfSkin / 4);
    EXPECT_GT(mostOnTheFloor, 20) << "the bed should land on the floor";
    EXPECT_GT(ws.wallList.builds, s.neighborBuilds) << "the path bound rebuilds the wall list";
}

// A rebuild writes the new list into storage that earlier lists used (the old list's storage
// indices, the partner ids, histories and bonds of the list before it, the grid's copies): the
// same steps follow whatever that storage holds.
TEST(Neighbors, ARebuildOverwritesEveryEntryOfTheStorageItReuses) {
    Model model = modelWith(ContactLaw{900, 60000, 0.00032, 0.1}, Unloading::kPlastic);
    State s = randomBox(500, 7, 7e-3);
    for (int k = 0; k < s.particles.size(); ++k) s.particles.id[k] = k;  // storage in id order
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    while (s.neighborBuilds < 3 && s.steps < 20000) step(model, s, ws);
    ASSERT_FALSE(ws.neighbors.spareHistory.empty())
        << "a step should keep the list before for reuse";
    ASSERT_FALSE(ws.neighbors.cellX.empty()) << "a step should keep the grid's copies for reuse";

    State poisonedState = s;
    Workspace poisoned = ws;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::fill(poisoned.neighbors.spareHistory.begin(), poisoned.neighbors.spareHistory.end(),
              ContactHistory{Vec3::Constant(nan), nan});
    std::fill(poisoned.neighbors.spareBond.begin(), poisoned.neighbors.spareBond.end(), 12345);
    std::fill(poisoned.neighbors.spareSecondId.begin(), poisoned.neighbors.spareSecondId.end(), -7);
    for (std::vector<double>* copy : {&poisoned.neighbors.cellX, &poisoned.neighbors.cellY,
                                      &poisoned.neighbors.cellZ, &poisoned.neighbors.cellRadius})
        std::fill(copy->begin(), copy->end(), nan);
    std::fill(poisoned.neighbors.cellId.begin(), poisoned.neighbors.cellId.end(), -7);
    ws.neighbors.needsRebuild = poisoned.neighbors.needsRebuild =
        true;  // stale from here: the step rebuilds first
    // A pair that the rebuild lists already touching, as after particles are placed: its history
    // starts at zero, not at what the reused storage holds (a Verlet list's new pairs are apart).
    int far = 1;
    for (int i = 1; i < s.particles.size(); ++i)
        if ((s.particles.position.col(i) - s.particles.position.col(0)).squaredNorm() >
            (s.particles.position.col(far) - s.particles.position.col(0)).squaredNorm())
            far = i;
    const Vec3 placed = s.particles.position.col(far) +
                        Vec3(0.9 * (s.particles.radius[0] + s.particles.radius[far]), 0.0, 0.0);
    s.particles.position.col(0) = poisonedState.particles.position.col(0) = placed;
    std::fill(poisonedState.pairs.first.begin(), poisonedState.pairs.first.end(), -1);
    std::fill(poisonedState.pairs.second.begin(), poisonedState.pairs.second.end(), -1);

    const std::int64_t builds = s.neighborBuilds;
    while (s.neighborBuilds < builds + 3 && s.steps < 40000) {
        step(model, s, ws);
        step(model, poisonedState, poisoned);
    }
    EXPECT_EQ(s.neighborBuilds, builds + 3) << "the steps should rebuild from the spares again";
    EXPECT_EQ(poisonedState.neighborBuilds, s.neighborBuilds);
    for (const auto member : {&ParticleStore::position, &ParticleStore::velocity,
                              &ParticleStore::angularVelocity, &ParticleStore::force}) {
        const Matrix3X& a = s.particles.*member;
        const Matrix3X& b = poisonedState.particles.*member;
        ASSERT_EQ(a.size(), b.size());
        EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
    }
    ASSERT_EQ(s.pairs.size(), poisonedState.pairs.size());
    EXPECT_EQ(std::memcmp(s.pairs.history.data(), poisonedState.pairs.history.data(),
                          s.pairs.history.size() * sizeof(ContactHistory)),
              0);
    EXPECT_EQ(s.pairs.bond, poisonedState.pairs.bond);
    EXPECT_EQ(s.pairs.secondId, poisonedState.pairs.secondId);
}

namespace {

/// Pairs (k, k + 1) of a chain whose particle k sits at storage index at(k).
PairList chainPairs(int n, int (*at)(int, int)) {
    PairList pl;
    for (int k = 0; k + 1 < n; ++k) {
        pl.first.push_back(at(k, n));
        pl.second.push_back(at(k + 1, n));
    }
    return pl;
}

int inChainOrder(int k, int) {
    return k;
}
int scattered(int k, int n) {
    return static_cast<int>((static_cast<long>(k) * 389) % n);
}

}  // namespace

// The re-sort's test: partners' mean index distance must fall to kResortGain of what it is.
TEST(Neighbors, AResortMustBringPartnersNearer) {
    const int n = 1000;
    std::vector<int> identity(n), reversed(n), chainOrder(n);
    for (int k = 0; k < n; ++k) {
        identity[k] = k;
        reversed[k] = n - 1 - k;
        chainOrder[k] = scattered(k, n);  // new index k holds the chain's k-th particle
    }
    const PairList inOrder = chainPairs(n, inChainOrder);
    EXPECT_FALSE(resortBringsPartnersNearer(inOrder, identity)) << "nothing to gain";
    EXPECT_FALSE(resortBringsPartnersNearer(inOrder, reversed)) << "the same distances";
    // Storage scattered (mean distance ~n/3): putting the chain in order brings them to 1.
    const PairList scatteredChain = chainPairs(n, scattered);
    EXPECT_TRUE(resortBringsPartnersNearer(scatteredChain, chainOrder));
    EXPECT_FALSE(resortBringsPartnersNearer(scatteredChain, identity));
    EXPECT_TRUE(resortBringsPartnersNearer(PairList{}, identity)) << "no list to judge by";
}

// In the engine: a due re-sort of a box stored out of spatial order happens; the next ones, with
// the particles a step further, would not bring partners nearer and are skipped, so storage keeps
// its order (and ids their order where storage was in id order).
TEST(Neighbors, ADueResortIsSkippedWhereStorageIsAlreadyLocal) {
    Model model = modelWith(ContactLaw{900, 60000, 0.00032, 0.1}, Unloading::kPlastic);
    EngineOptions options;
    options.sortMinParticles = 0;
    options.sortEveryBuilds = 1;  // due at every build
    State s = randomBox(600, 11, 8e-3);
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws(options);
    initialize(model, s, ws);
    ASSERT_FALSE(ws.neighbors.storageInIdOrder) << "randomBox scatters its ids";
    std::vector<ParticleId> idsAfterFirst;
    for (int k = 0; k < 6; ++k) {
        ws.neighbors.needsRebuild = true;  // a build, and so a due re-sort, at every step
        step(model, s, ws);
        if (k == 0) idsAfterFirst = s.particles.id;
    }
    EXPECT_EQ(s.neighborBuilds, 7);
    EXPECT_EQ(ws.neighbors.resorts, 1) << "only the first re-sort brings partners nearer";
    EXPECT_EQ(s.particles.id, idsAfterFirst) << "skipped re-sorts keep the storage order";
    EXPECT_GT(s.pairs.size(), 1000);
}

// The neighbour kernel (engine/kernels/near_candidates.inc) against the scalar test,
// in every variant this processor runs: runs of every length around the vector width (the last
// one ending at the copies' end, where only the padding follows), ids above and below the
// query's, and candidates on the edge of the range, an ulp inside and outside, where summing the
// range in another order would flip the answer.
TEST(Neighbors, EveryVariantOfTheNeighborKernelFindsTheScalarTestsCandidates) {
    Rng rng(17);
    const NeighborQuery q{0.0, 0.0, 0.0, 0.43e-3, 0.1e-3, 500};  // (at the origin: see below)
    // Runs of 0 … 17 candidates, three times over, in order, with 3 candidates between runs
    // that are never to be reported; the last run ends at the copies' end.
    std::vector<int> runBegin, runEnd;
    int n = 0;
    for (int round = 0; round < 3; ++round)
        for (int length = 0; length <= 17; ++length) {
            n += 3;
            runBegin.push_back(n);
            runEnd.push_back(n + length);
            n += length;
        }
    std::vector<double> x(n + kNeighborLanes - 1, 0.0), y = x, z = x, r = x;
    std::vector<std::int32_t> id(n + kNeighborLanes - 1, 0);
    for (int k = 0; k < n; ++k) {
        r[k] = rng.uniform(0.355e-3, 0.5e-3);
        id[k] = static_cast<std::int32_t>(rng.uniform(250.0, 1000.0));  // (a third below q's)
        const double range = q.radius + r[k] + q.skin;
        if (k % 2 == 0) {
            // On an axis, within an ulp of the range either side: the squared distance is d·d
            // rounded once, so the answer turns on the range's own last bits.
            double d = range;
            const int ulps = static_cast<int>(std::floor(rng.uniform(-1.0, 2.0)));  // −1, 0, 1
            if (ulps != 0) d = std::nextafter(d, ulps > 0 ? 1.0 : 0.0);
            const int axis = k / 2 % 3;
            const double sign = k / 6 % 2 == 0 ? 1.0 : -1.0;
            (axis == 0 ? x : axis == 1 ? y : z)[k] = sign * d;
        } else {  // anywhere up to 1.5 times the range
            const Vec3 u =
                Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
            const double d = range * rng.uniform(0.0, 1.5);
            x[k] = d * u.x();
            y[k] = d * u.y();
            z[k] = d * u.z();
        }
    }
    auto scalarTest = [&](int k) {
        const double dx = x[k] - q.x, dy = y[k] - q.y, dz = z[k] - q.z;
        const double range = q.radius + r[k] + q.skin;
        return (dx * dx + dy * dy) + dz * dz < range * range && id[k] > q.id;
    };
    std::vector<int> expected;
    for (size_t k = 0; k < runBegin.size(); ++k)
        for (int c = runBegin[k]; c < runEnd[k]; ++c)
            if (scalarTest(c)) expected.push_back(c);
    ASSERT_GT(expected.size(), 20u);
    int onTheEdge = 0;  // expected candidates within an ulp of the range
    for (int c : expected) onTheEdge += c % 2 == 0;
    ASSERT_GT(onTheEdge, 3);
    const NeighborCandidates candidates{x.data(), y.data(), z.data(), r.data(), id.data()};
    int variants = 0;
    for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
        if (!kernelIsaAvailable(isa)) continue;
        ++variants;
        std::vector<int> hits(n + kNeighborLanes * runBegin.size(), -1);
        const int found =
            kernelsFor(isa).nearCandidates(candidates, q, runBegin.data(), runEnd.data(),
                                           static_cast<int>(runBegin.size()), hits.data());
        hits.resize(found);
        EXPECT_EQ(hits, expected) << "variant " << static_cast<int>(isa);
    }
    EXPECT_GE(variants, 1);
}
