// tests/unit/test_tablet_strength.cpp — what the breaking test measures (Fell–Newton, the inertial
// number, pieces of the bond graph, the tablet's shape) and the die-wall friction the ejection
// works against.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/tablet_strength.h"
#include "support/scenes.h"

using namespace tabletsim;
using namespace tabletsim::testing;

// Eq. 7, σ_t = 2F/(πDt): a 53 N break of the paper's 9 mm × 3.17 mm tablet, and the formula's
// scaling (linear in F, inverse in D and t).
TEST(TabletStrength, FellNewtonOnAKnownForce) {
    const double F = 53.0, D = 9e-3, t = 3.17e-3;
    const double sigma = tensileStrength(F, D, t);
    EXPECT_NEAR(sigma, 106.0 / (3.14159265358979323846 * 9e-3 * 3.17e-3), 1e-9 * sigma);
    EXPECT_NEAR(sigma / 1e6, 1.1827, 1e-4);  // MPa, by hand: 106 / 8.9629e-5 m²
    EXPECT_DOUBLE_EQ(tensileStrength(2 * F, D, t), 2 * sigma);
    EXPECT_DOUBLE_EQ(tensileStrength(F, 2 * D, t), 0.5 * sigma);
    EXPECT_DOUBLE_EQ(tensileStrength(F, D, 2 * t), 0.5 * sigma);
}

// Eq. 8, I = γ̇·d·√(ρ/P).
TEST(TabletStrength, InertialNumberIsTheFormula) {
    const double rate = 1.0, d = 1e-3, rho = 1600.0, P = 1e5;
    EXPECT_NEAR(inertialNumber(rate, d, rho, P), 1e-3 * std::sqrt(0.016), 1e-18);
    EXPECT_NEAR(inertialNumber(2 * rate, d, rho, 4 * P), inertialNumber(rate, d, rho, P), 1e-18);
}

namespace {

/// Particles along x, 2r apart (touching exactly at the contact point is "apart"), bonded in the
/// given id pairs.
State chain(int n, const std::vector<std::pair<int, int>>& bonded, double gap = 1e-9) {
    State s;
    for (int i = 0; i < n; ++i)
        s.particles.add(static_cast<ParticleId>(i), Vec3((2 * kPelletRadius + gap) * i, 0, 0),
                        kPelletRadius, kPelletDensity, 0);
    for (auto [a, b] : bonded) {
        BondShape shape;
        shape.breakForce = 1e-3 * (a + 1);
        s.bonds.add(a, b, shape, 0.0);
    }
    return s;
}

}  // namespace

// Pieces of the bond graph: labels by falling mass, ties by the smallest id, mass shares that add
// up to one; touching pairs join pieces only when asked.
TEST(TabletStrength, PiecesAreTheBondGraphsComponents) {
    State s = chain(7, {{0, 1}, {1, 2}, {4, 5}, {5, 6}, {3, 4}});
    const Pieces pieces = findPieces(s, false);
    ASSERT_EQ(pieces.massFraction.size(), 2u);
    EXPECT_NEAR(pieces.massFraction[0], 4.0 / 7.0, 1e-12);  // ids 3–6
    EXPECT_NEAR(pieces.massFraction[1], 3.0 / 7.0, 1e-12);  // ids 0–2
    for (int i : {3, 4, 5, 6}) EXPECT_EQ(pieces.label[i], 0);
    for (int i : {0, 1, 2}) EXPECT_EQ(pieces.label[i], 1);
    // A broken bond splits its piece; equal pieces are numbered from the smallest id.
    s.bonds.alive[s.bonds.size() - 1] = 0;  // 3–4
    const Pieces split = findPieces(s, false);
    ASSERT_EQ(split.massFraction.size(), 3u);
    EXPECT_EQ(split.label[0], 0);
    EXPECT_EQ(split.label[4], 1);
    EXPECT_EQ(split.label[3], 2);
}

// Thickness along the axis is the spheres' extent; the diameter twice the farthest sphere's far
// side from the axis through the mass centre.
TEST(TabletStrength, ShapeIsTheSpheresExtent) {
    State s;
    const double r = 0.5e-3;
    s.particles.add(0, Vec3(-2e-3, 0, 0), r, kPelletDensity, 0);
    s.particles.add(1, Vec3(2e-3, 0, 1e-3), r, kPelletDensity, 0);
    const TabletShape shape = measureTablet(s.particles, Vec3::UnitZ());
    EXPECT_NEAR(shape.thickness, 1e-3 + 2 * r, 1e-15);
    EXPECT_NEAR(shape.diameter, 2 * (2e-3 + r), 1e-15);
    EXPECT_NEAR(shape.centroid.z(), 0.5e-3, 1e-15);
}

// The plane through the axis cuts the bonds whose ends lie on its two sides.
TEST(TabletStrength, BondStrengthAcrossAPlaneSumsTheCutBonds) {
    State s = chain(4, {{0, 1}, {1, 2}, {2, 3}});
    const double x = 1.5 * (2 * kPelletRadius + 1e-9);  // between ids 1 and 2
    EXPECT_NEAR(bondStrengthAcrossPlane(s, Vec3(x, 0, 0), Vec3::UnitX()), 2e-3, 1e-15);
    EXPECT_NEAR(bondStrengthAcrossPlane(s, Vec3(-1.0, 0, 0), Vec3::UnitX()), 0.0, 1e-15);
}

