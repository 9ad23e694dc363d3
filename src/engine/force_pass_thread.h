// engine/force_pass_thread.h — one thread's share of a force pass (internal to force_pass*.cpp):
// the plan every thread follows, the step's kernel inputs, and the phases a thread runs — its
// pair blocks, a team's crossing pairs, the finishing of its particles.
#pragma once

#include <limits>

#include "engine/contact.h"
#include "engine/force_pass.h"
#include "model/time_step.h"

namespace tabletsim {

/// Pairs per block of the pair loop: each block's unbonded and bonded pairs go through the vector
/// kernels together, their results stay in the cache until the loop takes them.
inline constexpr int kPairBlock = 512;

/// Particles per block of the per-particle loop (their wall contacts go through the wall kernel
/// together) and of the drift.
inline constexpr int kParticleBlock = 512;

/// How a step's force pass runs, decided once before it starts.
struct ForcePlan {
    int threads = 1;  ///< 1: the calling thread alone; more: a team of this many
    /// Storage in id order: each pair adds its force into both particles as it is evaluated (the
    /// scatter), in the order a particle's sum takes them, and each particle is finished right
    /// behind the pair loop; otherwise the pairs' results go into per-pair buffers, which a
    /// separate loop sums per particle in that order.
    bool scatter = false;
    bool pairKernels = false;    ///< the vector kernels evaluate the contacts (pairKernelsApply)
    bool motionKernels = false;  ///< the half-kick through its vector kernel
    /// The contact histories keep their bits (Histories::kKeep): each block's are copied before
    /// it is evaluated and put back once its results are taken, so the pass evaluates the forces
    /// any pass would, holding one block's copy at a time.
    bool keepHistories = false;
    bool team() const { return threads > 1; }
    /// A team's scatter: a pair whose partner lies in a later thread's segment is evaluated by
    /// that thread and handed over (the crossing pairs).
    bool exchangesCrossingPairs() const { return team() && scatter; }
};

/// What every thread of a pass reads: the plan, the state, the step's constants and kernel
/// inputs.
struct ForcePassInputs {
    const Model& model;
    State& state;
    ForcePassCache& cache;
    ForcePlan plan;
    double dt, kick;  ///< [s]
    int pairBlocks, particleBlocks;
    ContactKernelInput contact;
    BondedKernelInput bonded;
    WallKernelInput walls;
};

/// The scatter's sums for the particle whose row the pair loop is in (its force, its sum of
/// n × F_t, its contacts), kept out of memory while the row lasts: a row's pairs come one after
/// another and no pair of the row adds to its own first particle through the partner side, so
/// these are the sums the loop would have stored, added in the same order (each pair adding into
/// the stored column would wait on the previous pair's store).
struct RowSums {
    int owner = -1;
    Vec3 force = Vec3::Zero(), torqueAxis = Vec3::Zero();
    int contacts = 0;
    /// Stores the sums of the present row's particle, and loads particle i's (none for i < 0).
    [[gnu::always_inline]] void moveTo(int i, ParticleStore& p, std::vector<int>& coordination) {
        if (owner >= 0) {
            p.force.col(owner) = force;
            p.torque.col(owner) = torqueAxis;
            coordination[owner] = contacts;
        }
        owner = i;
        if (i < 0) return;
        force = p.force.col(i);
        torqueAxis = p.torque.col(i);
        contacts = coordination[i];
    }
    /// One touching pair of the row: its force and n × F_t on the row's particle.
    [[gnu::always_inline]] void add(const Vec3& pairForce, const Vec3& pairTorqueAxis) {
        force += pairForce;
        torqueAxis += pairTorqueAxis;
        ++contacts;
    }
};

/// A touching pair's result on its partner j (the scatter, in j's sum order): −F, +n × F_t and
/// one contact more.
[[gnu::always_inline]] inline void addToPartner(ParticleStore& p, std::vector<int>& coordination,
                                                int j, const Vec3& force, const Vec3& torqueAxis) {
    p.force.col(j) -= force;
    p.torque.col(j) += torqueAxis;
    ++coordination[j];
}

/// While it lives, where `keep`, a copy of the histories of entries at(0 … count − 1) (those
/// with at(q) < 0 left out: a team's crossing pairs, which another thread keeps), put back when it
/// goes: one block of a pass that keeps the histories.
class KeptHistories {
  public:
    template <class At>
    KeptHistories(bool keep, std::vector<ContactHistory>& histories, int count, At at)
        : mHistories(keep ? &histories : nullptr) {
        if (!mHistories) return;
        for (int q = 0; q < count; ++q) {
            const int k = at(q);
            if (k < 0) continue;
            mIndex.push_back(k);
            mCopy.push_back(histories[k]);
        }
    }
    ~KeptHistories() {
        if (!mHistories) return;
        for (size_t q = 0; q < mIndex.size(); ++q) (*mHistories)[mIndex[q]] = mCopy[q];
    }
    KeptHistories(const KeptHistories&) = delete;
    KeptHistories& operator=(const KeptHistories&) = delete;

