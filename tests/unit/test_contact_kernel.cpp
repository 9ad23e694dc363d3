// tests/unit/test_contact_kernel.cpp — the vector kernels of unbonded pairs and of wall contacts
// (engine/kernels/): they give the scalar path's bits (pairContact and wallContact,
// engine/contact.h) for Eq. 1 and for a linear law, on every branch of plastic unloading and
// friction, for planes and the die cylinder, and every instruction-set variant gives the generic
// loop's bits. The engine-level check against the scalar reference loop is
// Determinism.BondedCompactionIsTheSameOnOneAndTwoThreads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "core/vec.h"
#include "engine/contact.h"
#include "engine/kernels/kernels.h"
#include "engine/resolve_model.h"
#include "model/contact_law.h"
#include "model/time_step.h"
#include "support/scenes.h"

using namespace tabletsim;

namespace {

const ContactLaw kEq1{900.0, 60000.0, 0.00032, 0.1};
const ContactLaw kLinear{900.0, 60000.0, 0.0, 0.1};  // A = 0: no exponential
constexpr double kMu = 0.3, kDt = 2e-7;

/// Where a pair lies against its plastic history.
enum Case {
    kApart,          ///< |d| ≥ S: not touching
    kFirstTouch,     ///< δ_max = 0, loading
    kLoading,        ///< δ ≥ δ_max > 0
    kUnloading,      ///< δ_p < δ < δ_max: on the unloading line
    kBelowResidual,  ///< 0 < δ < δ_p: the line would pull, the force is 0
    kCoincident,     ///< |d| = 0: no normal, skipped like a pair apart
    kCases
};

/// Independent pairs (particles 2e, 2e + 1) spread over every case, with random velocities,
/// spins and tangential histories (zero, small, or large enough to slip); entries list the pairs
/// in another order than they are stored.
struct Batch {
    std::vector<int> entry, first, second;
    std::vector<double> x, v, w, radius, mass, history;
    std::vector<Case> kind;  ///< by pair
    ContactKernelInput input(const ContactLaw& law) const {
        return {entry.data(),
                {first.data(), second.data(), x.data(), v.data(), w.data(), radius.data(),
                 mass.data(), history.data()},
                law,
                kMu,
                kDt};
    }
    /// The batch's particles as the scalar path reads them.
    ParticleStore particles() const {
        return tabletsim::testing::batchParticles(x, v, w, radius, mass);
    }
};

/// A model of one pellet material with the law and friction of the batches.
Model pelletModel(const ContactLaw& law, const ParticleStore& p) {
    Model model;
    model.materials = {Material{law, kMu, 1530.0}};
    model.unloading = Unloading::kPlastic;
    return resolveModel(model, p, {});
}

Batch makeBatch(int pairs, const ContactLaw& law) {
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<double> u(0.0, 1.0), sym(-1.0, 1.0);
    Batch b;
    for (int c = 0; c < pairs; ++c) {
        const Case kind = static_cast<Case>(c % kCases);
        const double ri = 0.35e-3 + 0.15e-3 * u(rng), rj = 0.35e-3 + 0.15e-3 * u(rng);
        const double S = ri + rj;
        const double peak = (0.005 + 0.02 * u(rng)) * S;  // δ_max of an earlier step
        const double residual = law.plasticResidual(peak);
        double overlap = -0.1 * S * u(rng), maxOverlap = 0.0;  // kApart
        if (kind == kFirstTouch) overlap = 0.02 * S * u(rng);
        if (kind == kLoading) overlap = peak * (1.0 + 0.2 * u(rng)), maxOverlap = peak;
        if (kind == kUnloading)
            overlap = residual + (peak - residual) * (0.01 + 0.98 * u(rng)), maxOverlap = peak;
        if (kind == kBelowResidual) overlap = residual * (0.01 + 0.98 * u(rng)), maxOverlap = peak;
        const double dist = kind == kCoincident ? 0.0 : S - overlap;
        Vec3 dir(sym(rng), sym(rng), sym(rng));
        dir.normalize();
        const Vec3 xi(sym(rng), sym(rng), sym(rng));
        for (const Vec3& p : {xi, Vec3(xi + dist * dir)})
            for (int d = 0; d < 3; ++d) {
                b.x.push_back(p[d]);
                b.v.push_back(0.05 * sym(rng));
                b.w.push_back(50.0 * sym(rng));
            }
        for (double rad : {ri, rj}) {
            b.radius.push_back(rad);
            b.mass.push_back(1530.0 * 4.0 / 3.0 * kPi * rad * rad * rad);
        }
        b.first.push_back(2 * c);
        b.second.push_back(2 * c + 1);
        b.kind.push_back(kind);
        const double scale = c % 3 == 0 ? 0.0 : (c % 3 == 1 ? 1e-8 : 1e-4);
        for (int d = 0; d < 3; ++d) b.history.push_back(scale * sym(rng));
        b.history.push_back(maxOverlap);
    }
    for (int c = pairs - 1; c >= 0; --c) b.entry.push_back(c);
    return b;
}

/// The kernel's result as the engine reads it.
struct Run {
    ContactKernelOutput out;
    int touching = 0;
};

Run run(KernelIsa isa, const Batch& b, const ContactLaw& law, int count) {
    Run r;
    r.out.resize(count);
    r.touching = kernelsFor(isa).contactPairs(b.input(law), r.out, count);
    return r;
}

/// Everything the engine reads: the flags of all entries, the results of the touching ones.
std::vector<double> flatten(const Run& r, int count) {
    const ContactKernelOutput& o = r.out;
    std::vector<double> all(o.touching.begin(), o.touching.begin() + count);
    for (int k = 0; k < r.touching; ++k) all.push_back(o.touchingPair[k]);
    for (const std::vector<double>* v :
         {&o.fx, &o.fy, &o.fz, &o.ax, &o.ay, &o.az, &o.stiffness, &o.mEff, &o.loadingForce, &o.dist,
          &o.xi0, &o.xi1, &o.xi2, &o.maxOverlap})
        all.insert(all.end(), v->begin(), v->begin() + r.touching);
    all.push_back(o.minMassPerStiffness);
    return all;
}

bool bitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

bool same(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

/// The generic loop against the scalar path for one law: touching flags, and every result of a
/// touching pair bit for bit. Returns how many pairs slipped and how many stuck.
void expectTheScalarPath(const ContactLaw& law) {
    const int n = kCases * 40 + 5;  // not a multiple of any vector width
    const Batch b = makeBatch(n, law);
    const Run r = run(KernelIsa::kGeneric, b, law, n);
    const ContactKernelOutput& o = r.out;
    int k = 0, slipping = 0, sticking = 0;
    std::vector<int> seen(kCases, 0);
    StepLimitMinimum limit;  // the scalar path's step limit, contact by contact
    const ParticleStore p = b.particles();
    const Model model = pelletModel(law, p);
    for (int e = 0; e < n; ++e) {
        const int c = b.entry[e];
        const int i = b.first[c], j = b.second[c];
        // The pair loop's test of touching, then the scalar path's pairContact.
        const Vec3 d = p.position.col(j) - p.position.col(i);
        const double sumR = b.radius[i] + b.radius[j];
        const double dist2 = d.squaredNorm();
        const bool touching = !(dist2 >= sumR * sumR || dist2 == 0.0);
        ASSERT_EQ(o.touching[e], touching ? 1.0 : 0.0) << c;
        const bool expectTouching = b.kind[c] != kApart && b.kind[c] != kCoincident;
        EXPECT_EQ(touching, expectTouching) << c;
        if (!touching) continue;
        ++seen[b.kind[c]];
        const double dist = std::sqrt(dist2);
        ContactHistory h{Vec3(&b.history[4 * c]), b.history[4 * c + 3]};
        const ContactResult scalar = pairContact(model, p, i, j, d, dist, kDt, h);
        const Vec3& force = scalar.force;
        const Vec3& axis = scalar.torqueAxis;
        const double mi = b.mass[i], mj = b.mass[j];
        ASSERT_LT(k, r.touching);
        EXPECT_EQ(o.touchingPair[k], c);
        EXPECT_TRUE(same(o.dist[k], dist)) << c;
        EXPECT_TRUE(same(o.fx[k], force.x()) && same(o.fy[k], force.y()) &&
                    same(o.fz[k], force.z()))
            << c << ": " << o.fx[k] << " vs " << force.x();
        EXPECT_TRUE(same(o.ax[k], axis.x()) && same(o.ay[k], axis.y()) && same(o.az[k], axis.z()))
            << c;
        EXPECT_TRUE(same(o.stiffness[k], scalar.stiffness)) << c;
        EXPECT_TRUE(same(o.loadingForce[k], scalar.loadingForce)) << c;
        EXPECT_TRUE(same(o.mEff[k], scalar.effectiveMass)) << c;
        EXPECT_TRUE(same(scalar.effectiveMass, mi * mj / (mi + mj))) << c;
        limit.add(scalar.effectiveMass, scalar.stiffness);
        EXPECT_TRUE(same(o.maxOverlap[k], h.maxOverlap)) << c;
        EXPECT_TRUE(same(o.xi0[k], h.tangential.x()) && same(o.xi1[k], h.tangential.y()) &&
                    same(o.xi2[k], h.tangential.z()))
            << c;
        if (b.kind[c] == kBelowResidual) EXPECT_EQ(scalar.normalForce, 0.0) << c;
        if (b.kind[c] == kUnloading) EXPECT_GT(scalar.normalForce, 0.0) << c;
        const Vec3 ft = force + scalar.normalForce * d / dist;  // the tangential part of the force
        const double cap = kMu * std::abs(scalar.normalForce);
        if (ft.norm() > 0.0) (ft.norm() >= cap * (1.0 - 1e-12) ? slipping : sticking) += 1;
        ++k;
    }
    EXPECT_EQ(k, r.touching);
    EXPECT_TRUE(same(o.minMassPerStiffness, limit.massPerStiffness))
        << o.minMassPerStiffness << " vs " << limit.massPerStiffness;
    for (int kind : {kFirstTouch, kLoading, kUnloading, kBelowResidual})
        EXPECT_GE(seen[kind], 40) << "case " << kind;
    EXPECT_GT(slipping, 20) << "the batch should exercise the Coulomb cap";
    EXPECT_GT(sticking, 20) << "and the tangential spring below it";
}

}  // namespace

// Eq. 1 (the exponential from libm's exp, as the scalar path calls it): loading, both sides of the
// unloading line's residual overlap, pairs apart and coincident, sticking and slipping.
TEST(ContactKernel, GivesTheScalarPathsBitsForEq1) {
    expectTheScalarPath(kEq1);
}

// A linear law (A = 0) evaluates no exponential, in the kernel as in the scalar path.
TEST(ContactKernel, GivesTheScalarPathsBitsForALinearLaw) {
    expectTheScalarPath(kLinear);
}

// Any count (fewer entries than a vector, whole vectors, whole vectors and a remainder) gives the
// whole batch's results for its entries, on every variant: how the loops cut the entries into
// vectors changes no bit.
TEST(ContactKernel, EveryCountGivesTheWholeBatchsResults) {
    const int n = kCases * 40 + 5;
    const Batch b = makeBatch(n, kEq1);
    for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
        if (!kernelIsaAvailable(isa)) continue;
        const auto whole = run(isa, b, kEq1, n);
        for (int count = 1; count <= 40; ++count) {
            auto prefix = whole;
            prefix.touching = static_cast<int>(
                std::count(whole.out.touching.begin(), whole.out.touching.begin() + count, 1.0));
            StepLimitMinimum limit;  // over the prefix's touching pairs
            for (int k = 0; k < prefix.touching; ++k)
                limit.add(whole.out.mEff[k], whole.out.stiffness[k]);
            prefix.out.minMassPerStiffness = limit.massPerStiffness;
            EXPECT_TRUE(
                bitwiseEqual(flatten(run(isa, b, kEq1, count), count), flatten(prefix, count)))
                << static_cast<int>(isa) << " count " << count;
        }
    }
}