// The share of a plane's bonds that a crack broke: the plane's bonds are the cut ones (by key),
// a pair broken twice counts once, bonds off the plane count not at all.
TEST(TabletStrength, ShareBrokenCountsThePlanesBondsOnce) {
    State s = chain(5, {{0, 1}, {1, 2}, {3, 2}, {3, 4}});  // 3–2: stored as 2–3
    const double pitch = 2 * kPelletRadius + 1e-9;
    EXPECT_EQ(bondsAcrossPlane(s, Vec3(1.5 * pitch, 0, 0), Vec3::UnitX()),
              (std::vector<std::uint64_t>{pairKey(1, 2)}));
    EXPECT_EQ(bondsAcrossPlane(s, Vec3(2.5 * pitch, 0, 0), Vec3::UnitX()),
              (std::vector<std::uint64_t>{pairKey(2, 3)}));
    EXPECT_TRUE(bondsAcrossPlane(s, Vec3(2.5 * pitch, 1e-3, 0), Vec3::UnitY()).empty());
    const std::vector<std::uint64_t> wide = {pairKey(1, 2), pairKey(2, 3)};
    auto broken = [](int a, int b) {
        return BrokenBond{0.0, static_cast<ParticleId>(a), static_cast<ParticleId>(b), Vec3::Zero(),
                          1e-3};
    };
    EXPECT_EQ(shareBroken(wide, {}), 0.0);
    using Log = std::vector<BrokenBond>;
    EXPECT_EQ(shareBroken(wide, Log{broken(0, 1), broken(3, 4)}), 0.0);
    EXPECT_EQ(shareBroken(wide, Log{broken(1, 2), broken(0, 1), broken(1, 2)}), 0.5);
    EXPECT_EQ(shareBroken(wide, Log{broken(2, 3), broken(1, 2)}), 1.0);
    EXPECT_EQ(shareBroken({}, Log{broken(2, 3)}), 0.0);
}

// One pellet pressed against the die wall by a plane and pushed up it by the lower punch: once it
// slides, the die's axial force is μ times its normal force (Coulomb, docs/model.md §3) — what
// the ejection force is made of.
TEST(TabletStrength, APelletPushedAlongTheDieWallNeedsMuTimesN) {
    const double mu = 0.3, R = 2.5e-3, r = kPelletRadius, overlap = 5e-6;
    Model model = modelWith(ContactLaw{20.7, 20000.0, 0.003105, 0.1}, Unloading::kPlastic, mu);
    State s;
    Wall die;
    die.kind = Wall::Kind::kCylinder;
    die.name = "die";
    die.radius = R;
    const double x = R - r + overlap;  // pressed into the die wall by `overlap`
    s.walls.push_back(die);
    // The plane presses as hard from the other side (the same overlap).
    s.walls.push_back(plane(Vec3(x - r + overlap, 0, 0), Vec3::UnitX()));
    Wall punch = plane(Vec3(0, 0, 1e-3 - r), Vec3::UnitZ());
    const double speed = 0.01;  // [m/s]
    punch.motion.kind = WallMotion::Kind::kLinear;
    punch.motion.start = 1e-3 - r - 1e-7;
    punch.motion.turn = punch.motion.start + 1.0;
    punch.motion.t0 = 0.0;
    punch.motion.halfPeriod = 1.0 / speed;
    s.walls.push_back(punch);
    s.particles.add(0, Vec3(x, 0, 1e-3), r, kPelletDensity, 0);
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    int sliding = 0;
    while (s.time < 0.02) {
        step(model, s, ws);
        const Wall& w = s.walls[0];
        if (s.time < 0.01 || s.particles.velocity(2, 0) < 0.5 * speed) continue;
        ++sliding;
        ASSERT_GT(w.normalForce, 0.0);
        EXPECT_NEAR(std::abs(w.force.z()), mu * w.normalForce, 1e-9 * w.normalForce);
    }
    EXPECT_GT(sliding, 1000);
}

// The ejection's and the platen's strokes: start → turn in `halfPeriod` seconds, at constant speed
// or along a half cosine (at rest at both ends), then held at turn.
TEST(TabletStrength, StrokesMoveFromStartToTurnAndStay) {
    WallMotion m;
    m.start = 1e-3;
    m.turn = 8e-3;
    m.t0 = 2.0;
    m.halfPeriod = 0.1;
    m.kind = WallMotion::Kind::kLinear;
    EXPECT_DOUBLE_EQ(m.position(2.0), 1e-3);
    EXPECT_NEAR(m.position(2.05), 4.5e-3, 1e-15);
    EXPECT_NEAR(m.speed(2.05), 0.07, 1e-12);
    EXPECT_DOUBLE_EQ(m.position(3.0), 8e-3);
    EXPECT_EQ(m.speed(3.0), 0.0);
    m.kind = WallMotion::Kind::kCosine;
    EXPECT_NEAR(m.position(2.05), 4.5e-3, 1e-15);
    EXPECT_NEAR(m.speed(2.05), 0.07 * 3.14159265358979323846 / 2, 1e-12);  // peak = π/2 × mean
    EXPECT_NEAR(m.speed(2.0), 0.0, 1e-15);
    EXPECT_DOUBLE_EQ(m.position(3.0), 8e-3);
}
