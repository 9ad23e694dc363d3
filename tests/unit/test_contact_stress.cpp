// tests/unit/test_contact_stress.cpp — the contact network and what it means per particle and per
// punch face (docs/model.md §14): a sphere squeezed between two plates and a pressed pair against
// the Love–Weber stress worked out by hand, the invariants of a uniaxial stress, and the punch
// pressure's rings and contact-patch map against the force put in.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/contact_stress.h"
#include "analysis/punch_pressure.h"
#include "engine/contact_network.h"
#include "engine/engine.h"
#include "model/contact_law.h"
#include "support/scenes.h"

using namespace tabletsim;
using namespace tabletsim::testing;

namespace {

const ContactLaw kEq1{900.0, 60000.0, 0.00032, 0.1};

/// f(δ) of Eq. 1 on loading [N].
double eq1(double overlap) {
    return kEq1.k * overlap + kEq1.A * (std::exp(kEq1.a * overlap) - 1.0);
}

/// The contact network of a hand-built state under Eq. 1 with plastic unloading and friction 0.3,
/// after initialize() (forces at the state, histories untouched).
ContactNetwork networkOf(State& s) {
    const Model model =
        resolveModel(modelWith(kEq1, Unloading::kPlastic, 0.3), s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    return contactNetwork(model, s);
}

}  // namespace

TEST(ContactStress, SphereBetweenTwoPlatesCarriesTheAnalyticAxialStress) {
    // A pellet of radius R overlapping a lower plate (z = 0) and an upper plate by δ each: two
    // wall contacts of f(δ), the contact points R − δ above and below the centre, so
    // σ_zz = −2·(R − δ)·f(δ)/v and every other component is 0.
    const double r = kPelletRadius, delta = 2e-6;
    State s;
    s.particles.add(0, Vec3(0, 0, r - delta), r, kPelletDensity, 0);
    s.walls.push_back(plane(Vec3::Zero(), Vec3::UnitZ()));
    s.walls.push_back(plane(Vec3(0, 0, 2 * (r - delta)), -Vec3::UnitZ()));
    const ContactNetwork net = networkOf(s);
    ASSERT_EQ(net.contacts.size(), 2u);
    for (const ContactForce& c : net.contacts) {
        EXPECT_EQ(c.idB, -1);
        EXPECT_NEAR(c.normalForce, eq1(delta), 1e-12 * eq1(delta));
        EXPECT_NEAR(c.overlap, delta, 1e-15);
        EXPECT_NEAR(std::abs(c.point.z() - s.particles.position(2, 0)), r - delta, 1e-15);
        EXPECT_LT(c.tangentialForce.norm(), 1e-15);
    }
    const ParticleStress ps = particleStress(s.particles, net);
    const double v = sphereVolume(r);
    const double szz = -2.0 * (r - delta) * eq1(delta) / v;
    EXPECT_NEAR(ps.stress[0](2, 2), szz, 1e-12 * std::abs(szz));
    EXPECT_NEAR(ps.stress[0].norm() - std::abs(ps.stress[0](2, 2)), 0.0, 1e-9 * std::abs(szz));
    EXPECT_NEAR(ps.forceSum[0], 2.0 * eq1(delta), 1e-12 * eq1(delta));
    // Uniaxial: p = |σ_zz|/3 in compression, von Mises = |σ_zz|.
    EXPECT_NEAR(pressure(ps.stress[0]), -szz / 3.0, 1e-12 * std::abs(szz));
    EXPECT_NEAR(vonMises(ps.stress[0]), -szz, 1e-12 * std::abs(szz));
}

TEST(ContactStress, PressedPairSharesOneContactPointAndEqualStresses) {
    // Two equal pellets overlapping by δ along x: one contact at the midpoint, f(δ) repulsive;
    // each pellet's σ_xx = −(R − δ/2)·f(δ)/v.
    const double r = kPelletRadius, delta = 3e-6;
    State s;
    s.particles.add(7, Vec3(-(r - delta / 2), 0, 0), r, kPelletDensity, 0);
    s.particles.add(3, Vec3(r - delta / 2, 0, 0), r, kPelletDensity, 0);
    const ContactNetwork net = networkOf(s);
    ASSERT_EQ(net.contacts.size(), 1u);
    const ContactForce& c = net.contacts[0];
    EXPECT_EQ(c.idA, 3);  // the lower id, whatever the storage order
    EXPECT_EQ(c.idB, 7);
    EXPECT_NEAR(c.point.norm(), 0.0, 1e-15);
    EXPECT_NEAR(c.normalForce, eq1(delta), 1e-12 * eq1(delta));
    EXPECT_NEAR(c.normal.x(), -1.0, 1e-15);  // from id 3 (at +x) towards id 7
    const ParticleStress ps = particleStress(s.particles, net);
    const double sxx = -(r - delta / 2) * eq1(delta) / sphereVolume(r);
    for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(ps.stress[i](0, 0), sxx, 1e-12 * std::abs(sxx));
        EXPECT_NEAR(ps.forceSum[i], eq1(delta), 1e-12 * eq1(delta));
    }
}