// Every variant the processor runs gives the generic loop's bits, for a whole batch, a count off
// the vector width, one of whole vectors and one shorter than a vector.
TEST(ContactKernel, EveryInstructionSetGivesTheSameBits) {
    int variants = 0;
    for (const ContactLaw& law : {kEq1, kLinear}) {
        const int n = kCases * 40 + 5;
        const Batch b = makeBatch(n, law);
        for (int count : {n, n - 11, 32, 9}) {
            const std::vector<double> reference =
                flatten(run(KernelIsa::kGeneric, b, law, count), count);
            for (KernelIsa isa : {KernelIsa::kAvx2, KernelIsa::kAvx512}) {
                if (!kernelIsaAvailable(isa)) continue;
                ++variants;
                EXPECT_TRUE(bitwiseEqual(flatten(run(isa, b, law, count), count), reference))
                    << static_cast<int>(isa) << " count " << count;
            }
        }
    }
    if (variants == 0) GTEST_SKIP() << "this processor runs the generic loop only";
}

// Asking for the cache lines of the pairs ahead (what the engine does in a bed beyond the L3)
// changes no bit, on every variant, for distances within the list, past half of it and past its
// end; the entries here run from the list's last pair down, so both ends are reached.
TEST(ContactKernel, AskingForTheLinesAheadChangesNoBit) {
    const int n = kCases * 40 + 5;
    for (const ContactLaw& law : {kEq1, kLinear}) {
        const Batch b = makeBatch(n, law);
        for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
            if (!kernelIsaAvailable(isa)) continue;
            const std::vector<double> reference = flatten(run(isa, b, law, n), n);
            for (int ahead : {1, 16, n / 2 + 3, n + 5}) {
                ContactKernelInput in = b.input(law);
                in.arrays.pairs = n;
                in.prefetchAhead = ahead;
                ::Run r;
                r.out.resize(n);
                r.touching = kernelsFor(isa).contactPairs(in, r.out, n);
                EXPECT_TRUE(bitwiseEqual(flatten(r, n), reference))
                    << static_cast<int>(isa) << " ahead " << ahead;
            }
        }
    }
}

