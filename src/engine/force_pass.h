// engine/force_pass.h — one evaluation of every force and torque, particle and wall, and the half
// kick that follows it: the pair pass, a team's crossing pairs, the particles' finishing (walls,
// gravity, kick), the wall totals and the bond events, in a plan chosen once per step.
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "engine/kernels/kernels.h"
#include "engine/options.h"
#include "engine/team.h"
#include "model/model.h"
#include "state/state.h"

namespace tabletsim {

/// What the force pass keeps between steps: its outputs besides the State's (coordination, the
/// step limit), its per-thread scratch and the team's splits. Never needed to continue a run.
struct ForcePassCache {
    /// Per-pair results, only where storage is out of id order (elsewhere the pair pass adds each
    /// pair into its particles as it goes, and these stay empty).
    Matrix3X pairForce;       ///< (3 x pairs) force on `first` [N]
    Matrix3X pairTorqueAxis;  ///< (3 x pairs) n × F_t; torque on a side = R·(n × F_t) [N]
    std::vector<std::uint8_t> pairTouching;  ///< 1 where the pair is in contact
    std::vector<int> coordination;           ///< particle–particle contacts per particle
    double contactStepLimit = 0.0;  ///< C_c·min √(m_eff/k_eff) over this pass's contacts [s]

    /// One thread's block of pairs for the vector kernels: its unbonded and its bonded pairs, in
    /// pair order, those left out of both (a team's crossing pairs), and the kernels' results.
    struct PairBlock {
        std::vector<int> contactPairs, bondedPairs, leftOutPairs;
        int contactCount = 0, bondedCount = 0, leftOutCount = 0;
        int touchingCount = 0;  ///< of the unbonded entries, those touching
        ContactKernelOutput contact;
        BondedKernelOutput bonded;
    };
    std::vector<PairBlock> pairBlocksPerThread;

    /// A team's exchange of crossing pairs (docs/engine.md): thread t takes the rows of particles
    /// [scatterSegment[t], scatterSegment[t + 1]); a pair whose partner lies in a later segment
    /// is evaluated by the partner's thread, before its own rows, and its result handed to the
    /// owner's thread.
    std::vector<int> scatterSegment;
    struct CrossingResult {
        Vec3 force;       ///< on `first` [N]
        Vec3 torqueAxis;  ///< n × F_t [N]
        bool touching;
    };
    /// One thread's crossing pairs: those into its segment, in pair order, and their results.
    struct alignas(64) CrossingPairs {
        int listed = 0;  ///< 1 once `pairs` and `firstOfSegment` are this step's (published)
        int done = 0;    ///< results written so far (published)
        std::vector<int> pairs;
        std::vector<CrossingResult> results;
        std::vector<int> firstOfSegment;  ///< where each earlier segment's pairs begin in `pairs`
        std::vector<int> taken;  ///< as the owner: results taken so far from each later thread
    };
    std::vector<CrossingPairs> crossingPerThread;
    std::int64_t crossingPairsEvaluated = 0;  ///< by teams so far (pair-steps)

    /// How a team splits the pair blocks and the particle blocks.
    BlockSplit pairSplit, particleSplit;

    /// The wall kernel's input: each wall with its law, the particle of each wall-list entry, each
    /// thread's results for its block of particles, and its memo of exp(a·δ_max) by entry.
    std::vector<WallLaneParams> wallLanes;
    std::vector<int> wallEntryParticle;
    std::vector<WallKernelOutput> wallBlocksPerThread;
    std::vector<double> wallExpArgument, wallExpValue;

    /// One particle touching one wall in this pass.
    struct WallTouch {
        ParticleId id;
        int wall;
        Vec3 force;     ///< on the wall [N]
        double normal;  ///< normal force magnitude [N]
    };
    std::vector<ThreadSlot<std::vector<WallTouch>>> wallTouchesPerThread;  ///< found by each thread
    std::vector<ThreadSlot<std::vector<WallTouch>>> wallTouchScratchPerThread;  ///< their sorting
    std::vector<WallTouch> wallTouches;        ///< all of them, sorted by (wall, id) for the totals
    std::vector<WallTouch> wallTouchesMerged;  ///< merge scratch

    /// Bond events found by each thread (applied after the pass, in pair order).
    struct BondEvent {
        int pair;
        BondShape shape;  ///< formation only
    };
    std::vector<ThreadSlot<std::vector<BondEvent>>> formedPerThread, brokenPerThread;
    std::vector<BondEvent> bondEvents;  ///< one kind of them from every thread, in pair order
    std::vector<ThreadSlot<std::int64_t>> reformedPerThread;  ///< bonds re-formed by each thread

    std::vector<double> speedPerThread;  ///< max |v|² after each thread's kick [m²/s²]
    std::vector<double> massPerStiffnessPerThread;  ///< min m_eff/k_eff of each thread [s²]

    /// Frees the per-pair results, which a new pair list makes stale.
    void releasePairBuffers();
};

/// How the contact histories fare in a pass.
enum class Histories {
    kAdvance,  ///< each contact's ξ and δ_max advance by the step
    kKeep,     ///< they keep their bits (initialize: forces at a state without stepping it)
};

/// Forces and torques on every particle, and the walls' totals, at the current positions with the
/// current (half-step) velocities for rates; then kicks the velocities by `kick` [s]. Forms,
/// re-forms and breaks bonds (where the model lets them form). Sums in a fixed order, so every
/// result is the same whatever the thread count, the storage order or the rebuild schedule.
/// storageInIdOrder: the pair list's storage indices are in id order (NeighborCache).
void computeForces(const Model& model, const EngineOptions& options, bool storageInIdOrder,
                   double dt, double kick, Histories histories, State& state,
                   ForcePassCache& cache);

/// Whether the vector kernels evaluate this state's pairs: plastic unloading (the kernels' law),
/// one pellet material (one set of constants), and a processor with vector gathers (AVX2 or
/// AVX-512; without them the bonded kernel's generic loop ran slower than the scalar one).
bool pairKernelsApply(const Model& model, const EngineOptions& options, const State& state);

}  // namespace tabletsim
