// engine/force_pass.cpp — a force pass's plan and set-up, its threads' order of phases, and what
// follows them: the step limit, the bond events in pair order and the wall totals in (wall, id)
// order.
#include "engine/force_pass.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numeric>

#include "engine/force_pass_thread.h"

namespace tabletsim {

namespace {

/// From this many pairs on (a bed of ~25 000 pellets and more, whose pairs and particles outgrow
/// the L3), the contact kernel asks for the lines of the pairs a block ahead
/// (ContactKernelInput::prefetchAhead); below it the data stay in the L3 and the requests cost
/// more than they save.
constexpr int kPrefetchMinPairs = 1 << 17;

// The kernels read ξ as doubles 0–2 and δ_max as double 3 of each 4-double history.
static_assert(sizeof(ContactHistory) == 4 * sizeof(double) &&
              offsetof(ContactHistory, tangential) == 0 &&
              offsetof(ContactHistory, maxOverlap) == 3 * sizeof(double));

ForcePlan planOf(const Model& model, const EngineOptions& options, const State& s,
                 bool storageInIdOrder) {
    ForcePlan plan;
    const int threads = omp_get_max_threads();
    const bool team = threads > 1 && s.particles.size() + s.pairs.size() >= options.teamMinWork;
    plan.scatter = storageInIdOrder;
    // A team's scatter needs every thread it asks for (its threads wait for each other's crossing
    // pairs); where the region might get fewer, the pass runs on the calling thread.
    plan.threads = team && (!plan.scatter || regionGetsEveryThread(threads)) ? threads : 1;
    plan.pairKernels = pairKernelsApply(model, options, s);
    plan.motionKernels = options.vectorKernels;
    return plan;
}

/// The pair list and particle arrays the pair kernels read this step.
PairArrays pairArrays(const State& s) {
    const PairList& pl = s.pairs;
    const ParticleStore& p = s.particles;
    return {pl.first.data(),
            pl.second.data(),
            p.position.data(),
            p.velocity.data(),
            p.angularVelocity.data(),
            p.radius.data(),
            p.mass.data(),
            reinterpret_cast<const double*>(pl.history.data()),
            pl.size()};
}

/// The contact kernel's input for this step (its pair list is each block's, set per block).
ContactKernelInput contactBatch(const Model& model, const State& s, double dt) {
    const int m = s.particles.material.front();
    ContactKernelInput in{nullptr, pairArrays(s), model.pairLaw(m, m), model.pairFriction(m, m),
                          dt};
    if (s.pairs.size() >= kPrefetchMinPairs) in.prefetchAhead = kPairBlock;
    return in;
}

/// The bonded kernel's input for this step (its pair list is each block's, set per block).
BondedKernelInput bondedBatch(const Model& model, const State& s, double dt) {
    const int m = s.particles.material.front();
    return {nullptr,
            pairArrays(s),
            s.pairs.bond.data(),
            s.bonds.formDistance.data(),
            s.bonds.relaxedDistance.data(),
            s.bonds.breakForce.data(),
            model.pairLaw(m, m),
            model.bond,
            model.pairFriction(m, m),
            dt};
}

/// The wall kernel's memo of exp(a·δ_max), at least n entries (new ones hold no argument). (Pairs
/// have none: its 16 B per pair would add ~10 % to a large bed's memory, for the few unbonded
/// pairs of a tablet.)
ExpMemo wallExpMemo(ForcePassCache& cache, int n) {
    if (cache.wallExpArgument.size() < static_cast<size_t>(n)) {
        cache.wallExpArgument.resize(n, std::numeric_limits<double>::quiet_NaN());
        cache.wallExpValue.resize(n);
    }
    return {cache.wallExpArgument.data(), cache.wallExpValue.data()};
}

/// The wall kernel's input for this step: every wall with its law against the pellet material,
/// the particle of every wall-list entry (filled by each particle block) and the exp memo.
WallKernelInput wallBatch(const Model& model, const State& s, ForcePassCache& cache, double dt) {
    const ParticleStore& p = s.particles;
    const int m = p.material.front();
    cache.wallLanes.clear();
    for (const Wall& w : s.walls)
        cache.wallLanes.push_back(
            {w.kind == Wall::Kind::kPlane ? 1.0 : 0.0, w.enabled ? 1.0 : 0.0, w.point.x(),
             w.point.y(), w.point.z(), w.normal.x(), w.normal.y(), w.normal.z(), w.radius, w.zMin,
             w.zMax, w.velocity.x(), w.velocity.y(), w.velocity.z(), model.pairLaw(w.material, m),
             model.pairFriction(w.material, m)});
    const WallContactList& wc = s.wallContacts;
    cache.wallEntryParticle.resize(wc.wall.size());
    return {cache.wallEntryParticle.data(),
            wc.wall.data(),
            cache.wallLanes.data(),
            p.position.data(),
            p.velocity.data(),
            p.angularVelocity.data(),
            p.radius.data(),
            reinterpret_cast<const double*>(wc.history.data()),
            dt,
            wallExpMemo(cache, static_cast<int>(wc.wall.size()))};
}

/// Sizes the pass's buffers and per-thread scratch, rebalances a team's splits and cuts the
/// scatter's segments: a team's start at the owner of the pair where the pair split puts each
/// thread's first block (so the split's measured shares carry over).
void prepare(const ForcePassInputs& in, int slots) {
    ForcePassCache& cache = in.cache;
    const ForcePlan& plan = in.plan;
    const int n = in.state.particles.size();
    const PairList& pl = in.state.pairs;
    const int nPairs = pl.size();
    if (plan.scatter) {  // (each thread zeroes its segment's sums)
        cache.pairForce = Matrix3X();
        cache.pairTorqueAxis = Matrix3X();
    } else {
        cache.pairForce.resize(3, nPairs);
        cache.pairTorqueAxis.resize(3, nPairs);
    }
    cache.coordination.resize(n);
    cache.pairTouching.resize(nPairs);
    if (plan.pairKernels) {
        if (cache.wallBlocksPerThread.size() < static_cast<size_t>(slots))
            cache.wallBlocksPerThread.resize(slots);
        if (cache.pairBlocksPerThread.size() < static_cast<size_t>(slots)) {
            cache.pairBlocksPerThread.resize(slots);
            for (ForcePassCache::PairBlock& block : cache.pairBlocksPerThread) {
                block.contactPairs.resize(kPairBlock);
                block.bondedPairs.resize(kPairBlock);
                block.leftOutPairs.resize(kPairBlock);
                block.contact.resize(kPairBlock);
                block.bonded.resize(kPairBlock);
            }
        }
    }
    if (plan.team()) {
        cache.pairSplit.rebalance(in.pairBlocks, plan.threads);
        cache.particleSplit.rebalance(in.particleBlocks, plan.threads);
    }
    std::vector<int>& segment = cache.scatterSegment;
    segment.assign(slots + 1, n);
    segment[0] = 0;
    if (plan.exchangesCrossingPairs()) {
        for (int t = 1; t < slots; ++t) {
            const std::int64_t c = std::min<std::int64_t>(
                static_cast<std::int64_t>(cache.pairSplit.bounds[t]) * kPairBlock, nPairs);
            segment[t] = std::max(segment[t - 1], c < nPairs ? pl.first[c] : n);
        }
        cache.crossingPerThread.resize(slots);
        for (ForcePassCache::CrossingPairs& crossing : cache.crossingPerThread) {
            crossing.listed = 0;
            crossing.done = 0;
        }
    }
    cache.massPerStiffnessPerThread.assign(slots, std::numeric_limits<double>::infinity());
    cache.speedPerThread.assign(slots, 0.0);
    cache.formedPerThread.resize(slots);
    cache.brokenPerThread.resize(slots);
    cache.reformedPerThread.assign(slots, {0});
    cache.wallTouchesPerThread.resize(slots);
    cache.wallTouchScratchPerThread.resize(slots);
    // Cleared here, not by each thread: without a team only thread 0 runs, and a list left from
    // the last team step would be applied again.
    for (int t = 0; t < slots; ++t) {
        cache.formedPerThread[t].value.clear();
        cache.brokenPerThread[t].value.clear();
        cache.wallTouchesPerThread[t].value.clear();
    }
}

/// After the pass: forms and breaks bonds in pair order (the same for any thread count), counts
/// re-formings, logs breaks.
void applyBondEvents(const Model& model, State& s, ForcePassCache& cache) {
    BondStore& bonds = s.bonds;
    PairList& pl = s.pairs;
    const ParticleStore& p = s.particles;
    for (const auto& [reformed] : cache.reformedPerThread) bonds.reformed += reformed;
    using Events = std::vector<ForcePassCache::BondEvent>;
    auto inPairOrder = [&](const std::vector<ThreadSlot<Events>>& perThread) -> const Events& {
        Events& all = cache.bondEvents;
        all.clear();
        for (const auto& [events] : perThread) all.insert(all.end(), events.begin(), events.end());
        std::sort(all.begin(), all.end(),
                  [](const auto& a, const auto& b) { return a.pair < b.pair; });
        return all;
    };
    for (const ForcePassCache::BondEvent& e : inPairOrder(cache.brokenPerThread)) {
        const int b = pl.bond[e.pair];
        const int i = pl.first[e.pair], j = pl.second[e.pair];
        bonds.alive[b] = 0;
        ++bonds.broken;
        bonds.brokenLog.push_back({s.time, bonds.idA[b], bonds.idB[b],
                                   0.5 * (p.position.col(i) + p.position.col(j)),
                                   bonds.breakForce[b]});
        pl.bond[e.pair] = -1;
        // The pair goes on as an unbonded contact carrying no force at its current overlap.
        const double overlap =
            p.radius[i] + p.radius[j] - (p.position.col(j) - p.position.col(i)).norm();
        pl.history[e.pair].maxOverlap =
            overlap > 0.0
                ? maxOverlapForZeroForce(model.pairLaw(p.material[i], p.material[j]), overlap)
                : 0.0;
    }
    for (const ForcePassCache::BondEvent& e : inPairOrder(cache.formedPerThread)) {
        const int i = pl.first[e.pair], j = pl.second[e.pair];
        pl.bond[e.pair] = bonds.add(p.id[i], p.id[j], e.shape, s.time);
        ++bonds.formed;
    }
}

/// Order of the wall totals' sums: by wall, then by particle id (a function object, so that the
/// sort inlines it).
constexpr auto byWallThenId = [](const ForcePassCache::WallTouch& a,
                                 const ForcePassCache::WallTouch& b) {
    return a.wall != b.wall ? a.wall < b.wall : a.id < b.id;
};

/// Wall totals, summed in (wall, id) order so that they depend on neither storage order nor
/// threads. Only the particles touching a wall are listed, each thread's list sorted by the
/// thread, so this merge costs O(wall contacts).
void sumWallTotals(State& s, ForcePassCache& cache) {
    cache.wallTouches.clear();
    for (const auto& [touches] : cache.wallTouchesPerThread) {
        cache.wallTouchesMerged.resize(cache.wallTouches.size() + touches.size());
        std::merge(cache.wallTouches.begin(), cache.wallTouches.end(), touches.begin(),
                   touches.end(), cache.wallTouchesMerged.begin(), byWallThenId);
        cache.wallTouches.swap(cache.wallTouchesMerged);
    }
    for (Wall& wall : s.walls) {
        wall.force.setZero();
        wall.normalForce = 0.0;
        wall.contacts = 0;
    }
    for (const ForcePassCache::WallTouch& touch : cache.wallTouches) {
        Wall& wall = s.walls[touch.wall];
        wall.force += touch.force;
        wall.normalForce += touch.normal;
        ++wall.contacts;
    }
}

/// Orders one thread's wall touches by (wall, id), as byWallThenId sorts them. They arrive in
/// storage order, walls ascending within a particle: a stable counting sort by wall, then each
/// wall's run sorted by id unless it already is (storage stays in id order until a bed is re-sorted
/// along the Z curve). Keys are unique (a particle touches a wall once), so the result is the
/// sorted order whichever way it was reached.
void orderByWallThenId(std::vector<ForcePassCache::WallTouch>& touches,
                       std::vector<ForcePassCache::WallTouch>& scratch, int nWalls) {
    constexpr int kMaxCountedWalls = 16;
    if (nWalls > kMaxCountedWalls) {
        std::sort(touches.begin(), touches.end(), byWallThenId);
        return;
    }
    std::array<int, kMaxCountedWalls + 1> start{};
    for (const ForcePassCache::WallTouch& t : touches) ++start[t.wall + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    scratch.resize(touches.size());
    std::array<int, kMaxCountedWalls + 1> fill = start;
    for (const ForcePassCache::WallTouch& t : touches) scratch[fill[t.wall]++] = t;
    const auto byId = [](const auto& x, const auto& y) { return x.id < y.id; };
    for (int w = 0; w < nWalls; ++w) {
        const auto first = scratch.begin() + start[w], last = scratch.begin() + start[w + 1];
        if (!std::is_sorted(first, last, byId)) std::sort(first, last, byId);
    }
    touches.swap(scratch);
}

}  // namespace

void ForcePassCache::releasePairBuffers() {
    pairForce = Matrix3X();
    pairTorqueAxis = Matrix3X();
    std::vector<std::uint8_t>().swap(pairTouching);
}

bool pairKernelsApply(const Model& model, const EngineOptions& options, const State& s) {
    const ParticleStore& p = s.particles;
    return options.vectorKernels && widestKernelIsa() != KernelIsa::kGeneric &&
           model.unloading == Unloading::kPlastic && p.size() > 0 &&
           std::all_of(p.material.begin(), p.material.end(),
                       [&](std::uint8_t m) { return m == p.material.front(); });
}

ForcePassThread::ForcePassThread(const ForcePassInputs& in, int t, int threads)
    : mIn(in),
      mModel(in.model),
      mState(in.state),
      mP(in.state.particles),
      mPairs(in.state.pairs),
      mCache(in.cache),
      mPlan(in.plan),
      mT(t),
      mThreads(threads),
      mFormed(in.cache.formedPerThread[t].value),
      mWallTouches(in.cache.wallTouchesPerThread[t].value) {}

void ForcePassThread::run() {
    const double pairStart = omp_get_wtime();
    runPairPass();
    if (mPlan.scatter) {
        finishBelow(mCache.scatterSegment[mT + 1], true);
        // (In a team's scatter the pair split times both loops, so it balances the two.)
        if (mPlan.team()) mCache.pairSplit.seconds[mT] = omp_get_wtime() - pairStart;
    } else {
        // The per-particle sums read every thread's pairs, so a team waits for all of them.
        // (Without a team there is no barrier to pass: one here would bind to a caller's
        // enclosing parallel region and wait for its threads.)
        if (mPlan.team()) {
            mCache.pairSplit.seconds[mT] = omp_get_wtime() - pairStart;
#pragma omp barrier
        }
        finishParticleRange();
    }
    mCache.massPerStiffnessPerThread[mT] = mLimit.massPerStiffness;
    mCache.speedPerThread[mT] = mFastest2;
    orderByWallThenId(mWallTouches, mCache.wallTouchScratchPerThread[mT].value,
                      static_cast<int>(mState.walls.size()));
}

void computeForces(const Model& model, const EngineOptions& options, bool storageInIdOrder,
                   double dt, double kick, Histories histories, State& s, ForcePassCache& cache) {
    ForcePlan plan = planOf(model, options, s, storageInIdOrder);
    plan.keepHistories = histories == Histories::kKeep;
    const int n = s.particles.size(), nPairs = s.pairs.size();
    ForcePassInputs in{model,
                       s,
                       cache,
                       plan,
                       dt,
                       kick,
                       (nPairs + kPairBlock - 1) / kPairBlock,
                       (n + kParticleBlock - 1) / kParticleBlock,
                       plan.pairKernels ? contactBatch(model, s, dt) : ContactKernelInput{},
                       plan.pairKernels ? bondedBatch(model, s, dt) : BondedKernelInput{},
                       plan.pairKernels ? wallBatch(model, s, cache, dt) : WallKernelInput{}};
    // Per-thread entries for every thread a team could have, so that a pass on fewer threads
    // clears what a team left.
    const int slots = omp_get_max_threads();
    prepare(in, slots);
    if (plan.team()) {
#pragma omp parallel num_threads(plan.threads)
        ForcePassThread(in, omp_get_thread_num(), omp_get_num_threads()).run();
    } else {
        // (directly: an `omp parallel if (false)` still has libgomp build a one-thread team)
        ForcePassThread(in, 0, 1).run();
    }
    if (plan.exchangesCrossingPairs())
        for (const ForcePassCache::CrossingPairs& crossing : cache.crossingPerThread)
            cache.crossingPairsEvaluated += static_cast<std::int64_t>(crossing.pairs.size());
    const double minMassPerStiffness = *std::min_element(cache.massPerStiffnessPerThread.begin(),
                                                         cache.massPerStiffnessPerThread.end());
    cache.contactStepLimit = std::isfinite(minMassPerStiffness)
                                 ? model.timeStep.stiffnessFactor * std::sqrt(minMassPerStiffness)
                                 : std::numeric_limits<double>::infinity();
    s.maxSpeed =
        std::sqrt(*std::max_element(cache.speedPerThread.begin(), cache.speedPerThread.end()));
    applyBondEvents(model, s, cache);
    sumWallTotals(s, cache);
}

}  // namespace tabletsim