namespace {

/// Walls of a die: lower punch (Eq. 1), upper punch (linear law, moving), the die cylinder, and a
/// disabled plane.
std::vector<WallLaneParams> dieWalls() {
    const double h = 4e-3, rDie = 2e-3;
    auto plane = [](double z, double nz, const Vec3& v, const ContactLaw& law, bool enabled) {
        return WallLaneParams{1.0, enabled ? 1.0 : 0.0, 0.0,      0.0,   z,     0.0,   0.0, nz,
                              0.0, -INFINITY,           INFINITY, v.x(), v.y(), v.z(), law, kMu};
    };
    // The upper punch moves, and slides sideways too (every velocity component is used).
    return {plane(0.0, 1.0, Vec3::Zero(), kEq1, true),
            plane(h, -1.0, Vec3(0.01, -0.02, -0.05), kLinear, true),
            WallLaneParams{0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, rDie, 0.0, h, 0.0, 0.0, 0.0,
                           kEq1, kMu},
            plane(0.5 * h, 1.0, Vec3::Zero(), kEq1, false)};
}

/// Where an entry lies against its wall.
enum WallCase {
    kWallApart,      ///< δ ≤ 0 (for the die: clearly inside, or below / above its extent)
    kWallLoading,    ///< δ ≥ δ_max
    kWallUnloading,  ///< δ_p < δ < δ_max
    kWallBelowResidual,
    kWallCases
};

struct WallBatch {
    std::vector<WallLaneParams> walls = dieWalls();
    std::vector<int> particle, wall;
    std::vector<double> x, v, w, radius, history;
    std::vector<WallCase> kind;
    std::vector<bool> apart;  ///< placed apart from its wall (kWallApart, or beside the die)
    WallKernelInput input() const {
        return {particle.data(), wall.data(),   walls.data(),   x.data(), v.data(),
                w.data(),        radius.data(), history.data(), kDt};
    }
};

ContactLaw lawOf(const WallLaneParams& w) {
    return w.law;
}

/// The batch as the scalar path's wallContact reads it: its particles, its walls (wall l of
/// material l + 1) and a model whose wall–pellet laws are the walls' own.
struct ScalarWalls {
    ParticleStore particles;
    std::vector<Wall> walls;
    Model model;
    explicit ScalarWalls(const WallBatch& b) {
        for (int e = 0; e < static_cast<int>(b.radius.size()); ++e) {
            particles.add(e, Vec3(&b.x[3 * e]), b.radius[e], 1530.0, 0);
            particles.velocity.col(e) = Vec3(&b.v[3 * e]);
            particles.angularVelocity.col(e) = Vec3(&b.w[3 * e]);
        }
        model.unloading = Unloading::kPlastic;
        model.materials.assign(b.walls.size() + 1, Material{});
        for (size_t l = 0; l < b.walls.size(); ++l) {
            const WallLaneParams& lane = b.walls[l];
            Wall w;
            w.kind = lane.plane != 0.0 ? Wall::Kind::kPlane : Wall::Kind::kCylinder;
            w.enabled = lane.enabled != 0.0;
            w.point = Vec3(lane.px, lane.py, lane.pz);
            w.normal = Vec3(lane.nx, lane.ny, lane.nz);
            w.radius = lane.radius;
            w.zMin = lane.zMin;
            w.zMax = lane.zMax;
            w.velocity = Vec3(lane.vx, lane.vy, lane.vz);
            w.material = static_cast<int>(l) + 1;
            walls.push_back(w);
        }
        model = resolveModel(model, particles, walls);
        const size_t nm = model.materials.size();
        for (size_t l = 0; l < b.walls.size(); ++l) {
            model.pairLaws[(l + 1) * nm] = b.walls[l].law;
            model.pairFrictions[(l + 1) * nm] = b.walls[l].mu;
        }
    }
};

/// Particle e touches wall e % 4 in case (e / 4) % kWallCases; a few extra die entries sit on
/// either side of its extent, and one particle on the axis of a die narrower than itself.
WallBatch makeWallBatch(int entries) {
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> u(0.0, 1.0), sym(-1.0, 1.0);
    WallBatch b;
    for (int e = 0; e < entries; ++e) {
        const int wl = e % 4;
        const WallLaneParams& wall = b.walls[wl];
        const WallCase kind = static_cast<WallCase>((e / 4) % kWallCases);
        const double r = 0.35e-3 + 0.15e-3 * u(rng);
        const ContactLaw law = lawOf(wall);
        const double peak = (0.005 + 0.02 * u(rng)) * r, residual = law.plasticResidual(peak);
        double overlap = -0.2 * r * u(rng), maxOverlap = 0.0;
        if (kind == kWallLoading) overlap = peak * (1.0 + 0.2 * u(rng)), maxOverlap = peak;
        if (kind == kWallUnloading)
            overlap = residual + (peak - residual) * (0.01 + 0.98 * u(rng)), maxOverlap = peak;
        if (kind == kWallBelowResidual)
            overlap = residual * (0.01 + 0.98 * u(rng)), maxOverlap = peak;
        Vec3 p;
        if (wall.plane != 0.0) {
            p = Vec3(1e-3 * sym(rng), 1e-3 * sym(rng), wall.pz + wall.nz * (r - overlap));
        } else {
            const double phi = 2.0 * kPi * u(rng), rho = wall.radius - r + overlap;
            double z = wall.zMax * u(rng);
            if (e % 41 == 2 || e % 41 == 6)  // beside the die: no contact
                z = e % 41 == 2 ? wall.zMin - 1e-4 : wall.zMax + 1e-4;
            p = Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
        }
        for (int d = 0; d < 3; ++d) {
            b.x.push_back(p[d]);
            b.v.push_back(0.05 * sym(rng));
            b.w.push_back(50.0 * sym(rng));
        }
        b.radius.push_back(r);
        b.particle.push_back(e);
        b.wall.push_back(wl);
        b.kind.push_back(kind);
        b.apart.push_back(kind == kWallApart ||
                          (wall.plane == 0.0 && (e % 41 == 2 || e % 41 == 6)));
        const double scale = e % 3 == 0 ? 0.0 : (e % 3 == 1 ? 1e-8 : 1e-4);
        for (int d = 0; d < 3; ++d) b.history.push_back(scale * sym(rng));
        b.history.push_back(maxOverlap);
    }
    return b;
}

/// wallContact (engine/contact.h) on entry e of the batch, and the status the kernel should report:
/// 0 for a disabled wall, 1 for an entry placed apart from its wall, 2 touching.
struct WallReference {
    double status = 0.0;
    Vec3 force = Vec3::Zero(), axis = Vec3::Zero();
    double normal = 0.0, stiffness = 0.0;
    Vec3 xi = Vec3::Zero();
    double maxOverlap = 0.0;
};

WallReference wallReference(const WallBatch& b, const ScalarWalls& scalar, int e) {
    WallReference out;
    const Wall& w = scalar.walls[b.wall[e]];
    if (!w.enabled) return out;
    out.status = b.apart[e] ? 1.0 : 2.0;
    ContactHistory h{Vec3(&b.history[4 * e]), b.history[4 * e + 3]};
    const ContactResult r = wallContact(scalar.model, w, scalar.particles, b.particle[e], kDt, h);
    out.force = r.force;
    out.axis = r.torqueAxis;
    out.normal = r.normalForce;
    out.stiffness = r.stiffness;
    out.xi = h.tangential;
    out.maxOverlap = h.maxOverlap;
    return out;
}

}  // namespace

