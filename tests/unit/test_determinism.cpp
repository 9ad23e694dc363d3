// tests/unit/test_determinism.cpp — same seed, same state: across runs, thread counts and storage
// orders.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>
#include <map>

#include "core/rng.h"
#include "scenario/after_cycle.h"
#include "scenario/die.h"
#include "support/scenes.h"

using namespace tabletsim;

namespace {

/// The force pass's team threshold (particles + listed pairs, EngineOptions::teamMinWork) for
/// these tests' small beds: below the engine's default, so that they step on a team as a large bed
/// does.
constexpr int kTeamMinWork = 2000;

/// OpenMP's thread count set for a scope and restored at its end.
class ThreadCount {
  public:
    explicit ThreadCount(int threads) : mSaved(omp_get_max_threads()) {
        omp_set_num_threads(threads);
    }
    ~ThreadCount() { omp_set_num_threads(mSaved); }
    ThreadCount(const ThreadCount&) = delete;
    ThreadCount& operator=(const ThreadCount&) = delete;

  private:
    int mSaved;
};

/// The engine's options with the team threshold at kTeamMinWork, every step on the team (the
/// governor, which may choose one thread on a busy machine, has a test of its own).
EngineOptions teamOptions(EngineOptions::TeamUse use = EngineOptions::TeamUse::kTeam) {
    EngineOptions options;
    options.teamMinWork = kTeamMinWork;
    options.teamUse = use;
    options.teamWindowSteps = 7;  // (kAlternate: a switch every 7 steps)
    options.teamWindowSeconds = 0.0;
    return options;
}

RunConfig smallPour(std::uint64_t seed) {
    RunConfig c;
    c.seed = seed;
    c.particles.count = 700;  // with its pairs above kTeamMinWork
    c.die.diameter = 7e-3;
    c.gravity = 400.0;  // a fast pour: the bed lands and packs within the test's 30000 steps
    return c;
}

/// Bytes of the final state in id order: positions, velocities, angular velocities, forces; then
/// each wall's totals (force, normal force, contacts), summed in id order whatever the storage.
std::vector<double> snapshot(const State& s) {
    const std::vector<int> byId = indexById(s.particles);
    std::vector<double> out;
    for (int i : byId) {
        if (i < 0) continue;
        for (const Matrix3X* m : {&s.particles.position, &s.particles.velocity,
                                  &s.particles.angularVelocity, &s.particles.force})
            for (int c = 0; c < 3; ++c) out.push_back((*m)(c, i));
    }
    for (const Wall& w : s.walls) {
        for (int c = 0; c < 3; ++c) out.push_back(w.force[c]);
        out.push_back(w.normalForce);
        out.push_back(w.contacts);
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

/// How a team splits its blocks: by the threads' measured speeds, or as if one thread were 1000×
/// slower than the other (planted timings before every step: that thread ends with no blocks).
enum class Split { kMeasured, kFirstThreadSlow, kSecondThreadSlow };

/// A split's per-thread times as if thread `slow` (0 or 1) were 1000× slower than the other.
std::vector<double> plantedSeconds(int slow) {
    return slow == 0 ? std::vector<double>{1.0, 1e-3} : std::vector<double>{1e-3, 1.0};
}

/// After steps with plantedSeconds(slow): the slow thread ends with no blocks of `loop`, and at the
/// last step it took (almost) no time.
void expectSlowThreadIdle(const BlockSplit& split, int slow, const char* loop) {
    ASSERT_EQ(split.bounds.size(), 3u);
    EXPECT_EQ(split.bounds[slow + 1] - split.bounds[slow], 0)
        << "the slow thread should end with no " << loop << " blocks";
    EXPECT_LT(split.seconds[slow], 0.2 * split.seconds[1 - slow])
        << "the " << loop << " loop does not follow the split";
}

std::vector<double> pour(std::uint64_t seed, int threads, int steps, bool reorderMidway,
                         Neighbors neighbors = Neighbors::kVerlet, Split split = Split::kMeasured,
                         EngineOptions::TeamUse use = EngineOptions::TeamUse::kTeam) {
    const ThreadCount threadCount(threads);
    RunConfig config = smallPour(seed);
    if (neighbors == Neighbors::kSearchEveryStep) config.skin = 1e-12;  // [m]: rebuilds each step
    EngineOptions options = teamOptions(use);
    if (neighbors == Neighbors::kVerletSorted) {
        options.sortMinParticles = 0;  // the pour is below the default threshold
        options.sortEveryBuilds = 3;
    }
    DieSimulation sim(config, options);
    sim.startFill();
    const Model model = sim.model();
    const std::int64_t buildsBefore = sim.state().neighborBuilds;
    BlockSplit searchAtLastBuild;  // the neighbour search's split and times, at the last rebuild
    for (int k = 0; k < steps; ++k) {
        if (reorderMidway && k == steps / 2) {
            // Reverse storage order, then a random-looking interleave: ids stay, storage changes.
            std::vector<int> order(sim.state().particles.size());
            for (size_t i = 0; i < order.size(); ++i)
                order[i] = static_cast<int>((i * 389) % order.size());
            reorderParticles(sim.state(), sim.workspace(), order);
        }
        if (split != Split::kMeasured) {
            const std::vector<double> seconds =
                plantedSeconds(split == Split::kFirstThreadSlow ? 0 : 1);
            sim.workspace().forces.pairSplit.seconds = seconds;
            sim.workspace().forces.particleSplit.seconds = seconds;
            sim.workspace().neighbors.searchSplit.seconds = seconds;  // (read at the next rebuild)
        }
        const std::int64_t buildsNow = sim.state().neighborBuilds;
        step(model, sim.state(), sim.workspace());
        if (sim.state().neighborBuilds != buildsNow)
            searchAtLastBuild = sim.workspace().neighbors.searchSplit;
    }
    if (split != Split::kMeasured) {
        const int slow = split == Split::kFirstThreadSlow ? 0 : 1;
        expectSlowThreadIdle(sim.workspace().forces.pairSplit, slow, "pair");
        expectSlowThreadIdle(searchAtLastBuild, slow, "neighbour search");
    }
    const std::int64_t builds = sim.state().neighborBuilds - buildsBefore;
    if (neighbors == Neighbors::kVerletSorted)
        EXPECT_GE(sim.workspace().neighbors.resorts, 2) << "the pour's storage should be re-sorted";
    if (neighbors == Neighbors::kSearchEveryStep)
        EXPECT_EQ(builds, steps) << "the reference path searches neighbours at every step";
    else
        EXPECT_LT(builds, steps / 5) << "the Verlet list should outlive several steps";
    int touching = 0;
    for (std::uint8_t t : sim.workspace().forces.pairTouching) touching += t;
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

// The team governor (engine/team.h) runs windows of steps on the team or on one thread; switching
// between them every 7 steps, rebuilds and re-sorts included, leaves the bits as one thread's. The
// adaptive governor on two threads too (whatever it chose on this machine).
TEST(Determinism, TheTeamGovernorSwitchingThreadsChangesNothing) {
    const std::vector<double> reference = pour(3, 1, kSteps, false);
    EXPECT_TRUE(
        bitwiseEqual(reference, pour(3, 2, kSteps, false, Neighbors::kVerletSorted,
                                     Split::kMeasured, EngineOptions::TeamUse::kAlternate)));
    EXPECT_TRUE(bitwiseEqual(reference, pour(3, 2, kSteps, false, Neighbors::kVerlet,
                                             Split::kMeasured, EngineOptions::TeamUse::kAdaptive)));
}

// The governor's choice from its timings: one thread where the team's windows are slower (a
// busy machine), the team where they are faster; the probes space out while they confirm it.
TEST(TeamGovernor, ChoosesTheFasterModeFromItsWindows) {
    EngineOptions o;
    o.teamWindowSteps = 4;
    o.teamWindowSeconds = 0.0;
    auto runWindows = [&](TeamGovernor& g, int windows, double teamSeconds, double soloSeconds) {
        int soloSteps = 0;
        for (int k = 0; k < 4 * windows; ++k) {
            const int threads = g.threadsForStep(2, o);
            soloSteps += threads == 1;
            g.stepTook(threads == 1 ? soloSeconds : teamSeconds, false, o);
        }
        return soloSteps;
    };
    TeamGovernor busy;
    // Team steps 2.3 × slower than one thread's: after the first probe it stays on one thread but
    // for the team's short probe windows.
    const int soloBusy = runWindows(busy, 400, 2.3e-3, 1e-3);
    EXPECT_GT(soloBusy, 4 * 400 * 9 / 10);
    TeamGovernor quiet;
    const int soloQuiet = runWindows(quiet, 400, 0.55e-3, 1e-3);
    EXPECT_LT(soloQuiet, 4 * 400 / 50);  // short probes only, spaced out
    EXPECT_GT(soloQuiet, 0);
    // The machine gets busy midway: the governor moves to one thread within a few windows.
    runWindows(quiet, 20, 2.3e-3, 1e-3);
    EXPECT_GE(runWindows(quiet, 10, 2.3e-3, 1e-3), 4 * 9);  // (short team probes only)
    EXPECT_EQ(quiet.threadsForStep(2, o), 1);
    EngineOptions team = o;
    team.teamUse = EngineOptions::TeamUse::kTeam;
    EXPECT_EQ(quiet.threadsForStep(2, team), 2);
}

// Stepped inside another parallel region (a caller running its own runs on a team) the engine's
// region is nested and gets one thread whatever it asks for. A team's scatter, whose threads wait
// for each other's crossing pairs, would never end there, so that one thread scatters every row;
// below its team threshold the force pass must not take the caller's team for its own.
TEST(Determinism, ASimulationSteppedInsideAParallelRegionGivesTheSameState) {
    const std::vector<double> reference = pour(3, 1, kSteps, false);
    std::vector<double> nested;
#pragma omp parallel num_threads(2)
    {
#pragma omp masked
        nested = pour(3, 2, kSteps, false);
    }
    EXPECT_TRUE(bitwiseEqual(reference, nested));
}

// A team gives the same state whichever way it splits the pair and particle blocks and the
// neighbour search's particles.
TEST(Determinism, TheTeamsSplitOfTheBlocksChangesNothing) {
    const std::vector<double> reference = pour(3, 1, kSteps, false);
    EXPECT_TRUE(bitwiseEqual(
        reference, pour(3, 2, kSteps, false, Neighbors::kVerlet, Split::kFirstThreadSlow)));
    EXPECT_TRUE(bitwiseEqual(
        reference, pour(3, 2, kSteps, false, Neighbors::kVerlet, Split::kSecondThreadSlow)));
}

namespace {

/// The state after `steps` of a pour of 2500 pellets (above the drift's parallel threshold, which
/// counts particles alone), with the drift's split planted as if the thread `slow` (0 or 1; −1:
/// none) were 1000× slower than the other; checks that that thread ends with no drift blocks.
std::vector<double> largePour(int threads, int steps, int slow) {
    const ThreadCount threadCount(threads);
    RunConfig config = smallPour(7);
    config.particles.count = 2500;
    DieSimulation sim(config, teamOptions());
    sim.startFill();
    const Model model = sim.model();
    for (int k = 0; k < steps; ++k) {
        if (slow >= 0) sim.workspace().drift.split.seconds = plantedSeconds(slow);
        step(model, sim.state(), sim.workspace());
    }
    if (slow >= 0) expectSlowThreadIdle(sim.workspace().drift.split, slow, "drift");
    return snapshot(sim.state());
}

}  // namespace

// The drift's blocks, too, may go to either thread without changing a bit.
TEST(Determinism, TheDriftsSplitChangesNothing) {
    constexpr int kDriftSteps = 400;
    const std::vector<double> reference = largePour(1, kDriftSteps, -1);
    EXPECT_TRUE(bitwiseEqual(reference, largePour(2, kDriftSteps, 0)));
    EXPECT_TRUE(bitwiseEqual(reference, largePour(2, kDriftSteps, 1)));
}

// BlockSplit: equal ranges to begin with; then shares that move halfway towards equal times and
// carry over to another block count; the ranges always cover every block once, in order.
TEST(Determinism, BlockSplitFollowsTheThreadsSpeeds) {
    BlockSplit split;
    split.rebalance(100, 2);
    EXPECT_EQ(split.bounds, (std::vector<int>{0, 50, 100}));
    split.seconds = {1.0, 3.0};  // the second thread 3× slower per block
    split.rebalance(100, 2);
    // Equal times would give it 25 blocks; halfway from 50: 37.5 → the first thread 62 or 63.
    EXPECT_NEAR(split.bounds[1], 62.5, 0.5);
    EXPECT_EQ(split.bounds.back(), 100);
    for (int k = 0; k < 30; ++k) {
        const double first = split.bounds[1] * 1.0, second = (100 - split.bounds[1]) * 3.0;
        split.seconds = {first, second};  // the same speeds, measured again
        split.rebalance(100, 2);
    }
    EXPECT_NEAR(split.bounds[1], 75, 1) << "converges to equal times";
    split.seconds = {1.0, 0.0};  // a thread with no time: start again
    split.rebalance(100, 2);
    EXPECT_EQ(split.bounds, (std::vector<int>{0, 50, 100}));
    split.seconds = {1.0, 3.0};
    split.rebalance(200, 2);  // a rebuild changed the block count: the shares carry over
    EXPECT_NEAR(split.bounds[1], 125, 1);
    split.seconds = {1.0, 1.0};
    split.rebalance(7, 3);  // another thread count: equal ranges
    EXPECT_EQ(split.bounds.size(), 4u);
    EXPECT_EQ(split.bounds.front(), 0);
    EXPECT_EQ(split.bounds.back(), 7);
    for (int t = 0; t < 3; ++t) EXPECT_LE(split.bounds[t], split.bounds[t + 1]);
}

// The plain reference path (a neighbour search at every step, no skin) against the Verlet list,
// and an arbitrary storage permutation midway, on a team and on one thread (which adds each pair's
// force to its particles as it goes only while storage is in id order).
TEST(Determinism, ReorderingAndTheVerletListChangeNothing) {
    const std::vector<double> reference = pour(3, 2, kSteps, false, Neighbors::kSearchEveryStep);
    EXPECT_TRUE(bitwiseEqual(reference, pour(3, 2, kSteps, false)));
    EXPECT_TRUE(bitwiseEqual(reference, pour(3, 2, kSteps, true)));
    EXPECT_TRUE(bitwiseEqual(reference, pour(3, 1, kSteps, true)));
}

namespace {

/// Walls' force totals and the state after a pour that loses most of its particles midway, so the
/// engine goes from stepping on a team to stepping on one thread (below kTeamMinWork).
std::vector<double> pourThenShrink(int threads) {
    const ThreadCount threadCount(threads);
    DieSimulation sim(smallPour(3), teamOptions());
    sim.startFill();
    const Model model = sim.model();
    for (int k = 0; k < kSteps / 2; ++k) step(model, sim.state(), sim.workspace());
    std::vector<int> kept(200);
    for (int i = 0; i < 200; ++i) kept[i] = 2 * i;  // every other of the lower storage indices
    reorderParticles(sim.state(), sim.workspace(), kept);
    std::vector<double> out;
    for (int k = 0; k < 3; ++k) {
        step(model, sim.state(), sim.workspace());
        for (const Wall& w : sim.state().walls) {
            for (int c = 0; c < 3; ++c) out.push_back(w.force[c]);
            out.push_back(w.normalForce);
            out.push_back(w.contacts);
        }
    }
    EXPECT_LT(sim.state().particles.size() + sim.state().pairs.size(), kTeamMinWork)
        << "the shrunken bed should step on one thread";
    EXPECT_GT(sim.state().walls[kDieWall].contacts + sim.state().walls[kLowerPunch].contacts, 10);
    const std::vector<double> state = snapshot(sim.state());
    out.insert(out.end(), state.begin(), state.end());
    return out;
}

}  // namespace

// Per-thread scratch (wall touches, bond events) filled while a team stepped must not be summed
// again once the engine steps on one thread.
TEST(Determinism, ATeamShrinkingToOneThreadLeavesNoStaleContributions) {
    EXPECT_TRUE(bitwiseEqual(pourThenShrink(1), pourThenShrink(2)));
}

namespace {

/// A pressed tablet after one cycle of a fill: its state, live bonds in key order, the break log
/// and the max punch force. vectorKernel false: pairs through the scalar reference loop.
std::vector<double> compressOnThreads(RunConfig c, const State& fill, int threads,
                                      bool vectorKernel = true) {
    const ThreadCount threadCount(threads);
    EngineOptions options = teamOptions();
    options.vectorKernels = vectorKernel;
    DieSimulation sim(c, options);
    sim.adoptFill(fill);
    const CompressionReport r = sim.compress({});
    const State& s = sim.state();
    EXPECT_TRUE(sim.workspace().neighbors.storageInIdOrder)
        << "the pair loop should add each pair's force to its particles as it goes";
    if (threads > 1)  // the team's scatter: the later segments' threads took crossing pairs
        EXPECT_GT(sim.workspace().forces.crossingPairsEvaluated, 1000000)
            << "a team should pass crossing pairs between its threads";
    EXPECT_EQ(!sim.workspace().forces.pairBlocksPerThread.empty(),
              vectorKernel && widestKernelIsa() != KernelIsa::kGeneric)
        << "the pairs should go through the kernels exactly when they are on";
    std::vector<double> out = snapshot(s);
    for (int b : s.bonds.byKey()) {
        out.push_back(static_cast<double>(s.bonds.key[b]));
        out.push_back(s.bonds.breakForce[b]);
        out.push_back(s.bonds.force[b]);
    }
    for (const BrokenBond& b : s.bonds.brokenLog) {
        out.push_back(b.time);
        out.push_back(b.idA);
        out.push_back(b.idB);
        out.push_back(b.breakForce);
    }
    out.push_back(r.maxUpperForce);
    EXPECT_GT(s.particles.size() + s.pairs.size(), kTeamMinWork)
        << "the cycle should step on a team";
    EXPECT_GT(r.bondsAtMax, 500) << "the test should form many bonds";
    EXPECT_GT(s.bonds.broken, 10) << "the test should break bonds on unloading";
    return out;
}

}  // namespace

// Bonds form, re-form and break in pair order whatever thread found them: a bonded compaction
// cycle above kTeamMinWork ends bitwise the same on one, two and three threads, and the
// same as with the scalar reference loop for bonded pairs instead of the vector kernel. Storage
// stays in id order, so every team scatters, with the crossing pairs of each segment taken by the
// later segments' threads (three threads: also from the first segment into the third).
TEST(Determinism, BondedCompactionIsTheSameOnOneAndTwoThreads) {
    RunConfig c;
    c.seed = 11;
    c.particles.count = 450;  // with its pairs above kTeamMinWork
    c.die.diameter = 7e-3;
    c.compression.minSeparation = 4.4e-3;  // 111 % of the solid height
    c.compression.halfPeriod = 0.02;       // a fast cycle keeps the test short
    c.bonds.law.minForce = 0.015;
    c.bonds.law.coefficient = 3e4;  // weak bonds: some break as the tablet springs back
    c.bonds.law.relaxation = 0.5;
    DieSimulation filler(c);
    filler.fill({});
    const State fill = filler.state();
    const std::vector<double> reference = compressOnThreads(c, fill, 1, /*vectorKernel=*/false);
    EXPECT_TRUE(bitwiseEqual(reference, compressOnThreads(c, fill, 1)));
    EXPECT_TRUE(bitwiseEqual(reference, compressOnThreads(c, fill, 2)));
    EXPECT_TRUE(bitwiseEqual(reference, compressOnThreads(c, fill, 3)));
}

namespace {

/// The force pass's team threshold for the after-cycle test's tablet: 150 pellets and their pairs
/// lie below kTeamMinWork, and their test would otherwise step on one thread on any thread count.
constexpr int kSmallTabletTeamMinWork = 400;

/// A small tablet pressed from `fill`, ejected, relaxed and broken once on `threads` threads: the
/// state after the test, then the ejection's, the relaxation's and the test's results and rows.
std::vector<double> afterCycleOnThreads(const RunConfig& c, const State& fill, int threads) {
    const ThreadCount threadCount(threads);
    EngineOptions options = teamOptions();
    options.teamMinWork = kSmallTabletTeamMinWork;
    DieSimulation sim(c, options);
    sim.adoptFill(fill);
    sim.compress({});
    const std::int64_t crossingBefore = sim.workspace().forces.crossingPairsEvaluated;
    const AfterCycleReport r = ejectAndTest(sim, {}, RunControl{});
    EXPECT_GT(sim.state().particles.size() + sim.state().pairs.size(), kSmallTabletTeamMinWork)
        << "the test should step on a team";
    if (threads > 1)
        EXPECT_GT(sim.workspace().forces.crossingPairsEvaluated, crossingBefore + 100000)
            << "after the cycle, too, a team should pass crossing pairs between its threads";
    EXPECT_EQ(r.tests.size(), 1u);
    std::vector<double> out = snapshot(sim.state());
    const EjectionReport& e = r.ejection;
    out.insert(out.end(), {e.maxPunchForce, e.punchZAtMaxForce, e.maxDieAxialForce,
                           static_cast<double>(e.bondsBroken), e.simulatedTime});
    for (const EjectionRow& row : e.rows)
        out.insert(out.end(), {row.punchForce, row.dieAxialForce, row.dieRadialForce});
    const RelaxationReport& x = r.relaxation;
    out.insert(out.end(), {x.relaxed.thickness, x.relaxed.diameter, x.strength,
                           static_cast<double>(x.bonds), static_cast<double>(x.bondsBroken)});
    for (const BreakingTest& t : r.tests) {
        EXPECT_GT(t.bondsBroken, 0) << "the test should break bonds";
        out.insert(out.end(), {t.peakForce, t.travelAtPeak, static_cast<double>(t.broke),
                               static_cast<double>(t.bondsBroken), t.planeBroken});
        out.insert(out.end(), t.fragmentMass.begin(), t.fragmentMass.end());
        for (const BreakingRow& row : t.rows) out.push_back(row.force);
        for (const BrokenBond& b : t.brokenBonds) out.insert(out.end(), {b.time, b.breakForce});
    }
    return out;
}

}  // namespace

// The phases after the cycle (docs/model.md §12–13) are the same to the bit on one and two
// threads: the tablet of tests/cli/configs/breaking_case.toml pressed, pushed out of the die,
// relaxed on the die table and broken between the platens once, its force pass on a team.
TEST(Determinism, EjectionRelaxationAndABreakingTestAreTheSameOnOneAndTwoThreads) {
    RunConfig c;
    c.particles.count = 150;
    c.die.diameter = 5e-3;
    c.die.depth = 6e-3;
    c.compression.halfPeriod = 0.05;
    c.compression.minSeparation = 3e-3;
    c.bonds.law.coefficient = 3e4;
    c.ejection.enabled = true;
    c.ejection.speed = 0.1;
    c.breakingTest.enabled = true;
    c.breakingTest.orientations = 1;
    c.breakingTest.platenSpeed = 0.005;
    c.breakingTest.maxStrain = 0.1;
    DieSimulation filler(c);
    filler.fill({});
    const State fill = filler.state();
    EXPECT_TRUE(bitwiseEqual(afterCycleOnThreads(c, fill, 1), afterCycleOnThreads(c, fill, 2)));
}

namespace {

/// The pellet scenes' model: the printed Eq. 1 law, plastic unloading, μ = 0.3, no bonds.
Model pelletSceneModel() {
    return tabletsim::testing::modelWith(ContactLaw{900, 60000, 0.00032, 0.1}, Unloading::kPlastic,
                                         0.3);
}

/// Pellets of the mean size at `positions` with `velocities` [m/s] (ids in that order), after
/// `steps` steps of `model` without gravity or walls on `threads` threads with the force pass's
/// team threshold at `teamMinWork` and every step above it on the team (teamOptions).
void stepPellets(Model model, const std::vector<Vec3>& positions,
                 const std::vector<Vec3>& velocities, int threads, int teamMinWork, int steps,
                 State& s, Workspace& ws) {
    const ThreadCount threadCount(threads);
    ws.options = teamOptions();
    ws.options.teamMinWork = teamMinWork;
    for (size_t k = 0; k < positions.size(); ++k) {
        const int i = s.particles.add(static_cast<ParticleId>(k), positions[k],
                                      tabletsim::testing::kPelletRadius,
                                      tabletsim::testing::kPelletDensity, 0);
        s.particles.velocity.col(i) = velocities[k];
    }
    model = resolveModel(model, s.particles, s.walls);
    initialize(model, s, ws);
    for (int k = 0; k < steps; ++k) step(model, s, ws);
}

/// stepPellets with pelletSceneModel, each pellet given a random velocity within ±maxSpeed [m/s]
/// per axis (seeded).
void stepPressedPellets(const std::vector<Vec3>& positions, const Vec3& maxSpeed,
                        std::uint64_t seed, int threads, int teamMinWork, int steps, State& s,
                        Workspace& ws) {
    Rng rng(seed);
    std::vector<Vec3> velocities;
    for (size_t k = 0; k < positions.size(); ++k)
        velocities.push_back(Vec3(rng.uniform(-maxSpeed.x(), maxSpeed.x()),
                                  rng.uniform(-maxSpeed.y(), maxSpeed.y()),
                                  rng.uniform(-maxSpeed.z(), maxSpeed.z())));
    stepPellets(pelletSceneModel(), positions, velocities, threads, teamMinWork, steps, s, ws);
}

/// Positions of a cube of 10 × 10 × 10 pellets on a lattice, each pressed 1 % into its six
/// neighbours; ids run along x, then y, then z [m].
std::vector<Vec3> latticePositions() {
    const double spacing = 1.98 * tabletsim::testing::kPelletRadius;  // [m]: 1 % overlap
    std::vector<Vec3> positions;
    for (int k = 0; k < 1000; ++k)
        positions.push_back(spacing * Vec3(k % 10, k / 10 % 10, k / 100));
    return positions;
}

/// A cube of 10 × 10 × 10 pellets on a lattice, each pressed into its six neighbours and given a
/// random velocity, after 200 steps on `threads` threads with the force pass's team threshold at
/// `teamMinWork`; `teamed`: whether the force pass stepped on a team.
std::vector<double> latticeCube(int threads, int teamMinWork, bool& teamed) {
    State s;
    Workspace ws;
    stepPressedPellets(latticePositions(), Vec3::Constant(0.05), 21, threads, teamMinWork, 200, s,
                       ws);
    EXPECT_EQ(s.pairs.size(), 3 * 900) << "the cube lists its lattice neighbours";
    teamed = !ws.forces.pairSplit.bounds.empty();  // (rebalanced on a team only)
    if (teamed) EXPECT_GT(ws.forces.crossingPairsEvaluated, 0) << "a team in id order scatters";
    return snapshot(s);
}

}  // namespace

// The force pass steps on a team from EngineOptions::teamMinWork particles + listed pairs on. By
// default a bed of 1000 pellets (3700 with its pairs) is below that and steps on one thread, as the
// paper's 616-pellet tablet does; with the threshold lowered the same bed steps on a team, to the
// same bits.
TEST(Determinism, TheForcePassTakesATeamFromItsThresholdOn) {
    bool teamed = true;
    const std::vector<double> reference = latticeCube(1, EngineOptions{}.teamMinWork, teamed);
    EXPECT_FALSE(teamed);
    const std::vector<double> byDefault = latticeCube(2, EngineOptions{}.teamMinWork, teamed);
    EXPECT_FALSE(teamed) << "below the default threshold the force pass takes one thread";
    EXPECT_TRUE(bitwiseEqual(reference, byDefault));
    const std::vector<double> lowered = latticeCube(2, 3000, teamed);
    EXPECT_TRUE(teamed) << "above a lowered threshold the force pass takes a team";
    EXPECT_TRUE(bitwiseEqual(reference, lowered));
    EXPECT_GT(EngineOptions{}.teamMinWork, 3700)
        << "the default should keep such a bed on one thread";
}

namespace {

/// The lattice cube with bonds (every pressed pair bonds at the first force pass, all of one
/// shape), set bursting at a uniform strain rate, after 1500 steps on `threads` threads with a team
/// from kTeamMinWork on: the state, then the break log in its order (time, ids, midpoint, F_BMax).
/// `mostInOneStep`: the largest number of bonds logged at one time; `spansTheCube`: whether those
/// include a bond of the cube's lowest layer and one of its highest, which lie in the first and the
/// last segment of a team.
std::vector<double> burstCube(int threads, int& mostInOneStep, bool& spansTheCube) {
    Model model = pelletSceneModel();
    model.bondsForm = true;
    model.bond.minForce = 1e-3;      // [N]: below the 1 % overlap's loading force, 7.9e-3 N
    model.bond.coefficient = 1e5;    // [N/m²]: F_BMax = 1.1e-3 N on the lattice's bonds
    const double strainRate = 50.0;  // [1/s]: neighbours part at 0.04 m/s
    const std::vector<Vec3> positions = latticePositions();
    Vec3 centre = Vec3::Zero();
    for (const Vec3& x : positions) centre += x / static_cast<double>(positions.size());
    std::vector<Vec3> velocities;
    for (const Vec3& x : positions) velocities.push_back(strainRate * (x - centre));
    State s;
    Workspace ws;
    stepPellets(model, positions, velocities, threads, kTeamMinWork, 1500, s, ws);
    if (threads > 1)
        EXPECT_GT(ws.forces.crossingPairsEvaluated, 0) << "a team in id order scatters";
    std::map<double, std::vector<const BrokenBond*>> byTime;
    for (const BrokenBond& b : s.bonds.brokenLog) byTime[b.time].push_back(&b);
    mostInOneStep = 0;
    spansTheCube = false;
    for (const auto& [time, broken] : byTime) {
        if (static_cast<int>(broken.size()) <= mostInOneStep) continue;
        mostInOneStep = static_cast<int>(broken.size());
        const auto lowest = [](const BrokenBond* b) { return b->idA < 100; };
        const auto highest = [](const BrokenBond* b) { return b->idB >= 900; };
        spansTheCube = std::any_of(broken.begin(), broken.end(), lowest) &&
                       std::any_of(broken.begin(), broken.end(), highest);
    }
    EXPECT_EQ(s.bonds.aliveCount(), 0) << "the cube should burst apart, every bond broken";
    std::vector<double> out = snapshot(s);
    for (const BrokenBond& b : s.bonds.brokenLog)
        out.insert(out.end(), {b.time, static_cast<double>(b.idA), static_cast<double>(b.idB),
                               b.position.x(), b.position.y(), b.position.z(), b.breakForce});
    return out;
}

}  // namespace

// Bonds breaking in one step on different threads are logged in pair order, as one thread logs
// them: a bonded cube bursting apart, its bonds breaking by the hundred in one step across the
// team's segments (a pair still pressed when its bond breaks bonds again, and breaks again), leaves
// the same break log, to the bit and in the same order, on one and two threads. Each thread lists
// its events in its own order, the crossing pairs it took from earlier segments first, so the log
// comes out in thread order unless the events are sorted after the pass.
TEST(Determinism, BondsBrokenInOneStepOnATeamAreLoggedInPairOrder) {
    int mostInOneStep = 0;
    bool spansTheCube = false;
    const std::vector<double> reference = burstCube(1, mostInOneStep, spansTheCube);
    EXPECT_GT(mostInOneStep, 100) << "bonds should break by the hundred in one step";
    EXPECT_TRUE(spansTheCube) << "in one step, bonds should break in both ends of the cube";
    EXPECT_TRUE(bitwiseEqual(reference, burstCube(2, mostInOneStep, spansTheCube)));
}

namespace {

/// A straight chain of 2100 pellets along x, each pressed into the next and given a random
/// velocity, after kChainSteps steps on `threads` threads (a team from kTeamMinWork on). Its pair
/// list is (k, k + 1) in pair order, one pair per row, so a team's segment boundary falls where a
/// pair block begins (the pair split's bounds are whole blocks) and thread 0's only crossing pair
/// is the last pair of its last block: a touching pair at a block's very end, where a team's pair
/// loop must switch to its crossing code. `crossingPairSteps`: the crossing pairs the team
/// evaluated, summed over the steps.
constexpr int kChainSteps = 300;

std::vector<double> pressedChain(int threads, std::int64_t& crossingPairSteps) {
    const double spacing = 1.99 * tabletsim::testing::kPelletRadius;  // [m]: 0.5 % overlap
    constexpr int kPellets = 2100;
    std::vector<Vec3> positions;
    for (int k = 0; k < kPellets; ++k) positions.push_back(Vec3(spacing * k, 0, 0));
    State s;
    Workspace ws;
    stepPressedPellets(positions, Vec3(0.002, 0.05, 0.05), 23, threads, kTeamMinWork, kChainSteps,
                       s, ws);
    EXPECT_EQ(s.pairs.size(), kPellets - 1) << "the chain lists its neighbours alone";
    for (int c = 0; c < s.pairs.size(); ++c)
        if (s.pairs.first[c] != c || s.pairs.second[c] != c + 1) {
            ADD_FAILURE() << "pair " << c << " is not (" << c << ", " << c + 1 << ")";
            break;
        }
    int touching = 0;
    for (std::uint8_t t : ws.forces.pairTouching) touching += t;
    EXPECT_GT(touching, kPellets / 2) << "most of the chain should stay pressed";
    crossingPairSteps = ws.forces.crossingPairsEvaluated;
    return snapshot(s);
}

}  // namespace

// Where a thread's first crossing pair is the last pair of a block, that block takes the crossing
// code (the pair's result is the partner thread's, published, not the owner's to add): the chain
// ends bitwise where one thread leaves it. One crossing pair in every force pass of the team says
// that the segment boundary stayed inside the pair list throughout.
TEST(Determinism, AFirstCrossingPairAtABlocksEndIsTakenAsCrossing) {
    std::int64_t crossingPairSteps = -1;
    const std::vector<double> reference = pressedChain(1, crossingPairSteps);
    EXPECT_EQ(crossingPairSteps, 0) << "one thread passes no pairs between threads";
    const std::vector<double> team = pressedChain(2, crossingPairSteps);
    EXPECT_EQ(crossingPairSteps, kChainSteps + 1)  // initialize's force pass and each step's
        << "the team should take one crossing pair a force pass";
    EXPECT_TRUE(bitwiseEqual(reference, team));
}

namespace {

/// A short compaction of one fill with the given skin [m] (≤ 0: the default): the state, the
/// walls' totals and the max punch force; also how the wall contact list was kept.
struct PressedWithSkin {
    std::vector<double> values;
    std::int64_t pairBuilds = 0, wallListBuilds = 0;
    int wallEntries = 0, wallPairs = 0;
};

PressedWithSkin compressWithSkin(RunConfig c, const State& fill, double skin) {
    if (skin > 0.0) c.skin = skin;
    DieSimulation sim(c);
    sim.adoptFill(fill);
    const std::int64_t pairBuildsBefore = sim.state().neighborBuilds;
    const std::int64_t wallBuildsBefore = sim.workspace().wallList.builds;
    const CompressionReport r = sim.compress({});
    PressedWithSkin out;
    out.values = snapshot(sim.state());
    for (const Wall& w : sim.state().walls) {
        for (int k = 0; k < 3; ++k) out.values.push_back(w.force[k]);
        out.values.push_back(w.normalForce);
        out.values.push_back(w.contacts);
    }
    out.values.push_back(r.maxUpperForce);
    out.values.push_back(r.maxLowerForce);
    out.pairBuilds = sim.state().neighborBuilds - pairBuildsBefore;
    out.wallListBuilds = sim.workspace().wallList.builds - wallBuildsBefore;
    out.wallEntries = sim.state().wallContacts.size();
    out.wallPairs = sim.state().particles.size() * static_cast<int>(sim.state().walls.size());
    EXPECT_GT(r.maxUpperForce, 0.0) << "the punch should press the bed";
    return out;
}

}  // namespace

// The engine evaluates a wall only for the particles listed within its reach; the list is rebuilt
// when the particles' Verlet list is, and when a wall (the moving punch) has moved half the skin.
// A compaction with the default skin ends bitwise where the reference path (no skin: both lists
// rebuilt at every step) does.
TEST(Determinism, TheWallContactListChangesNothingAsThePunchMoves) {
    RunConfig c;
    c.seed = 4;
    c.particles.count = 250;
    c.die.diameter = 6e-3;
    c.compression.minSeparation = 3.0e-3;
    c.compression.halfPeriod = 0.005;  // a fast stroke: the punch outruns the particles' rebuilds
    DieSimulation filler(c);
    filler.fill({});
    const State fill = filler.state();
    const PressedWithSkin verlet = compressWithSkin(c, fill, 0.0);
    const PressedWithSkin reference = compressWithSkin(c, fill, 1e-12);
    EXPECT_TRUE(bitwiseEqual(reference.values, verlet.values));
    EXPECT_EQ(reference.wallListBuilds, reference.pairBuilds)
        << "the reference path rebuilds both lists at every step";
    EXPECT_GT(verlet.wallListBuilds, verlet.pairBuilds)
        << "the moving punch should trigger rebuilds of its own";
    EXPECT_LT(verlet.wallEntries, verlet.wallPairs / 2)
        << "most particle–wall pairs are out of reach";
}

namespace {

/// Every touching contact's history, keyed by what it joins (ids; a wall as −1 − its index),
/// as the history's bytes: positions in the lists do not matter, the bits do.
std::map<std::pair<ParticleId, ParticleId>, std::vector<double>> historiesById(const State& s) {
    std::map<std::pair<ParticleId, ParticleId>, std::vector<double>> out;
    const auto bytes = [](const ContactHistory& h) {
        return std::vector<double>{h.tangential.x(), h.tangential.y(), h.tangential.z(),
                                   h.maxOverlap};
    };
    // Rows by the ids they were built with: a reordering leaves the storage indices stale.
    const PairList& pl = s.pairs;
    for (int row = 0; row + 1 < static_cast<int>(pl.rowStart.size()); ++row)
        for (int k = pl.rowStart[row]; k < pl.rowStart[row + 1]; ++k)
            if (!pl.history[k].isZero())
                out[{pl.rowOwnerId[row], pl.secondId[k]}] = bytes(pl.history[k]);
    const std::vector<ParticleId>& id = s.particles.id;
    const WallContactList& wc = s.wallContacts;
    for (int i = 0; i + 1 < static_cast<int>(wc.start.size()); ++i)
        for (int k = wc.start[i]; k < wc.start[i + 1]; ++k)
            if (!wc.history[k].isZero()) out[{id[i], -1 - wc.wall[k]}] = bytes(wc.history[k]);
    return out;
}

/// Pours, then (re)initializes the simulation at the poured state, on `threads` threads, with
/// the storage shuffled first where `shuffled`; expects every history to keep its bits.
void expectInitializeKeepsHistories(int threads, bool shuffled) {
    const ThreadCount threadCount(threads);
    DieSimulation sim(smallPour(5), teamOptions());
    sim.startFill();
    const Model model = sim.model();
    for (int k = 0; k < kSteps; ++k) step(model, sim.state(), sim.workspace());
    if (shuffled) {
        std::vector<int> order(sim.state().particles.size());
        for (size_t i = 0; i < order.size(); ++i)
            order[i] = static_cast<int>((i * 389) % order.size());
        reorderParticles(sim.state(), sim.workspace(), order);
    }
    const auto before = historiesById(sim.state());
    initialize(model, sim.state(), sim.workspace());
    const auto after = historiesById(sim.state());
    int walls = 0, sliding = 0;
    for (const auto& [joins, h] : before) {
        walls += joins.second < 0;
        sliding += h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0;
    }
    EXPECT_GT(before.size(), 300u) << "the pour should hold many touching contacts";
    EXPECT_GT(walls, 20) << "and many touching a wall";
    EXPECT_GT(sliding, 300) << "with tangential springs for the friction update to turn";
    ASSERT_EQ(before.size(), after.size());
    int changed = 0;
    for (const auto& [joins, h] : before) {
        const auto it = after.find(joins);
        ASSERT_NE(it, after.end())
            << "a contact lost its history: " << joins.first << "–" << joins.second;
        changed += !bitwiseEqual(h, it->second);
    }
    EXPECT_EQ(changed, 0) << "contacts whose history initialize() changed (threads " << threads
                          << (shuffled ? ", shuffled storage)" : ", storage in id order)");
}

}  // namespace

// initialize() evaluates the forces at a state without stepping it (docs/engine.md): with Δt = 0
// the friction update still turns ξ into the tangent plane and caps it, so each block's histories
// are put back after it is evaluated — on one thread and on a team (whose crossing pairs another
// thread keeps), with storage in id order and shuffled.
TEST(Determinism, InitializeKeepsEveryContactHistory) {
    for (int threads : {1, 2})
        for (bool shuffled : {false, true}) expectInitializeKeepsHistories(threads, shuffled);
}
