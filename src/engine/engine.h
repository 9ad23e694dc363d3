// engine/engine.h — immutable Model, mutable State and the step loop (velocity Verlet, adaptive
// Δt).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "core/vec.h"
#include "engine/pair_kernels.h"
#include "model/bond_law.h"
#include "model/contact_law.h"
#include "model/time_step.h"
#include "state/bond_store.h"
#include "state/contact_store.h"
#include "state/particle_store.h"
#include "state/walls.h"

namespace tabletsim {

/// One material: the Eq. 1 constants, friction and density.
struct Material {
    ContactLaw law;
    double friction = 0.3;    ///< μ [-]
    double density = 1530.0;  ///< ρ [kg/m³]
};

/// Everything that stays fixed while the engine steps (MuJoCo's mjModel).
struct Model {
    std::vector<Material> materials;
    Unloading unloading = Unloading::kPlastic;
    TimeStepRule timeStep;
    Vec3 gravity = Vec3(0.0, 0.0, -9.81);  ///< [m/s²]
    double skin = 0.0;                     ///< Verlet skin [m]; resolved from the sizes when ≤ 0
    bool bondsEnabled = false;             ///< bonds form (MODEL.md §4); off during the die fill
    /// Pair forces through the vector kernels (engine/pair_kernels.h) where they apply (plastic
    /// unloading, one pellet material, AVX2 or AVX-512), and the half-kicks and the drift through
    /// theirs; false: the scalar loops and Eigen expressions, the reference that the tests hold
    /// the kernels to, bit for bit.
    bool vectorKernel = true;
    /// From sortMinParticles particles on, storage is re-sorted along a Z-order curve every
    /// sortEveryBuilds neighbor builds (0 = never) where that brings pair partners nearer in
    /// storage (resortBringsPartnersNearer), so that neighbours in space are neighbours in memory.
    /// Results do not depend on storage order (tests/unit/test_determinism.cpp).
    int sortMinParticles = 4096;
    std::int64_t sortEveryBuilds = 16;
    /// From teamMinWork particles + listed pairs on, the force pass runs on a team of threads
    /// (where more than one is set), below it on one thread. Results are the same either way; the
    /// default is where two threads start to win on this machine (docs/performance.md, "A team
    /// only where it pays"): the paper's 616-pellet tablet steps on one thread.
    int teamMinWork = 8000;
    BondParams bond;

    /// Pair law of two materials (mixed when they differ) and its friction coefficient.
    const ContactLaw& pairLaw(int mi, int mj) const { return pairLaws[mi * materials.size() + mj]; }
    double pairFriction(int mi, int mj) const { return pairFrictions[mi * materials.size() + mj]; }