// The wall kernel against wallContact's geometry and law, entry by entry, bit for bit: planes
// with Eq. 1 and a linear law, a moving punch, the die cylinder (inside it, beside its extent),
// a disabled wall, every plastic case.
TEST(WallKernel, GivesTheScalarPathsBits) {
    const int n = 4 * kWallCases * 30 + 3;
    WallBatch b = makeWallBatch(n);
    // Entry 2: a particle on the axis of a die narrower than itself (no radial direction, n = x̂).
    WallLaneParams narrow = b.walls[2];
    narrow.radius = 0.1e-3;
    b.walls.push_back(narrow);
    b.x[6] = b.x[7] = 0.0, b.x[8] = 1e-3;
    b.wall[2] = 4;
    b.apart[2] = false;
    const ScalarWalls scalar(b);
    const int begin = 2, end = n;  // a range off the vector width, not from entry 0
    WallKernelOutput o;
    o.resize(end - begin);
    const int touching = kernelsFor(KernelIsa::kGeneric).wallContacts(b.input(), o, begin, end);
    int t = 0;
    std::vector<int> seen(kWallCases, 0);
    int disabled = 0, beside = 0;
    for (int e = begin; e < end; ++e) {
        const WallReference ref = wallReference(b, scalar, e);
        ASSERT_EQ(o.status[e - begin], ref.status) << e;
        disabled += b.walls[b.wall[e]].enabled == 0.0;
        if (ref.status != 2.0) {
            beside += b.wall[e] == 2 && b.kind[e] != kWallApart;
            continue;
        }
        ++seen[b.kind[e]];
        ASSERT_LT(t, touching);
        EXPECT_EQ(o.touchingEntry[t], e);
        EXPECT_TRUE(same(o.fx[t], ref.force.x()) && same(o.fy[t], ref.force.y()) &&
                    same(o.fz[t], ref.force.z()))
            << e << ": " << o.fx[t] << " vs " << ref.force.x();
        EXPECT_TRUE(same(o.ax[t], ref.axis.x()) && same(o.ay[t], ref.axis.y()) &&
                    same(o.az[t], ref.axis.z()))
            << e;
        EXPECT_TRUE(same(o.normal[t], ref.normal)) << e;
        EXPECT_TRUE(same(o.stiffness[t], ref.stiffness)) << e;
        EXPECT_TRUE(same(o.xi0[t], ref.xi.x()) && same(o.xi1[t], ref.xi.y()) &&
                    same(o.xi2[t], ref.xi.z()))
            << e;
        EXPECT_TRUE(same(o.maxOverlap[t], ref.maxOverlap)) << e;
        ++t;
    }
    EXPECT_EQ(t, touching);
    for (int kind : {kWallLoading, kWallUnloading, kWallBelowResidual})
        EXPECT_GE(seen[kind], 60) << "case " << kind;
    EXPECT_GT(disabled, 50) << "the batch should list a disabled wall";
    EXPECT_GE(beside, 2) << "and die entries beside the die's extent";
    EXPECT_EQ(o.status[0], 2.0) << "the particle on the narrow die's axis should touch it";
}

