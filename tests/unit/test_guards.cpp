// tests/unit/test_guards.cpp — each divergence guard fires on a state built to trip it, names the
// particle and the quantity, and stays quiet on a healthy state.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/guards.h"

using namespace tabletsim;

namespace {

/// Two touching spheres (radius 0.4 mm, overlap 0.04 mm = 0.1 R) on a floor, inside a 4 mm die,
/// with their pair in the pair list.
State healthy() {
    State s;
    s.particles.add(7, Vec3(-0.38e-3, 0.0, 0.5e-3), 0.4e-3, 1530.0, 0);
    s.particles.add(9, Vec3(0.38e-3, 0.0, 0.5e-3), 0.4e-3, 1530.0, 0);
    Wall die;
    die.kind = Wall::Kind::kCylinder;
    die.name = "die";
    die.radius = 2e-3;
    die.zMin = 0.0;
    die.zMax = 4e-3;
    Wall floor;
    floor.name = "lower_punch";
    s.walls = {die, floor};
    s.pairs.first = {0};
    s.pairs.second = {1};
    s.pairs.secondId = {9};
    s.pairs.history.resize(1);
    s.pairs.bond = {-1};
    s.time = 0.0123;
    s.steps = 4200;
    return s;
}

const GuardLimits kLimits{1.0, 1e4, 1e-12};

}  // namespace

TEST(Guards, HealthyStatePasses) {
    EXPECT_FALSE(findDivergence(healthy(), kLimits, 1e-9, 1e-9).has_value());
}

TEST(Guards, NonFiniteVelocityNamesTheParticle) {
    State s = healthy();
    s.particles.velocity(2, 1) = std::numeric_limits<double>::quiet_NaN();
    const auto d = findDivergence(s, kLimits, 1e-9, 1e-9);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->quantity, "non-finite state");
    EXPECT_EQ(d->particle, 9);
    EXPECT_NE(d->message.find("particle 9 has a non-finite"), std::string::npos) << d->message;
    EXPECT_NE(d->message.find("t = 0.0123 s (step 4200)"), std::string::npos) << d->message;
    EXPECT_NE(d->message.find("time.stiffness_factor"), std::string::npos) << d->message;
}

TEST(Guards, OverlapBeyondTheLimitIsReportedAtTheLimitNotBelow) {
    State s = healthy();
    // Overlap 0.4 mm − 2·x: at the limit 0.5·R = 0.2 mm the pair passes, just beyond it fails.
    const GuardLimits half{0.5, 1e4, 1e-12};
    s.particles.position(0, 0) = -0.3001e-3;  // overlap 0.1998 mm
    s.particles.position(0, 1) = 0.3001e-3;
    EXPECT_FALSE(findDivergence(s, half, 0.0, 0.0).has_value());
    s.particles.position(0, 0) = -0.2999e-3;  // overlap 0.2002 mm
    s.particles.position(0, 1) = 0.2999e-3;
    const auto d = findDivergence(s, half, 0.0, 0.0);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->quantity, "overlap");
    EXPECT_NE(d->message.find("particles 7 and 9 overlap by 0.5005 of the smaller radius"),
              std::string::npos)
        << d->message;
}

TEST(Guards, ParticleThroughTheFloorOrTheDieWall) {
    State s = healthy();
    s.particles.position(2, 0) = -1e-6;  // centre below the lower punch
    auto d = findDivergence(s, kLimits, 0.0, 0.0);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->quantity, "outside the die");
    EXPECT_NE(d->message.find("particle 7 passed through the lower_punch"), std::string::npos)
        << d->message;
    s = healthy();
    s.particles.position(0, 1) = 2.01e-3;  // centre outside the die's radius
    d = findDivergence(s, kLimits, 0.0, 0.0);
    ASSERT_TRUE(d.has_value());
    EXPECT_NE(d->message.find("particle 9 passed through the die"), std::string::npos)
        << d->message;
    // A disabled wall (the upper punch during the fill) is not a boundary.
    s = healthy();
    s.walls[1].enabled = false;
    s.particles.position(2, 0) = -1e-6;
    EXPECT_FALSE(findDivergence(s, kLimits, 0.0, 0.0).has_value());
}

TEST(Guards, KineticEnergyJumpAboveTheFloor) {
    const State s = healthy();
    // ×1e4 exactly passes, beyond it fails; below the floor nothing is reported; no previous
    // check (−1) never reports.
    EXPECT_FALSE(findDivergence(s, kLimits, 1e-8, 1e-12).has_value());
    const auto d = findDivergence(s, kLimits, 1.01e-8, 1e-12);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->quantity, "kinetic energy");
    EXPECT_FALSE(findDivergence(s, GuardLimits{1.0, 1e4, 1e-6}, 1e-7, 1e-15).has_value());
    EXPECT_FALSE(findDivergence(s, kLimits, 1.0, -1.0).has_value());
}

// A limit is printed as the user gave it (time.energy_jump = 1.0001 is not "×1"), the measured
// values to four digits; the description carries no time-step hint (a file is blamed instead).
TEST(Guards, LimitsArePrintedAsGiven) {
    const State s = healthy();
    const auto o = findDivergence(s, GuardLimits{0.0123456789, 1e4, 0.0}, 0.0, -1.0);
    ASSERT_TRUE(o.has_value());
    EXPECT_NE(o->message.find("(limit 0.0123456789)"), std::string::npos) << o->message;
    const auto d = findDivergence(s, GuardLimits{1.0, 1.0001, 0.0}, 2.5e-3, 1e-3);
    ASSERT_TRUE(d.has_value());
    EXPECT_NE(d->message.find("(more than ×1.0001 between two checks)"), std::string::npos)
        << d->message;
    EXPECT_NE(d->message.find("from 0.001 J to 0.0025 J"), std::string::npos) << d->message;
    EXPECT_EQ(d->description.find("time.stiffness_factor"), std::string::npos) << d->description;
    EXPECT_EQ(d->message.find(d->description), 0u);
}