    /// (materials x materials) tables filled by resolveModel.
    std::vector<ContactLaw> pairLaws;
    std::vector<double> pairFrictions;
};

/// Everything that changes while the engine steps (MuJoCo's mjData), plus derived caches.
struct State {
    ParticleStore particles;
    std::vector<Wall> walls;
    WallContactList wallContacts;  ///< particle–wall pairs within reach, with their history
    PairList pairs;
    BondStore bonds;
    double time = 0.0;  ///< simulated time [s]
    double dt = 0.0;    ///< step to take next [s]
    std::int64_t steps = 0;
    std::int64_t neighborBuilds = 0;
    double maxSpeed = 0.0;  ///< max |v| after the last step [m/s]
};

/// One thread's entry of a per-thread array, alone on its cache line: in a plain array the
/// entries of two threads share a line, and each write by one thread (a vector's end pointer as
/// it appends) stalls the other (false sharing: the neighbour search's rows, the wall touches and
/// the bond events are appended to in the loops of a team).
template <class T>
struct alignas(64) ThreadSlot {
    T value;
};

/// A loop's blocks split among a team's threads as contiguous ranges, sized by each thread's
/// speed at the last step, so a thread on a slower core gets fewer blocks (this machine's two
/// cores differ by up to 30–50 %) while every thread keeps about the same part of the particles
/// in its cache from step to step (a dynamic schedule moved the blocks around and cost +20–40 %).
/// The split never changes a result: every block's work is independent and the sums are made in
/// a fixed order afterwards.
struct BlockSplit {
    std::vector<double> share;    ///< each thread's fraction of the blocks [-]
    std::vector<int> bounds;      ///< thread t takes blocks [bounds[t], bounds[t + 1])
    std::vector<double> seconds;  ///< each thread's time for its range at the last step [s]
    /// Sets the ranges for `blocks` blocks and `threads` threads: equal ranges when the last
    /// split was for another thread count or has no time for some thread, else shares that move
    /// halfway from the last ones towards those each thread would finish in equal time at its
    /// measured speed (the halfway step damps the noise of one step's timing). Shares are
    /// fractions of the blocks, kept unrounded, so they carry over when a rebuild changes the
    /// block count and a share can shrink below one block.
    void rebalance(int blocks, int threads);
};

/// Per-step scratch and caches owned by the engine; never needed to continue a run.
struct Workspace {
    Matrix3X referencePosition;  ///< positions at the last neighbor build [m]
    Matrix3X pairForce;  ///< (3 x pairs) force on `first` [N]; empty when the pair loop scatters
    Matrix3X pairTorqueAxis;  ///< (3 x pairs) n × F_t; torque on a side = R·(n × F_t) [N]; ditto
    std::vector<std::uint8_t> pairTouching;  ///< 1 where the pair is in contact
    /// One thread's block of pairs for the vector kernels: its unbonded and its bonded pairs, in
    /// pair order, and the kernels' results for them.
    struct PairBlock {
        std::vector<int> contactPairs, bondedPairs;
        int contactCount = 0, bondedCount = 0;  ///< entries of each kind
        /// The block's pairs left out of both batches (a team's crossing pairs), in pair order.
        std::vector<int> leftOutPairs;
        int leftOutCount = 0;
        int touchingCount = 0;  ///< of the unbonded entries, those touching
        ContactKernelOutput contact;
        BondedKernelOutput bonded;
    };
    std::vector<PairBlock> pairBlocksPerThread;
    /// With storage in id order a team scatters too: thread t takes the rows of particles
    /// [scatterSegment[t], scatterSegment[t + 1]). A pair whose partner lies in a later segment (a
    /// crossing pair) is evaluated by the partner's thread, before its own rows, and its result is
    /// passed to the owner's thread through that thread's CrossingPairs.
    std::vector<int> scatterSegment;
    struct CrossingResult {
        Vec3 force;       ///< on `first` [N]
        Vec3 torqueAxis;  ///< n × F_t [N]
        bool touching;
    };
    /// One thread's crossing pairs: those into its segment, in pair order, and their results.
    struct alignas(64) CrossingPairs {
        int listed = 0;  ///< 1 once `pairs` and `firstOfSegment` are this step's (release store)
        int done = 0;    ///< results written so far (release store)
        std::vector<int> pairs;
        std::vector<CrossingResult> results;
        std::vector<int> firstOfSegment;  ///< where each earlier segment's pairs begin in `pairs`
        std::vector<int> taken;  ///< as the owner: results taken so far from each later thread
    };
    std::vector<CrossingPairs> crossingPerThread;
    std::int64_t crossingPairsEvaluated = 0;  ///< by teams' scatters so far (pair-steps)
    /// How a team splits the pair blocks, the particle blocks, the drift's and the neighbour
    /// search's (BlockSplit).
    BlockSplit pairSplit, particleSplit, driftSplit, searchSplit;
    std::vector<DriftMeasure> driftPerThread;  ///< each thread's measure of its drift
    /// The centre c the next drift measures the displacements since the last neighbour build
    /// about: the centre of their bounding box at the last step; zero after a build [m].
    Vec3 displacementCentre = Vec3::Zero();
    /// Bound on any particle's path since the wall list was built: Δt·max |v| summed over the
    /// drifts since [m].
    double pathSinceWallBuild = 0.0;
    /// The wall kernel's input: each wall with its law, the particle of each wall-list entry, and
    /// each thread's results for its block of particles.
    std::vector<WallLaneParams> wallLanes;
    std::vector<int> wallEntryParticle;
    std::vector<WallKernelOutput> wallBlocksPerThread;
    /// The wall kernel's memo of exp(a·δ_max) by wall-list entry (ExpMemo, pair_kernels.h).
    std::vector<double> wallExpArgument, wallExpValue;
    /// One particle touching one wall in the last force evaluation.
    struct WallTouch {
        ParticleId id;
        int wall;
        Vec3 force;     ///< on the wall [N]
        double normal;  ///< normal force magnitude [N]
    };
    std::vector<ThreadSlot<std::vector<WallTouch>>> wallTouchesPerThread;  ///< found by each thread
    std::vector<WallTouch> wallTouches;        ///< all of them, sorted by (wall, id) for the totals
    std::vector<WallTouch> wallTouchesMerged;  ///< merge scratch
    std::vector<ThreadSlot<std::vector<WallTouch>>>
        wallTouchScratchPerThread;  ///< ordering scratch
    std::vector<int> coordination;  ///< particle–particle contacts per particle
    std::vector<int> indexOfId;     ///< storage index of each id, −1 where absent
    /// The neighbour grid: each cell's particles (storage indices) from cellStart[cell], and
    /// their positions [m], radii [m] and ids copied in the same order, so that a search reads
    /// a run of cells as one run of arrays (the copies are kept between rebuilds as the spare
    /// pair arrays below are).
    std::vector<int> cellStart, cellParticles;
    std::vector<double> cellX, cellY, cellZ, cellRadius;
    std::vector<ParticleId> cellId;
    /// The secondId, history and bond arrays of the pair list before the current one: their
    /// storage becomes the next rebuild's list (contents stale; empty where storage is out of id
    /// order).
    std::vector<ParticleId> spareSecondId;
    std::vector<ContactHistory> spareHistory;
    std::vector<int> spareBond;
    /// Neighbour rows (partner id, index) found by each thread during a rebuild.
    std::vector<ThreadSlot<std::vector<std::pair<ParticleId, int>>>> rowsPerThread;
    std::vector<double> speedPerThread;             ///< max |v|² found by each thread [m²/s²]
    std::vector<double> massPerStiffnessPerThread;  ///< min m_eff/k_eff found by each thread [s²]
    /// Bond events found by each thread during the pair loop (applied in pair order).
    struct BondEvent {
        int pair;
        BondShape shape;  ///< formation only
    };
    std::vector<ThreadSlot<std::vector<BondEvent>>> formedPerThread, brokenPerThread;
    std::vector<BondEvent> bondEvents;  ///< one kind of them from every thread, in pair order
    std::vector<ThreadSlot<std::int64_t>> reformedPerThread;  ///< bonds re-formed by each thread
    /// The walls' geometry when the wall contact list was last built: the list is rebuilt when a
    /// wall moved more than half the skin since, or changed otherwise.
    struct WallPlacement {
        Wall::Kind kind;
        bool enabled;
        Vec3 point, normal;
        double radius, zMin, zMax;
    };
    std::vector<WallPlacement> wallsAtBuild;
    std::int64_t wallListBuilds = 0;  ///< wall contact lists built so far
    double contactStepLimit = 0.0;
    double minRadius = 0.0;  ///< smallest and largest radius, set by initialize() [m]
    double maxRadius = 0.0;
    bool needsRebuild = true;
    /// Storage indices in id order at the last neighbour build (then the pair loop sums each
    /// pair's force into its particles as it goes, without the per-pair buffers).
    bool storageInIdOrder = false;
    /// Z-order re-sorts done (a due re-sort that would not bring partners nearer is skipped).
    std::int64_t resorts = 0;
};

/// Kinetic energy per particle and the global sums, in id order (deterministic).
struct EnergySummary {
    double translational = 0.0;  ///< Σ ½·m·v² [J]
    double rotational = 0.0;     ///< Σ ½·I·ω² [J]
};

/// Fills the pair-law tables; resolves Δt_max (when ≤ 0) so that it satisfies the stiffness rule at
/// first touch for the lightest pair (MODEL.md §6), and the skin (when ≤ 0) as 0.1 × the largest
/// diameter.
void resolveModel(Model& model, const ParticleStore& particles, const std::vector<Wall>& walls);

/// Builds caches, evaluates forces at the current state without advancing history and picks Δt.
/// Call after the particle set or the walls changed outside step(). Keeps the storage order: a
/// resumed run puts the interrupted run's forces back by storage index afterwards.
void initialize(const Model& model, State& state, Workspace& ws);

/// One velocity-Verlet step of length state.dt: half kick, drift, walls to t + Δt, forces, half
/// kick; then chooses the next Δt.
void step(const Model& model, State& state, Workspace& ws);

/// Whether storage order `order` (new index k holds old index order[k]) brings the pairs' partners
/// nearer in storage than they are: their mean index distance falls below kResortGain times the
/// present one. Without a pair list to judge by, it does.
bool resortBringsPartnersNearer(const PairList& pairs, const std::vector<int>& order);

/// A due re-sort is done only when it cuts the pairs' mean index distance to this fraction or less
/// [choice]: after a few particle moves the present order is as local as a fresh one, and keeping
/// it keeps storage in id order where it was (the one-thread scatter; engine.cpp).
inline constexpr double kResortGain = 0.8;

/// Edge of the neighbour grid's cells [m]: a particle's partners within the skin lie in the 3×3×3
/// cells around its own.
inline double neighborCellEdge(const Model& model, double maxRadius /*[m]*/) {
    return 2.0 * maxRadius + model.skin;
}

/// Storage order along a Z-order (Morton) curve through cells of edge `cell` [m]: new index k holds
/// old index order[k]. Ties (same cell) keep id order, so the order depends on positions only.
/// step() re-sorts along it (Model::sortEveryBuilds) with cells of the neighbour grid.
std::vector<int> zOrder(const ParticleStore& particles, double cell);

/// Reorders particle storage (new index k holds old index order[k]; a subset removes particles)
/// together with their wall history; the pair list is rebuilt at the next step, history kept by id.
void reorderParticles(State& state, Workspace& ws, const std::vector<int>& order);

/// Storage index for each id (−1 where absent); deterministic reductions iterate it.
std::vector<int> indexById(const ParticleStore& particles);

EnergySummary kineticEnergy(const State& state, const Workspace& ws);

/// Moves every prescribed wall to time t (position and velocity).
void moveWalls(std::vector<Wall>& walls, double t, double dt);

}  // namespace tabletsim