// Any range of entries gives the whole list's results for them, on every variant.
TEST(WallKernel, EveryRangeGivesTheWholeListsResults) {
    const int n = 4 * kWallCases * 30 + 3;
    const WallBatch b = makeWallBatch(n);
    auto evaluate = [&](KernelIsa isa, int begin, int end) {
        WallKernelOutput o;
        o.resize(end - begin);
        const int touching = kernelsFor(isa).wallContacts(b.input(), o, begin, end);
        return std::pair{o, touching};
    };
    for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
        if (!kernelIsaAvailable(isa)) continue;
        const auto [whole, wholeTouching] = evaluate(isa, 0, n);
        for (int end = 1; end <= 40; ++end) {
            const auto [part, touching] = evaluate(isa, 0, end);
            ASSERT_EQ(touching, std::count(whole.status.begin(), whole.status.begin() + end, 2.0));
            auto prefix = [&](const WallKernelOutput& o, int entries, int touches) {
                std::vector<double> all(o.status.begin(), o.status.begin() + entries);
                for (int t = 0; t < touches; ++t) all.push_back(o.touchingEntry[t]);
                for (const std::vector<double>* v :
                     {&o.fx, &o.fy, &o.fz, &o.ax, &o.ay, &o.az, &o.normal, &o.stiffness, &o.xi0,
                      &o.xi1, &o.xi2, &o.maxOverlap})
                    all.insert(all.end(), v->begin(), v->begin() + touches);
                return all;
            };
            EXPECT_TRUE(bitwiseEqual(prefix(part, end, touching), prefix(whole, end, touching)))
                << static_cast<int>(isa) << " entries 0–" << end;
        }
    }
}

