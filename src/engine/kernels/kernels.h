// engine/kernels/kernels.h — the step's loops over arrays that the compiler runs in vector lanes:
// the contact forces of unbonded pairs, bonded pairs and particle–wall contacts (docs/model.md
// §2–4, plastic unloading), velocity Verlet's half-kicks and drift, and the neighbour search's
// distance test; compiled once per instruction set and called through that set's KernelTable.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "model/bond_law.h"
#include "model/contact_law.h"

namespace tabletsim {

/// The pair list and particle arrays both pair kernels read, as plain pointers (positions,
/// velocities and spins 3 doubles per particle; histories 4 doubles per pair: ξ then δ_max).
struct PairArrays {
    const int* first;        ///< pair → lower-id particle
    const int* second;       ///< pair → partner
    const double* position;  ///< [m]
    const double* velocity;  ///< [m/s]
    const double* spin;      ///< [1/s]
    const double* radius;    ///< [m]
    const double* mass;      ///< [kg]
    const double* history;   ///< ξ [m] and δ_max [m], 4 per pair
    int pairs = 0;           ///< pairs in the list (the contact kernel prefetches within it)
};

/// The neighbour search's copies of the particles in cell order (neighbor_list.cpp's grid),
/// followed by kNeighborLanes − 1 entries of padding, which a kernel reads but never reports.
struct NeighborCandidates {
    const double* x;         ///< [m]
    const double* y;         ///< [m]
    const double* z;         ///< [m]
    const double* radius;    ///< [m]
    const std::int32_t* id;  ///< ParticleId (core/vec.h)
};

/// The particle whose neighbours are sought: its centre [m], radius [m] and id, and the skin [m].
struct NeighborQuery {
    double x, y, z, radius, skin;
    std::int32_t id;
};

/// Candidates a neighbour kernel tests at a time.
inline constexpr int kNeighborLanes = 8;

/// A memo of exp(a·δ_max) per wall entry, one (argument, value) each: a contact on its unloading
/// line keeps δ_max, so Eq. 1's second exponential repeats step after step. Keyed by the exact
/// argument, so it gives libm's own bits (a stale entry, left by another contact after a list
/// rebuild, holds exp of its own argument and is replaced). Null: no memo.
struct ExpMemo {
    double* argument = nullptr;  ///< a·δ_max last evaluated, per entry (NaN: none) [-]
    double* value = nullptr;     ///< exp of it [-]
};

/// What the bonded kernel reads: the pairs' and particles' arrays and the bonds' (one pellet
/// material).
struct BondedKernelInput {
    const int* pair;                ///< pair index of each entry
    PairArrays arrays;              ///< pairs and particles
    const int* bondOfPair;          ///< pair → bond
    const double* formDistance;     ///< R_f [m]
    const double* relaxedDistance;  ///< R_r [m]
    const double* breakForce;       ///< F_BMax [N]
    ContactLaw law;                 ///< the pellets' Eq. 1
    BondParams bond;                ///< the bond law's constants
    double friction;                ///< μ [-]
    double dt;                      ///< [s]
};

/// Per entry: the force on the first particle, n × F_t, the applied bond force, the contact's
/// stiffness and effective mass (which only the tests read: the engine takes the step limit from
/// the minimum below), the centre distance, the new ξ, whether the bond broke (1) or not (0) and
/// whether, unbroken, it re-forms (Eq. 4; 1) or not (0); over the entries evaluated, the least
/// m_eff/k_eff of the time-step rule (massPerStiffness, time_step.h;
/// entries with coincident centres left out, ∞ if none).
struct BondedKernelOutput {
    std::vector<double> fx, fy, fz, ax, ay, az, applied, stiffness, mEff, dist, xi0, xi1, xi2,
        broke, reforms;
    double minMassPerStiffness = 0.0;  ///< [s²]
    void resize(int n);
};

/// What the contact kernel reads for unbonded pairs (one pellet material).
struct ContactKernelInput {
    const int* pair;        ///< pair index of each entry
    PairArrays arrays;      ///< pairs and particles
    ContactLaw law;         ///< the pellets' Eq. 1
    double friction;        ///< μ [-]
    double dt;              ///< [s]
    int prefetchAhead = 0;  ///< pairs ahead whose lines the kernel asks for (0: none)
};

/// Per entry, whether the pair touches (1) or not (0); per touching pair, in entry order: its
/// pair index, the force on the first particle, n × F_t, the stiffness and effective mass (which
/// only the tests read: the engine takes the step limit from the minimum below), f(δ) for bond
/// formation, the centre distance, the new ξ and δ_max; over the touching
/// pairs, the least m_eff/k_eff of the time-step rule (massPerStiffness, time_step.h; ∞ if none).
/// firstOf, secondOf (the pairs' particles), oldXi0–oldMaxOverlap (their histories), sepX–sepZ
/// (x_j − x_i), expAt and expMax are the kernel's scratch.
struct ContactKernelOutput {
    std::vector<double> touching;
    std::vector<int> touchingPair, firstOf, secondOf;
    std::vector<double> fx, fy, fz, ax, ay, az, stiffness, mEff, loadingForce, dist, xi0, xi1, xi2,
        maxOverlap, sepX, sepY, sepZ, expAt, expMax, oldXi0, oldXi1, oldXi2, oldMaxOverlap;
    double minMassPerStiffness = 0.0;  ///< [s²]
    void resize(int n);
};

/// One wall as the wall kernel reads it, with its law against the pellet material.
struct WallLaneParams {
    double plane;       ///< 1 for a plane, 0 for a cylinder
    double enabled;     ///< 1 or 0 (a disabled wall touches nothing and keeps histories)
    double px, py, pz;  ///< plane: a point on it; cylinder: a point on the axis [m]
    double nx, ny, nz;  ///< plane: unit normal towards the particles
    double radius;      ///< cylinder radius [m]
    double zMin, zMax;  ///< cylinder extent along z [m]
    double vx, vy, vz;  ///< wall velocity [m/s]
    ContactLaw law;     ///< Eq. 1 between the wall and the pellets
    double mu;          ///< μ [-]
};

/// What the wall kernel reads: one entry per listed particle–wall pair.
struct WallKernelInput {
    const int* particle;          ///< entry → particle
    const int* wall;              ///< entry → wall
    const WallLaneParams* walls;  ///< by wall
    const double* position;       ///< [m]
    const double* velocity;       ///< [m/s]
    const double* spin;           ///< [1/s]
    const double* radius;         ///< [m]
    const double* history;        ///< ξ [m] and δ_max [m], 4 per entry
    double dt;                    ///< [s]
    ExpMemo expMemo;              ///< by entry (read and written by the kernel)
};

/// Per entry (from begin): status 0 (the wall is disabled: no force, history kept), 1 (apart:
/// no force, history reset) or 2 (touching); per touching entry, in order: the entry, the force
/// on the particle, n × F_t, the normal force, the stiffness for the time step, the new ξ and
/// δ_max. nx–nz, overlap, expAt and expMax are the kernel's scratch.
struct WallKernelOutput {
    std::vector<double> status;
    std::vector<int> touchingEntry;
    std::vector<double> fx, fy, fz, ax, ay, az, normal, stiffness, xi0, xi1, xi2, maxOverlap, nx,
        ny, nz, overlap, expAt, expMax;
    void resize(int n);
};

/// The particle arrays of velocity Verlet's half-kicks and drift (3 doubles per particle, as
/// Matrix3X stores them; mass and inertia 1). The kick reads neither positions nor references.
struct MotionArrays {
    double* velocity;         ///< [m/s]
    double* spin;             ///< [1/s]
    double* position;         ///< [m]
    const double* force;      ///< [N]
    const double* torque;     ///< [N·m]
    const double* mass;       ///< [kg]
    const double* inertia;    ///< [kg·m²]
    const double* reference;  ///< positions at the last neighbour build [m]
};

/// What a drift measured of its particles' displacements since the last neighbour build,
/// d = x − x_ref, and of the velocities it drifted them with, for the lists' rebuild tests.
struct DriftMeasure {
    static constexpr double kInfinity = std::numeric_limits<double>::infinity();
    double offCentre2 = 0.0;  ///< largest |d − c|² for the centre c it was given [m²]
    double fastest2 = 0.0;    ///< largest |v|² [m²/s²]
    double low[3] = {kInfinity, kInfinity, kInfinity};      ///< smallest d per coordinate [m]
    double high[3] = {-kInfinity, -kInfinity, -kInfinity};  ///< largest d per coordinate [m]
    /// Folds in another range's measure (taken with the same centre); order does not matter.
    void merge(const DriftMeasure& o);
};

/// One instruction set's kernels. Every variant gives the same bits as the scalar path (the
/// contact, bonded and wall kernels: engine/contact.h) or as the engine's Eigen expressions (the
/// motion kernels), and every variant finds the same neighbours
/// (tests/unit/test_contact_kernel.cpp, test_bonded_kernel.cpp, test_motion.cpp,
/// test_neighbors.cpp).
struct KernelTable {
    /// Evaluates entries [begin, end) of the batch into out (which holds at least end entries).
    void (*bondedPairs)(const BondedKernelInput& in, BondedKernelOutput& out, int begin, int end);
    /// Evaluates the unbonded pairs in.pair[0, count) into out (which holds count entries);
    /// returns how many touch.
    int (*contactPairs)(const ContactKernelInput& in, ContactKernelOutput& out, int count);
    /// Evaluates the particle–wall entries [begin, end) into out (which holds end − begin
    /// entries); returns how many touch.
    int (*wallContacts)(const WallKernelInput& in, WallKernelOutput& out, int begin, int end);
    /// Writes to hit, in order, the candidates k of the runs [runBegin[r], runEnd[r]) of c within
    /// R_q + R_k + skin of q (|x_k − x_q|² < (R_q + R_k + skin)², the squared norm summed as
    /// Eigen's squaredNorm sums it) whose id is above q's, and returns how many. hit holds, for
    /// each run, its length rounded up to whole kNeighborLanes.
    int (*nearCandidates)(const NeighborCandidates& c, const NeighborQuery& q, const int* runBegin,
                          const int* runEnd, int runs, int* hit);
    /// Velocity Verlet's first half-kick and drift of particles [begin, end): v += (h·F)/m and ω +=
    /// (h·T)/I with h = Δt/2, then x += Δt·v, each as step()'s Eigen expressions round them.
    /// Returns their displacements' measure for the centre c (x, y, z) [m]: every value is
    /// std::min or std::max over the Eigen expressions' squaredNorm and differences, to the bit.
    DriftMeasure (*kickAndDrift)(const MotionArrays& a, const double* centre, double half,
                                 double dt, int begin, int end);
    /// Velocity Verlet's second half-kick of particles [begin, end): v += (k·F)/m and ω +=
    /// (k·T)/I, each as the force pass's Eigen expressions round them. Returns the largest |v|²
    /// [m²/s²] (0 for an empty range).
    double (*kickVelocities)(const MotionArrays& a, double kick, int begin, int end);
};

/// The instruction sets the kernels are compiled for.
enum class KernelIsa { kGeneric, kAvx2, kAvx512 };

/// Whether this processor runs the variant.
bool kernelIsaAvailable(KernelIsa isa);
/// The widest variant this processor runs.
KernelIsa widestKernelIsa();
/// A variant's kernels (it must be available).
const KernelTable& kernelsFor(KernelIsa isa);
/// The widest variant's kernels: the ones the engine calls.
const KernelTable& kernels();

/// Whether glibcExp (core/glibc_exp.h) gives std::exp's bits on this machine, checked once on
/// 20 000 arguments: then the AVX2 and AVX-512 contact and wall kernels take Eq. 1's exponentials
/// in vector lanes; otherwise they call std::exp one by one, as the scalar path does.
bool vectorExpMatchesLibm();

}  // namespace tabletsim