TEST(PunchPressure, RingsAndPatchMapCarryTheForcePutIn) {
    // Two contacts on wall 1 and one on another wall, in a 9 mm face: the rings hold each force
    // over its ring's area, the map integrates to their sum and is zero away from the patches.
    const double faceRadius = 4.5e-3, rp = 0.5e-3, delta = 80e-6;
    const double a = std::sqrt(delta * (2 * rp - delta));  // ≈ 0.27 mm, ~2 pixels
    ContactNetwork net;
    auto contact = [&](ParticleId id, int wall, double x, double y, double force) {
        ContactForce c;
        c.idA = id;
        c.wall = wall;
        c.point = Vec3(x, y, 0);
        c.overlap = delta;
        c.normalForce = force;
        net.contacts.push_back(c);
    };
    contact(0, 1, 1.0e-3, 0.0, 2.0);      // ring 2 of 10 (0.9–1.35 mm)
    contact(1, 1, 0.0, -4.0e-3, 3.0);     // ring 8 (3.6–4.05 mm)
    contact(2, 0, 0.0, 0.0, 100.0);       // another wall
    contact(3, 1, 2.0e-3, 2.0e-3, -1.0);  // pulling: no pressure
    const std::vector<double> radii(4, rp);
    const PunchPressure pp = punchPressure(net, 1, faceRadius, radii, 10, 64);
    EXPECT_DOUBLE_EQ(pp.force, 5.0);
    auto ringArea = [&](int k) {
        return kPi * (std::pow(pp.ringEdge[k + 1], 2) - std::pow(pp.ringEdge[k], 2));
    };
    for (int k = 0; k < 10; ++k) {
        const double expected = k == 2 ? 2.0 / ringArea(2) : k == 8 ? 3.0 / ringArea(8) : 0.0;
        EXPECT_NEAR(pp.ringPressure[k], expected, 1e-9 * (expected + 1.0)) << "ring " << k;
    }
    double integral = 0.0;
    const double h = pp.pixelSize;
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i) {
            const double value = pp.map[j * 64 + i];
            integral += value * h * h;
            const double x = -faceRadius + (i + 0.5) * h, y = -faceRadius + (j + 0.5) * h;
            const double nearest = std::min(std::hypot(x - 1.0e-3, y), std::hypot(x, y + 4.0e-3));
            // A pixel holds pressure only where a patch reaches into it.
            if (nearest > a + h) EXPECT_EQ(value, 0.0) << i << ", " << j;
        }
    EXPECT_NEAR(integral, 5.0, 1e-12);
    // Inside a patch the pressure is f/(πa²) up to the sampling of the patch (~190 points): the
    // pixel at x 0.98–1.13 mm, y 0–0.14 mm lies wholly inside the first one.
    const int ic = static_cast<int>((1.0e-3 + faceRadius) / h), jc = 32;
    EXPECT_NEAR(pp.map[jc * 64 + ic], 2.0 / (kPi * a * a), 0.05 * 2.0 / (kPi * a * a));
}