// Every variant the processor runs gives the generic loop's bits, for a range off the vector
// width and one shorter than a vector.
TEST(WallKernel, EveryInstructionSetGivesTheSameBits) {
    const int n = 4 * kWallCases * 30 + 3;
    const WallBatch b = makeWallBatch(n);
    for (const int end : {n, 10}) {
        auto flatten = [&](KernelIsa isa) {
            WallKernelOutput o;
            o.resize(end - 1);
            const int touching = kernelsFor(isa).wallContacts(b.input(), o, 1, end);
            std::vector<double> all(o.status.begin(), o.status.end());
            for (int t = 0; t < touching; ++t) all.push_back(o.touchingEntry[t]);
            for (const std::vector<double>* v :
                 {&o.fx, &o.fy, &o.fz, &o.ax, &o.ay, &o.az, &o.normal, &o.stiffness, &o.xi0, &o.xi1,
                  &o.xi2, &o.maxOverlap})
                all.insert(all.end(), v->begin(), v->begin() + touching);
            return all;
        };
        const std::vector<double> reference = flatten(KernelIsa::kGeneric);
        int variants = 0;
        for (KernelIsa isa : {KernelIsa::kAvx2, KernelIsa::kAvx512}) {
            if (!kernelIsaAvailable(isa)) continue;
            ++variants;
            EXPECT_TRUE(bitwiseEqual(flatten(isa), reference))
                << static_cast<int>(isa) << " end " << end;
        }
        if (variants == 0) GTEST_SKIP() << "this processor runs the generic loop only";
    }
}

