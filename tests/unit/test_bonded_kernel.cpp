// tests/unit/test_bonded_kernel.cpp — the vector kernel of bonded pairs (engine/kernels/): the
// generic loop gives the scalar path's bits (bondedPairForce, engine/contact.h) and the bond law's
// force, stiffness and re-forming test (bond_law.h) on every branch, and every instruction-set
// variant gives the generic loop's bits. The engine-level check against the scalar reference loop
// is Determinism.BondedCompactionIsTheSameOnOneAndTwoThreads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "engine/contact.h"
#include "engine/kernels/kernels.h"
#include "model/bond_law.h"
#include "model/time_step.h"
#include "support/scenes.h"

using namespace tabletsim;

namespace {

const ContactLaw kLaw{900.0, 60000.0, 0.00032, 0.1};
constexpr double kReformLimit = 1.05;  // B_lim of Eq. 4
constexpr double kMu = 0.3, kDt = 2e-7;

/// The bond law's constants of the batch.
BondParams bondParams(BondRepulsion repulsion = BondRepulsion::kElastic) {
    BondParams params;
    params.reformLimit = kReformLimit;
    params.dampingRatio = 0.1;
    params.repulsion = repulsion;
    return params;
}

/// Where a pair's centre distance r lies against its bond.
enum Branch {
    kInsideForming,    ///< r ≤ R_f: the collision force
    kSmoothedPressed,  ///< R_f < r ≤ R_r
    kSmoothedPulled,   ///< R_r < r < R_r + w
    kPulledTouching,   ///< R_r + w ≤ r < S: full tension, friction on
    kPulledApart,      ///< r ≥ S: no friction
    kBreaking,         ///< pulled with F_BMax = 0
    kNoSmoothing,      ///< k_rel = 0 (w = 0), pressed
    kBranches
};

/// A batch of independent pairs (particles 2c, 2c + 1) spread over every branch, with random
/// velocities, spins and tangential histories (zero, small, or large enough to slip).
struct Batch {
    std::vector<int> pair, first, second, bond;
    std::vector<double> x, v, w, radius, mass, rf, rr, breakForce, history;
    std::vector<Branch> branch;
    BondRepulsion repulsion = BondRepulsion::kElastic;
    BondedKernelInput input() const {
        return {pair.data(),
                {first.data(), second.data(), x.data(), v.data(), w.data(), radius.data(),
                 mass.data(), history.data()},
                bond.data(),
                rf.data(),
                rr.data(),
                breakForce.data(),
                kLaw,
                bondParams(repulsion),
                kMu,
                kDt};
    }
    /// The batch's particles as the scalar path reads them.
    ParticleStore particles() const {
        return tabletsim::testing::batchParticles(x, v, w, radius, mass);
    }
};

Batch makeBatch(int pairs) {
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> u(0.0, 1.0), sym(-1.0, 1.0);
    Batch b;
    b.rf.resize(pairs);
    b.rr.resize(pairs);
    b.breakForce.resize(pairs);
    for (int c = 0; c < pairs; ++c) {
        const Branch br = static_cast<Branch>(c % kBranches);
        const double ri = 0.35e-3 + 0.15e-3 * u(rng), rj = 0.35e-3 + 0.15e-3 * u(rng);
        const double S = ri + rj;
        const double rf = S * (1.0 - 0.01 - 0.03 * u(rng));
        const double rr = rf + (S - rf) * (br == kNoSmoothing ? 0.0 : 0.3), width = rr - rf;
        const double inside = 0.01 + 0.98 * u(rng);
        double r = rf - 0.5 * (S - rf) * inside;  // kInsideForming, kNoSmoothing
        if (br == kSmoothedPressed) r = rf + width * inside;
        if (br == kSmoothedPulled || br == kBreaking) r = rr + width * inside;
        if (br == kPulledTouching) r = rr + width + (S - rr - width) * inside;
        if (br == kPulledApart) r = S + 0.5 * width * inside;
        Vec3 dir(sym(rng), sym(rng), sym(rng));
        dir.normalize();
        const Vec3 xi(sym(rng), sym(rng), sym(rng));
        for (const Vec3& p : {xi, Vec3(xi + r * dir)})
            for (int d = 0; d < 3; ++d) {
                b.x.push_back(p[d]);
                b.v.push_back(0.05 * sym(rng));
                b.w.push_back(50.0 * sym(rng));
            }
        for (double rad : {ri, rj}) {
            b.radius.push_back(rad);
            b.mass.push_back(1530.0 * 4.0 / 3.0 * kPi * rad * rad * rad);
        }
        const int bond = pairs - 1 - c;  // bonds stored in another order than pairs
        b.rf[bond] = rf;
        b.rr[bond] = rr;
        b.breakForce[bond] = br == kBreaking ? 0.0 : 1e3;
        b.pair.push_back(c);
        b.first.push_back(2 * c);
        b.second.push_back(2 * c + 1);
        b.bond.push_back(bond);
        b.branch.push_back(br);
        // ξ zero, small (sticks) or large (slips); then δ_max, unused by bonds.
        const double scale = c % 3 == 0 ? 0.0 : (c % 3 == 1 ? 1e-8 : 1e-4);
        for (int d = 0; d < 3; ++d) b.history.push_back(scale * sym(rng));
        b.history.push_back(0.0);
    }
    return b;
}

bool bitwiseEqual(const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::vector<double> flatten(const BondedKernelOutput& o) {
    std::vector<double> all;
    for (const std::vector<double>* v :
         {&o.fx, &o.fy, &o.fz, &o.ax, &o.ay, &o.az, &o.applied, &o.stiffness, &o.mEff, &o.dist,
          &o.xi0, &o.xi1, &o.xi2, &o.broke, &o.reforms})
        all.insert(all.end(), v->begin(), v->end());
    all.push_back(o.minMassPerStiffness);
    return all;
}

/// The time-step rule's least m_eff/k_eff over entries [begin, end) of the kernel's results, as
/// the scalar path's StepLimitMinimum takes it contact by contact.
double leastMassPerStiffness(const BondedKernelOutput& o, int begin, int end) {
    StepLimitMinimum limit;
    for (int e = begin; e < end; ++e) limit.add(o.mEff[e], o.stiffness[e]);
    return limit.massPerStiffness;
}

bool same(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

BondedKernelOutput run(KernelIsa isa, const Batch& b, int begin, int end) {
    BondedKernelOutput out;
    out.resize(static_cast<int>(b.pair.size()));
    kernelsFor(isa).bondedPairs(b.input(), out, begin, end);
    return out;
}

}  // namespace

// The generic loop against bond_law.h's bondForce and bondReforms, branch by branch, bit for bit; a
// broken bond carries nothing and keeps its ξ, a pair apart has no friction and forgets ξ.
TEST(BondedKernel, GivesTheBondLawOnEveryBranch) {
    const int n = 7 * 40 + 3;  // not a multiple of any vector width
    const Batch b = makeBatch(n);
    const BondedKernelOutput o = run(KernelIsa::kGeneric, b, 0, n);
    std::vector<int> seen(kBranches, 0);
    int slipping = 0, sticking = 0, reforming = 0, keeping = 0;
    StepLimitMinimum limit;  // the scalar path's step limit, contact by contact
    for (int c = 0; c < n; ++c) {
        const int bond = b.bond[c];
        const double S = b.radius[2 * c] + b.radius[2 * c + 1];
        const BondShape shape{b.rf[bond], b.rr[bond], 0.0, b.breakForce[bond]};
        const BondForce expected = bondForce(kLaw, S, shape, o.dist[c]);
        EXPECT_EQ(o.stiffness[c], expected.stiffness) << c;
        const double mi = b.mass[2 * c], mj = b.mass[2 * c + 1];
        EXPECT_TRUE(same(o.mEff[c], effectiveMass(mi, mj))) << c;
        limit.add(effectiveMass(mi, mj), expected.stiffness);
        const bool broke = b.branch[c] == kBreaking;
        EXPECT_EQ(o.broke[c], broke ? 1.0 : 0.0) << c;
        const bool reforms = !broke && bondReforms(bondParams(), b.rf[bond], S, o.dist[c]);
        EXPECT_EQ(o.reforms[c], reforms ? 1.0 : 0.0) << c;
        (reforms ? reforming : keeping) += 1;
        if (broke) {
            EXPECT_EQ(o.applied[c], 0.0);
            EXPECT_EQ(o.fx[c], 0.0);
            EXPECT_EQ(o.xi0[c], b.history[4 * c]);
        } else {
            EXPECT_EQ(o.applied[c], expected.force) << c;
        }
        if (b.branch[c] == kPulledApart) {
            EXPECT_EQ(o.xi0[c], 0.0);
            EXPECT_EQ(o.ax[c], 0.0);
        }
        // The branch the distance says (measured, not assumed from the construction).
        const double r = o.dist[c], rf = b.rf[bond], rr = b.rr[bond], width = rr - rf;
        const bool inBranch = b.branch[c] == kInsideForming || b.branch[c] == kNoSmoothing ? r <= rf
                              : b.branch[c] == kSmoothedPressed ? rf < r && r <= rr
                              : b.branch[c] == kPulledTouching  ? r >= rr + width && r < S
                              : b.branch[c] == kPulledApart     ? r >= S
                                                                : rr < r && r < rr + width;
        seen[b.branch[c]] += inBranch;
        if (!broke && b.branch[c] != kPulledApart) {
            const Vec3 xiNew(o.xi0[c], o.xi1[c], o.xi2[c]);
            const double kt = 2.0 / 7.0 * expected.loadingStiffness;
            const double cap = 0.3 * std::abs(o.applied[c]);
            // |F_t| = |n × F_t| (F_t ⟂ n) = k_t·|ξ| whether the spring sticks (F_t = −k_t·ξ) or
            // slips (ξ rescaled so that it still holds), and never above the cap μ·|F|.
            const double ft = Vec3(o.ax[c], o.ay[c], o.az[c]).norm();
            EXPECT_NEAR(kt * xiNew.norm(), ft, 1e-12 * ft) << c;
            EXPECT_LE(ft, cap * (1.0 + 1e-12)) << c;
            (ft > cap * (1.0 - 1e-12) ? slipping : sticking) += 1;
        }
    }
    EXPECT_TRUE(same(o.minMassPerStiffness, limit.massPerStiffness))
        << o.minMassPerStiffness << " vs " << limit.massPerStiffness;
    for (int br = 0; br < kBranches; ++br)
        EXPECT_EQ(seen[br], (n - br + kBranches - 1) / kBranches) << br;
    EXPECT_GT(slipping, 20) << "the batch should exercise the Coulomb cap";
    EXPECT_GT(sticking, 20) << "and the tangential spring below it";
    EXPECT_GT(reforming, 20) << "the batch should press bonds past Eq. 4's limit";
    EXPECT_GT(keeping, 20) << "and leave others short of it";
}

// The generic loop against the scalar path's bondedPairForce, entry by entry, bit for bit: the
// force, n × F_t, the applied force, the stiffness, the new ξ, the break and re-forming flags.
// Both repulsions of the pressed branch (bonds.repulsion).
TEST(BondedKernel, GivesTheScalarPathsBits) {
    for (BondRepulsion repulsion : {BondRepulsion::kElastic, BondRepulsion::kPlastic}) {
        SCOPED_TRACE(repulsion == BondRepulsion::kPlastic ? "plastic repulsion"
                                                          : "elastic repulsion");
        const int n = 7 * 40 + 3;
        Batch b = makeBatch(n);
        b.repulsion = repulsion;
        const BondedKernelOutput o = run(KernelIsa::kGeneric, b, 0, n);
        const ParticleStore p = b.particles();
        Model model = tabletsim::testing::modelWith(kLaw, Unloading::kPlastic, kMu);
        model.bond = bondParams(repulsion);
        model = resolveModel(model, p, {});
        for (int c = 0; c < n; ++c) {
            const int i = 2 * c, j = 2 * c + 1, bond = b.bond[c];
            const Vec3 d = p.position.col(j) - p.position.col(i);
            const double dist = std::sqrt(d.squaredNorm());
            ContactHistory h{Vec3(&b.history[4 * c]), 0.0};
            const ContactResult r = bondedPairForce(
                model, p, i, j, BondShape{b.rf[bond], b.rr[bond], 0.0, b.breakForce[bond]}, d, dist,
                kDt, h);
            EXPECT_TRUE(same(o.dist[c], dist)) << c;
            EXPECT_TRUE(same(o.fx[c], r.force.x()) && same(o.fy[c], r.force.y()) &&
                        same(o.fz[c], r.force.z()))
                << c;
            EXPECT_TRUE(same(o.ax[c], r.torqueAxis.x()) && same(o.ay[c], r.torqueAxis.y()) &&
                        same(o.az[c], r.torqueAxis.z()))
                << c;
            EXPECT_TRUE(same(o.applied[c], r.normalForce)) << c;
            EXPECT_TRUE(same(o.stiffness[c], r.stiffness)) << c;
            EXPECT_TRUE(same(o.mEff[c], r.effectiveMass)) << c;
            EXPECT_TRUE(same(o.xi0[c], h.tangential.x()) && same(o.xi1[c], h.tangential.y()) &&
                        same(o.xi2[c], h.tangential.z()))
                << c;
            EXPECT_EQ(o.broke[c], r.bondBroke ? 1.0 : 0.0) << c;
            EXPECT_EQ(o.reforms[c], r.bondReforms ? 1.0 : 0.0) << c;
        }
    }
}

// Any range of entries (fewer than a vector, whole vectors, whole vectors and a remainder) gives
// the whole batch's results for them, on every variant: how the loop cuts the entries into
// vectors changes no bit.
TEST(BondedKernel, EveryRangeGivesTheWholeBatchsResults) {
    const int n = 7 * 40 + 3;
    const Batch b = makeBatch(n);
    auto entries = [](const BondedKernelOutput& o, int begin, int end) {
        std::vector<double> all;
        for (const std::vector<double>* v :
             {&o.fx, &o.fy, &o.fz, &o.ax, &o.ay, &o.az, &o.applied, &o.stiffness, &o.mEff, &o.dist,
              &o.xi0, &o.xi1, &o.xi2, &o.broke, &o.reforms})
            all.insert(all.end(), v->begin() + begin, v->begin() + end);
        return all;
    };
    for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
        if (!kernelIsaAvailable(isa)) continue;
        const BondedKernelOutput whole = run(isa, b, 0, n);
        for (int count = 1; count <= 40; ++count) {
            const BondedKernelOutput part = run(isa, b, 7, 7 + count);
            EXPECT_TRUE(bitwiseEqual(entries(part, 7, 7 + count), entries(whole, 7, 7 + count)))
                << static_cast<int>(isa) << " entries 7–" << 7 + count;
            EXPECT_TRUE(same(part.minMassPerStiffness, leastMassPerStiffness(whole, 7, 7 + count)))
                << static_cast<int>(isa) << " entries 7–" << 7 + count;
        }
    }
}

// The step limit leaves out a pair with coincident centres (no normal: the scalar path skips it),
// whatever the kernel computes for it, and is infinite when no entry is left.
TEST(BondedKernel, StepLimitLeavesOutCoincidentCentres) {
    const int n = 7 * 4;
    Batch b = makeBatch(n);
    const BondedKernelOutput before = run(KernelIsa::kGeneric, b, 0, n);
    // The entry that sets the minimum, moved onto its partner.
    int least = 0;
    for (int c = 1; c < n; ++c)
        if (before.mEff[c] / before.stiffness[c] < before.mEff[least] / before.stiffness[least])
            least = c;
    for (int d = 0; d < 3; ++d) b.x[3 * (2 * least + 1) + d] = b.x[3 * (2 * least) + d];
    for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
        if (!kernelIsaAvailable(isa)) continue;
        const BondedKernelOutput o = run(isa, b, 0, n);
        ASSERT_EQ(o.dist[least], 0.0);
        StepLimitMinimum limit;
        for (int c = 0; c < n; ++c)
            if (c != least) limit.add(before.mEff[c], before.stiffness[c]);
        EXPECT_TRUE(same(o.minMassPerStiffness, limit.massPerStiffness))
            << static_cast<int>(isa) << ": " << o.minMassPerStiffness << " vs "
            << limit.massPerStiffness;
        EXPECT_GT(o.minMassPerStiffness, leastMassPerStiffness(before, 0, n));
        EXPECT_EQ(run(isa, b, least, least + 1).minMassPerStiffness,
                  std::numeric_limits<double>::infinity());
    }
}

// Every variant the processor runs gives the generic loop's bits, on the whole batch, on a range
// that starts and ends off the vector width, on whole vectors and on fewer entries than a vector.
TEST(BondedKernel, EveryInstructionSetGivesTheSameBits) {
    const int n = 7 * 40 + 3;
    Batch b = makeBatch(n);
    int variants = 0;
    for (BondRepulsion repulsion : {BondRepulsion::kElastic, BondRepulsion::kPlastic})
        for (const auto [begin, end] : {std::pair{0, n}, {5, n - 6}, {3, 35}, {5, 14}}) {
            b.repulsion = repulsion;
            const std::vector<double> reference = flatten(run(KernelIsa::kGeneric, b, begin, end));
            for (KernelIsa isa : {KernelIsa::kAvx2, KernelIsa::kAvx512}) {
                if (!kernelIsaAvailable(isa)) continue;
                ++variants;
                EXPECT_TRUE(bitwiseEqual(flatten(run(isa, b, begin, end)), reference))
                    << static_cast<int>(isa) << " entries " << begin << "–" << end;
            }
        }
    if (variants == 0) GTEST_SKIP() << "this processor runs the generic loop only";
}