  private:
    std::vector<ContactHistory>* mHistories;
    std::vector<ContactHistory> mCopy;
    std::vector<int> mIndex;
};

/// Thread t's share of a pass. run() does it all: its crossing pairs (a team's scatter), its pair
/// blocks, its particles' finishing, and its contributions to the pass's minimum and maximum.
class ForcePassThread {
  public:
    ForcePassThread(const ForcePassInputs& in, int t, int threads);
    void run();

  private:
    using PairBlock = ForcePassCache::PairBlock;
    using CrossingResult = ForcePassCache::CrossingResult;

    // The pair pass (force_pass_pairs.cpp). The functions called per pair, and those holding a
    // row's sums (RowSums) while its pairs come, are inlined into the block's loop: the sums stay
    // in registers, and a pair costs no call.
    void runPairPass();
    template <bool kCrossing>
    void pairBlock(int c0, int c1);
    template <bool kCrossing>
    inline void scatterUnbondedBlock(const PairBlock& block, int c1, RowSums& row);
    template <bool kCrossing>
    inline void pairByPair(const PairBlock* block, bool bondedOnly, int c0, int c1, RowSums& row);
    inline bool evaluatePair(int c, int i, int j, int bond, const PairBlock* block, int e,
                             int& nextTouching, ContactResult& r);
    bool blockMayCross(int c1);
    // A team's crossing pairs (force_pass_crossing.cpp).
    void evaluateCrossingBlock(int q0, int q1);
    void evaluateCrossingPairs();
    void listCrossingPairs();
    inline const CrossingResult& takeCrossingResult(int j);
    inline void addCrossingPair(int c, RowSums& row);
    int firstCrossingPairIfListed() const;
    // The particles' finishing (force_pass_particles.cpp).
    void finishParticles(int i0, int i1);
    void finishBelow(int ready, bool all);
    void finishBeforePair(int c1);
    void finishParticleRange();

    const ForcePassInputs& mIn;
    const Model& mModel;
    State& mState;
    ParticleStore& mP;
    PairList& mPairs;
    ForcePassCache& mCache;
    const ForcePlan& mPlan;
    const int mT;                      ///< this thread
    const int mThreads;                ///< the team's size (1 without a team)
    int mPairBegin = 0, mPairEnd = 0;  ///< this thread's pairs [mPairBegin, mPairEnd)
    /// Scatter: pairs whose partner's index is this or above are crossing pairs (the segment's
    /// end).
    int mCrossingFrom = 0;
    int mFirstCrossing = 0;  ///< this thread's first crossing pair (mPairEnd: none; −1: unknown)
    int mFinishedUpTo = 0;   ///< scatter: the particles below this are finished
    StepLimitMinimum mLimit;
    double mFastest2 = 0.0;  ///< max |v|² after this thread's kicks [m²/s²]
    std::vector<ForcePassCache::BondEvent>& mFormed;
    std::vector<ForcePassCache::WallTouch>& mWallTouches;
};

}  // namespace tabletsim