// The wall kernel's memo of exp(a·δ_max) (ExpMemo, engine/kernels/kernels.h): empty, filled by the
// step before, or holding other entries' values (as after a list rebuild), it gives the results
// without a memo bit for bit on every variant; entries unloading against a wall with Eq. 1 leave
// a·δ_max and libm's exp of it there, the others (loading, apart, a linear law, a disabled wall)
// nothing; and the kernel does read it: a value planted for one entry changes that entry's force
// alone.
TEST(WallKernel, TheExpMemoGivesLibmsBitsAndIsRead) {
    const int n = 4 * kWallCases * 30 + 3;
    const WallBatch b = makeWallBatch(n);
    const ScalarWalls scalar(b);
    std::vector<double> argument(n), value(n);
    auto evaluate = [&](KernelIsa isa, bool memo) {
        WallKernelOutput o;
        o.resize(n);
        WallKernelInput in = b.input();
        if (memo) in.expMemo = {argument.data(), value.data()};
        const int touching = kernelsFor(isa).wallContacts(in, o, 0, n);
        return std::pair{o, touching};
    };
    auto flatten = [&](const std::pair<WallKernelOutput, int>& r) {
        const WallKernelOutput& o = r.first;
        std::vector<double> all(o.status.begin(), o.status.begin() + n);
        for (const std::vector<double>* v : {&o.fx, &o.fy, &o.fz, &o.ax, &o.ay, &o.az, &o.normal,
                                             &o.stiffness, &o.xi0, &o.xi1, &o.xi2, &o.maxOverlap})
            all.insert(all.end(), v->begin(), v->begin() + r.second);
        return all;
    };
    for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
        if (!kernelIsaAvailable(isa)) continue;
        const auto plain = evaluate(isa, false);
        const std::vector<double> reference = flatten(plain);
        std::fill(argument.begin(), argument.end(), std::numeric_limits<double>::quiet_NaN());
        EXPECT_TRUE(bitwiseEqual(flatten(evaluate(isa, true)), reference)) << "empty memo";
        int unloading = 0, planted = -1;
        for (int e = 0; e < n; ++e) {
            const WallLaneParams& w = b.walls[b.wall[e]];
            if (wallReference(b, scalar, e).status == 2.0 && w.law.A != 0.0 &&
                (b.kind[e] == kWallUnloading || b.kind[e] == kWallBelowResidual)) {
                ++unloading;
                if (planted < 0 && b.kind[e] == kWallUnloading) planted = e;
                EXPECT_TRUE(same(argument[e], w.law.a * b.history[4 * e + 3])) << e;
                EXPECT_TRUE(same(value[e], std::exp(argument[e]))) << e;
            } else {
                EXPECT_TRUE(std::isnan(argument[e])) << e << ": no second exponential";
            }
        }
        EXPECT_GE(unloading, 40);
        EXPECT_TRUE(bitwiseEqual(flatten(evaluate(isa, true)), reference)) << "filled memo";
        std::rotate(argument.begin(), argument.begin() + 1, argument.end());
        std::rotate(value.begin(), value.begin() + 1, value.end());
        EXPECT_TRUE(bitwiseEqual(flatten(evaluate(isa, true)), reference)) << "other entries' memo";
        std::rotate(argument.rbegin(), argument.rbegin() + 1, argument.rend());
        std::rotate(value.rbegin(), value.rbegin() + 1, value.rend());
        ASSERT_GE(planted, 0);
        value[planted] *= 1.5;
        const auto r = evaluate(isa, true);
        ASSERT_EQ(r.second, plain.second);
        for (int t = 0; t < r.second; ++t)
            EXPECT_EQ(same(r.first.fx[t], plain.first.fx[t]), r.first.touchingEntry[t] != planted)
                << "entry " << r.first.touchingEntry[t] << ", planted in entry " << planted;
    }
}
