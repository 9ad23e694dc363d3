// engine/force_pass_pairs.cpp — the pair pass of one thread: its blocks of pairs through the
// vector kernels (or the scalar contacts), each result added into its two particles (the scatter)
// or stored per pair, bond events recorded; and a team's crossing pairs, evaluated by the
// partner's thread and handed to the owner's.
#include <algorithm>
#include <limits>

#include "engine/force_pass_thread.h"

namespace tabletsim {

namespace {

using PairBlock = ForcePassCache::PairBlock;

/// Asks for the histories of the next block's pairs [c1, c1 + (c1 − c0)) to be brought into the
/// cache while this block runs: the kernels gather the touching pairs' histories, about every
/// other pair's, and the processor's own prefetcher does not follow gathers. Not for a list whose
/// histories fit the L2 (1 MB).
void prefetchNextHistories(const PairList& pl, int c0, int c1) {
    constexpr int kMinPairs = (1 << 20) / sizeof(ContactHistory);
    if (pl.size() < kMinPairs) return;
    const char* history = reinterpret_cast<const char*>(pl.history.data());
    const int end = std::min(pl.size(), c1 + (c1 - c0));
    constexpr int kPairsPerLine = 64 / sizeof(ContactHistory);
    for (int c = c1; c < end; c += kPairsPerLine)
        __builtin_prefetch(history + sizeof(ContactHistory) * static_cast<std::size_t>(c));
}

/// Puts the pairs pairAt(0 … count − 1) into the block's batches of unbonded and bonded pairs,
/// in order, leaving out those for which leftOut(c) holds, and runs the kernels on them (a kernel
/// with no pairs reports no step limit).
template <class PairAt, class LeftOut>
void batchAndEvaluate(const PairList& pl, const ContactKernelInput& contact,
                      const BondedKernelInput& bonded, int count, PairAt pairAt, LeftOut leftOut,
                      PairBlock& block) {
    int nContact = 0, nBonded = 0, nLeftOut = 0;
    for (int q = 0; q < count; ++q) {
        const int c = pairAt(q);
        if (leftOut(c)) {
            block.leftOutPairs[nLeftOut++] = c;
            continue;
        }
        if (pl.bond[c] < 0)
            block.contactPairs[nContact++] = c;
        else
            block.bondedPairs[nBonded++] = c;
    }
    block.contactCount = nContact;
    block.bondedCount = nBonded;
    block.leftOutCount = nLeftOut;
    const KernelTable& kernel = kernels();
    block.touchingCount = 0;
    block.contact.minMassPerStiffness = std::numeric_limits<double>::infinity();
    if (nContact > 0) {
        ContactKernelInput in = contact;
        in.pair = block.contactPairs.data();
        block.touchingCount = kernel.contactPairs(in, block.contact, nContact);
    }
    block.bonded.minMassPerStiffness = std::numeric_limits<double>::infinity();
    if (nBonded > 0) {
        BondedKernelInput in = bonded;
        in.pair = block.bondedPairs.data();
        kernel.bondedPairs(in, block.bonded, 0, nBonded);
    }
}

/// The histories of a block of unbonded pairs as the scatter leaves them: a fresh history and the
/// touching flag for every pair, then ξ and δ_max from the kernel for the touching ones. Neither
/// loop branches on whether a pair touches (close to a coin toss in a dense bed: a select between
/// the two results compiled to a branch, which mispredicted).
void storeUnbondedHistories(const PairBlock& block, PairList& pl, ForcePassCache& cache) {
    const ContactKernelOutput& o = block.contact;
    double* __restrict history = reinterpret_cast<double*>(pl.history.data());
    std::uint8_t* __restrict touchingOut = cache.pairTouching.data();
    const int* __restrict pairs = block.contactPairs.data();
    const double* __restrict touching = o.touching.data();
    for (int e = 0; e < block.contactCount; ++e) {
        const int c = pairs[e];
        history[4 * c] = history[4 * c + 1] = history[4 * c + 2] = history[4 * c + 3] = 0.0;
        touchingOut[c] = static_cast<std::uint8_t>(touching[e] != 0.0);
    }
    const int* __restrict touchingPair = o.touchingPair.data();
    const double* __restrict xi0 = o.xi0.data();
    const double* __restrict xi1 = o.xi1.data();
    const double* __restrict xi2 = o.xi2.data();
    const double* __restrict maxOverlap = o.maxOverlap.data();
    for (int k = 0; k < block.touchingCount; ++k) {
        const int c = touchingPair[k];
        history[4 * c] = xi0[k];
        history[4 * c + 1] = xi1[k];
        history[4 * c + 2] = xi2[k];
        history[4 * c + 3] = maxOverlap[k];
    }
}

/// The block's unbonded pairs' results stored as the per-pair buffers hold them: the histories as
/// storeUnbondedHistories leaves them, every pair's force and n × F_t zeroed, then the touching
/// pairs' written (no loop branches on whether a pair touches).
void storeUnbondedResults(const PairBlock& block, PairList& pl, ForcePassCache& cache) {
    storeUnbondedHistories(block, pl, cache);
    const ContactKernelOutput& o = block.contact;
    double* __restrict force = cache.pairForce.data();
    double* __restrict axis = cache.pairTorqueAxis.data();
    const int* __restrict pairs = block.contactPairs.data();
    for (int e = 0; e < block.contactCount; ++e) {
        const int c = pairs[e];
        force[3 * c] = force[3 * c + 1] = force[3 * c + 2] = 0.0;
        axis[3 * c] = axis[3 * c + 1] = axis[3 * c + 2] = 0.0;
    }
    const int* __restrict touchingPair = o.touchingPair.data();
    for (int k = 0; k < block.touchingCount; ++k) {
        const int c = touchingPair[k];
        force[3 * c] = o.fx[k];
        force[3 * c + 1] = o.fy[k];
        force[3 * c + 2] = o.fz[k];
        axis[3 * c] = o.ax[k];
        axis[3 * c + 1] = o.ay[k];
        axis[3 * c + 2] = o.az[k];
    }
}

/// The bonds the block's touching unbonded pairs form (docs/model.md §4: f(δ) above F_mb), in
/// pair order, shaped at the current distance; none where the model forms none.
void formBondsOfBlock(const Model& model, const ParticleStore& p, const PairList& pl,
                      const PairBlock& block, std::vector<ForcePassCache::BondEvent>& formed) {
    if (!model.bondsForm) return;
    const ContactKernelOutput& o = block.contact;
    for (int k = 0; k < block.touchingCount; ++k) {
        if (!bondForms(model.bond, o.loadingForce[k])) continue;
        const int c = o.touchingPair[k];
        formed.push_back(
            {c, shapeBond(model.bond, p.radius[pl.first[c]], p.radius[pl.second[c]], o.dist[k])});
    }
}

/// The bonded kernel's entry e as bondedPairForce returns it but for the step limit, which the
/// kernel takes over all its entries; takes over its ξ and the bond's applied force.
[[gnu::always_inline]] inline ContactResult bondedKernelResult(const BondedKernelOutput& o, int e,
                                                               BondStore& bonds, int b,
                                                               ContactHistory& h) {
    ContactResult out;
    out.bondBroke = o.broke[e] != 0.0;
    out.bondReforms = o.reforms[e] != 0.0;
    h.tangential = Vec3(o.xi0[e], o.xi1[e], o.xi2[e]);
    bonds.force[b] = o.applied[e];
    out.force = Vec3(o.fx[e], o.fy[e], o.fz[e]);
    out.torqueAxis = Vec3(o.ax[e], o.ay[e], o.az[e]);
    out.normalForce = o.applied[e];
    return out;
}

/// The contact kernel's touching pair k as pairContact returns it but for the step limit, which
/// the kernel takes over its touching pairs; takes over its ξ and δ_max.
[[gnu::always_inline]] inline ContactResult contactKernelResult(const ContactKernelOutput& o, int k,
                                                                ContactHistory& h) {
    ContactResult out;
    h.tangential = Vec3(o.xi0[k], o.xi1[k], o.xi2[k]);
    h.maxOverlap = o.maxOverlap[k];
    out.force = Vec3(o.fx[k], o.fy[k], o.fz[k]);
    out.torqueAxis = Vec3(o.ax[k], o.ay[k], o.az[k]);
    out.loadingForce = o.loadingForce[k];
    return out;
}

}  // namespace

void ForcePassThread::runPairPass() {
    const std::vector<int>& segment = mCache.scatterSegment;
    if (mPlan.scatter) {
        // The rows of this thread's segment, whose sums it zeroes first.
        const int m0 = segment[mT], m1 = segment[mT + 1];
        mPairBegin = mPairs.rowStart[m0];
        mPairEnd = mPairs.rowStart[m1];
        mCrossingFrom = m1;
        mFinishedUpTo = m0;
        mP.force.middleCols(m0, m1 - m0).setZero();
        mP.torque.middleCols(m0, m1 - m0).setZero();
        std::fill(mCache.coordination.begin() + m0, mCache.coordination.begin() + m1, 0);
    } else {
        // Its range of the pair split's blocks.
        const BlockRange range = rangeOfThisThread(mCache.pairSplit, mIn.pairBlocks, mT, mThreads);
        mPairBegin = range.begin * kPairBlock;
        mPairEnd = std::min(mPairs.size(), range.end * kPairBlock);
        mCrossingFrom = mP.size();
    }
    mFirstCrossing = mPlan.exchangesCrossingPairs() && mT + 1 < mThreads ? -1 : mPairEnd;
    if (mPlan.exchangesCrossingPairs()) evaluateCrossingPairs();
    for (int c0 = mPairBegin; c0 < mPairEnd; c0 += kPairBlock) {
        const int c1 = std::min(mPairEnd, c0 + kPairBlock);
        if (blockMayCross(c1))
            pairBlock<true>(c0, c1);
        else
            pairBlock<false>(c0, c1);
    }
}

bool ForcePassThread::blockMayCross(int c1) {
    // Blocks that end before this thread's first crossing pair take the lean code; those that
    // reach it, or come before the later threads have listed their crossing pairs, the crossing
    // code.
    if (mFirstCrossing < 0) mFirstCrossing = firstCrossingPairIfListed();
    return mFirstCrossing < 0 || c1 > mFirstCrossing;
}

/// One block of this thread's pairs, [c0, c1), compiled apart for a block that may hold crossing
/// pairs to take (kCrossing), to keep the other blocks' code as lean as one thread's. With the
/// kernels the block's pairs are first evaluated in vector lanes, and the loop takes each result in
/// pair order where it would have called the scalar contact.
template <bool kCrossing>
void ForcePassThread::pairBlock(int c0, int c1) {
    const KeptHistories kept(mPlan.keepHistories, mPairs.history, c1 - c0, [&](int q) {
        return kCrossing && mPairs.second[c0 + q] >= mCrossingFrom ? -1 : c0 + q;
    });
    RowSums row;  // the scatter's sums for the row's particle
    PairBlock* block = nullptr;
    if (mPlan.pairKernels) {
        block = &mCache.pairBlocksPerThread[mT];
        prefetchNextHistories(mPairs, c0, c1);
        const auto inRange = [c0](int q) { return c0 + q; };
        if constexpr (kCrossing)
            batchAndEvaluate(
                mPairs, mIn.contact, mIn.bonded, c1 - c0, inRange,
                [&](int c) { return mPairs.second[c] >= mCrossingFrom; }, *block);
        else
            batchAndEvaluate(
                mPairs, mIn.contact, mIn.bonded, c1 - c0, inRange, [](int) { return false; },
                *block);
        mLimit.addMinimum(block->contact.minMassPerStiffness);
        mLimit.addMinimum(block->bonded.minMassPerStiffness);
    }
    if (block && mPlan.scatter && block->bondedCount == 0) {
        scatterUnbondedBlock<kCrossing>(*block, c1, row);
    } else {
        // With the per-pair buffers the block's unbonded results are stored in passes of their
        // own, and the pair-by-pair loop takes the bonded pairs alone.
        const bool bondedOnly = block && !mPlan.scatter;
        if (bondedOnly) {
            storeUnbondedResults(*block, mPairs, mCache);
            formBondsOfBlock(mModel, mP, mPairs, *block, mFormed);
        }
        pairByPair<kCrossing>(block, bondedOnly, c0, c1, row);
    }
    finishBeforePair(c1);
}

/// A block without bonded pairs, with the scatter: its histories stored without a branch
/// (storeUnbondedHistories), then the touching pairs' results alone, in pair order, with the
/// block's crossing pairs merged in where they fall. (Whether a listed pair touches is close to a
/// coin toss in a dense bed; a loop over every pair mispredicts it.)
template <bool kCrossing>
[[gnu::always_inline]] inline void ForcePassThread::scatterUnbondedBlock(const PairBlock& block,
                                                                         int c1, RowSums& row) {
    ParticleStore& p = mP;
    const PairList& pl = mPairs;
    std::vector<int>& coordination = mCache.coordination;
    storeUnbondedHistories(block, mPairs, mCache);
    formBondsOfBlock(mModel, p, pl, block, mFormed);
    const ContactKernelOutput& o = block.contact;
    int nextCrossing = 0;  // the block's next crossing pair (leftOutPairs)
    const auto addCrossingPairsBefore = [&](int cLimit) {
        while (nextCrossing < block.leftOutCount && block.leftOutPairs[nextCrossing] < cLimit)
            addCrossingPair(block.leftOutPairs[nextCrossing++], row);
    };
    for (int k = 0; k < block.touchingCount; ++k) {
        const int c = o.touchingPair[k];
        if constexpr (kCrossing) addCrossingPairsBefore(c);
        const int i = pl.first[c], j = pl.second[c];
        if (row.owner != i) row.moveTo(i, p, coordination);
        const Vec3 force(o.fx[k], o.fy[k], o.fz[k]);
        const Vec3 torqueAxis(o.ax[k], o.ay[k], o.az[k]);
        row.add(force, torqueAxis);
        addToPartner(p, coordination, j, force, torqueAxis);
    }
    if constexpr (kCrossing) addCrossingPairsBefore(c1);
    row.moveTo(-1, p, coordination);
}

/// The block's pairs one by one (bondedOnly: its bonded pairs alone), each result taken from its
/// kernel batch (block) or evaluated by the scalar contacts, then added into its particles (the
/// scatter) or stored in the per-pair buffers; crossing pairs merged in where they fall.
template <bool kCrossing>
[[gnu::always_inline]] inline void ForcePassThread::pairByPair(const PairBlock* block,
                                                               bool bondedOnly, int c0, int c1,
                                                               RowSums& row) {
    ParticleStore& p = mP;
    const PairList& pl = mPairs;
    std::vector<int>& coordination = mCache.coordination;
    const bool scatter = mPlan.scatter;
    // The pair's entry in the block's batch, and the next touching unbonded pair's result.
    int nextContact = 0, nextBonded = 0, nextTouching = 0;
    const int count = bondedOnly ? block->bondedCount : c1 - c0;
    for (int q = 0; q < count; ++q) {
        const int c = bondedOnly ? block->bondedPairs[q] : c0 + q;
        const int i = pl.first[c], j = pl.second[c];
        // A crossing pair: evaluated by j's thread, which added it to j's sums.
        if (kCrossing && j >= mCrossingFrom) {
            addCrossingPair(c, row);
            continue;
        }
        const int bond = pl.bond[c];
        const int e = bondedOnly ? q : bond < 0 ? nextContact++ : nextBonded++;
        ContactResult r;
        if (!evaluatePair(c, i, j, bond, block, e, nextTouching, r)) {
            if (!scatter) {  // (a sum that adds ±0 is unchanged: the scatter skips them)
                mCache.pairForce.col(c).setZero();
                mCache.pairTorqueAxis.col(c).setZero();
            }
            continue;
        }
        if (scatter) {
            if (row.owner != i) row.moveTo(i, p, coordination);
            row.add(r.force, r.torqueAxis);
            addToPartner(p, coordination, j, r.force, r.torqueAxis);
        } else {
            mCache.pairForce.col(c) = r.force;
            mCache.pairTorqueAxis.col(c) = r.torqueAxis;
        }
        mLimit.add(r.effectiveMass, r.stiffness);
    }
    if (scatter) row.moveTo(-1, p, coordination);
}

/// Pair c (particles i < j, `bond` or −1) and its result r: entry e of its block's kernel batch
/// (block null: the scalar contacts), nextTouching counting the batch's touching unbonded pairs
/// taken so far. Advances the pair's history and records its bond events as this thread's.
/// Returns whether the pair touches (a bonded pair acts at any distance).
[[gnu::always_inline]] inline bool ForcePassThread::evaluatePair(int c, int i, int j, int bond,
                                                                 const PairBlock* block, int e,
                                                                 int& nextTouching,
                                                                 ContactResult& r) {
    const ParticleStore& p = mP;
    ContactHistory& h = mPairs.history[c];
    double dist = 0.0;
    bool touching = true;
    if (block && bond < 0) {
        touching = block->contact.touching[e] != 0.0;
        if (touching) {
            const int k = nextTouching++;
            r = contactKernelResult(block->contact, k, h);
            dist = block->contact.dist[k];
        }
    } else if (block && block->bonded.dist[e] != 0.0) {
        // (coincident centres, no normal, take the scalar path, which skips the pair)
        r = bondedKernelResult(block->bonded, e, mState.bonds, bond, h);
        dist = block->bonded.dist[e];
    } else {
        const Vec3 d = p.position.col(j) - p.position.col(i);
        const double sumR = p.radius[i] + p.radius[j];
        const double dist2 = d.squaredNorm();
        touching = !((bond < 0 && dist2 >= sumR * sumR) || dist2 == 0.0);
        if (touching) {
            dist = std::sqrt(dist2);
            if (bond >= 0) {
                r = bondedPairForce(mModel, p, i, j, mState.bonds.shape(bond), d, dist, mIn.dt, h);
                mState.bonds.force[bond] = r.normalForce;
            } else {
                r = pairContact(mModel, p, i, j, d, dist, mIn.dt, h);
            }
        }
    }
    if (!touching) {
        h = ContactHistory{};
        mCache.pairTouching[c] = 0;
        return false;
    }
    if (bond < 0) {
        if (mModel.bondsForm && bondForms(mModel.bond, r.loadingForce))
            mFormed.push_back({c, shapeBond(mModel.bond, p.radius[i], p.radius[j], dist)});
    } else if (r.bondBroke) {
        mCache.brokenPerThread[mT].value.push_back({c, {}});
    } else if (r.bondReforms) {
        // Eq. 4: pressed further, the bond re-forms at the current distance.
        mState.bonds.setShape(bond, shapeBond(mModel.bond, p.radius[i], p.radius[j], dist));
        ++mState.bonds.reformCount[bond];
        ++mCache.reformedPerThread[mT].value;
    }
    mCache.pairTouching[c] = 1;
    return true;
}

// A team's scatter: the crossing pairs. A pair whose partner lies in a later segment is evaluated
// by the partner's thread, which takes all the crossing pairs into its segment, in pair order,
// before its own rows, adds each to its partner's sums (they come first in the partner's order:
// their owners' ids are lower than its segment's), and publishes the results block by block; the
// owner's thread adds each to its row where the row reaches it. Every particle's sums are then one
// thread's, to the bit.

void ForcePassThread::evaluateCrossingPairs() {
    listCrossingPairs();
    const int count = static_cast<int>(mCache.crossingPerThread[mT].pairs.size());
    for (int q0 = 0; q0 < count; q0 += kPairBlock)
        evaluateCrossingBlock(q0, std::min(count, q0 + kPairBlock));
}

void ForcePassThread::listCrossingPairs() {
    const std::vector<int>& segment = mCache.scatterSegment;
    const PairList& pl = mPairs;
    ForcePassCache::CrossingPairs& mine = mCache.crossingPerThread[mT];
    mine.pairs.clear();
    mine.firstOfSegment.assign(mT + 1, 0);
    mine.taken.assign(mCache.crossingPerThread.size(), 0);
    for (int u = 0; u < mT; ++u) {
        mine.firstOfSegment[u] = static_cast<int>(mine.pairs.size());
        // A row lists its partners by id, which here is storage order: it has pairs into this
        // segment only where its last partner reaches it, one after another.
        for (int i = segment[u]; i < segment[u + 1]; ++i) {
            const int rowEnd = pl.rowStart[i + 1];
            if (rowEnd == pl.rowStart[i] || pl.second[rowEnd - 1] < segment[mT]) continue;
            int c = pl.rowStart[i];
            while (pl.second[c] < segment[mT]) ++c;
            for (; c < rowEnd && pl.second[c] < mCrossingFrom; ++c) mine.pairs.push_back(c);
        }
    }
    mine.firstOfSegment[mT] = static_cast<int>(mine.pairs.size());
    mine.results.resize(mine.pairs.size());
    publish(mine.listed, 1);
}

/// The crossing pairs [q0, q1) of this thread's list: through the kernels, added to their
/// partners' sums, their results published for the owners' threads.
void ForcePassThread::evaluateCrossingBlock(int q0, int q1) {
    ForcePassCache::CrossingPairs& mine = mCache.crossingPerThread[mT];
    const PairList& pl = mPairs;
    const int* crossing = mine.pairs.data() + q0;
    const KeptHistories kept(mPlan.keepHistories, mPairs.history, q1 - q0,
                             [crossing](int q) { return crossing[q]; });
    PairBlock* block = nullptr;
    if (mPlan.pairKernels) {
        block = &mCache.pairBlocksPerThread[mT];
        const int* pairs = mine.pairs.data() + q0;
        batchAndEvaluate(
            pl, mIn.contact, mIn.bonded, q1 - q0, [pairs](int q) { return pairs[q]; },
            [](int) { return false; }, *block);
        mLimit.addMinimum(block->contact.minMassPerStiffness);
        mLimit.addMinimum(block->bonded.minMassPerStiffness);
    }
    // A block without bonded pairs, as the pair loop takes its own such blocks: the histories
    // stored without a branch, then the touching pairs' results alone.
    if (block && block->bondedCount == 0) {
        storeUnbondedHistories(*block, mPairs, mCache);
        formBondsOfBlock(mModel, mP, pl, *block, mFormed);
        const ContactKernelOutput& o = block->contact;
        for (int q = q0; q < q1; ++q) mine.results[q].touching = false;
        int q = q0;
        for (int k = 0; k < block->touchingCount; ++k) {
            const int c = o.touchingPair[k];
            while (mine.pairs[q] != c) ++q;
            CrossingResult& x = mine.results[q];
            x.touching = true;
            x.force = Vec3(o.fx[k], o.fy[k], o.fz[k]);
            x.torqueAxis = Vec3(o.ax[k], o.ay[k], o.az[k]);
            addToPartner(mP, mCache.coordination, pl.second[c], x.force, x.torqueAxis);
        }
        publish(mine.done, q1);
        return;
    }
    int nextContact = 0, nextBonded = 0, nextTouching = 0;
    for (int q = q0; q < q1; ++q) {
        const int c = mine.pairs[q];
        const int i = pl.first[c], j = pl.second[c];
        const int bond = pl.bond[c];
        const int e = bond < 0 ? nextContact++ : nextBonded++;
        ContactResult r;
        CrossingResult& x = mine.results[q];
        x.touching = evaluatePair(c, i, j, bond, block, e, nextTouching, r);
        x.force = r.force;
        x.torqueAxis = r.torqueAxis;
        if (!x.touching) continue;
        mLimit.add(r.effectiveMass, r.stiffness);
        addToPartner(mP, mCache.coordination, j, r.force, r.torqueAxis);
    }
    publish(mine.done, q1);
}

/// As the owner: the result of this thread's next crossing pair into particle j's segment, once
/// j's thread has published it.
[[gnu::always_inline]] inline const ForcePassCache::CrossingResult&
ForcePassThread::takeCrossingResult(int j) {
    const std::vector<int>& segment = mCache.scatterSegment;
    int v = mT + 1;  // j's thread
    while (j >= segment[v + 1]) ++v;
    ForcePassCache::CrossingPairs& theirs = mCache.crossingPerThread[v];
    waitUntilAbove(theirs.listed, 0);
    const int k = theirs.firstOfSegment[mT] + mCache.crossingPerThread[mT].taken[v]++;
    waitUntilAbove(theirs.done, k);
    return theirs.results[k];
}

/// A crossing pair c of this thread's rows: its partner's thread evaluated it and added it to the
/// partner's sums; its result goes into the row's.
[[gnu::always_inline]] inline void ForcePassThread::addCrossingPair(int c, RowSums& row) {
    const CrossingResult& x = takeCrossingResult(mPairs.second[c]);
    if (!x.touching) return;
    if (row.owner != mPairs.first[c]) row.moveTo(mPairs.first[c], mP, mCache.coordination);
    row.add(x.force, x.torqueAxis);
}

/// This thread's first pair whose partner lies in a later segment, from what the later segments'
/// threads listed (their pairs from segment t begin at firstOfSegment[t], in pair order);
/// mPairEnd if there is none, −1 while a later thread has not listed yet.
int ForcePassThread::firstCrossingPairIfListed() const {
    int first = mPairEnd;
    for (size_t v = mT + 1; v < mCache.crossingPerThread.size(); ++v) {
        ForcePassCache::CrossingPairs& theirs = mCache.crossingPerThread[v];
        if (published(theirs.listed) == 0) return -1;
        const int k = theirs.firstOfSegment[mT];
        if (k < theirs.firstOfSegment[mT + 1]) first = std::min(first, theirs.pairs[k]);
    }
    return first;
}

}  // namespace tabletsim
