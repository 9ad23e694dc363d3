// tests/unit/test_motion.cpp — free fall, Coulomb friction, and a sphere rolling or sliding down an
// incline.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "core/rng.h"
#include "engine/contact.h"
#include "engine/kernels/kernels.h"
#include "support/scenes.h"

using namespace tabletsim;
using namespace tabletsim::testing;

namespace {
const ContactLaw kPaper{900.0, 60000.0, 0.00032, 0.1};
constexpr double g = 9.81;
}  // namespace

// Velocity Verlet integrates a constant force exactly: x0 + v0·t + ½·g·t².
TEST(Motion, FreeFallIsExact) {
    Model model = modelWith(kPaper, Unloading::kPlastic, 0.3, g);
    State s;
    const Vec3 x0(1e-3, -2e-3, 0.05), v0(0.1, 0.0, 0.3);
    s.particles.add(0, x0, kPelletRadius, kPelletDensity, 0);
    s.particles.velocity.col(0) = v0;
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    for (int k = 0; k < 20000; ++k) step(model, s, ws);
    const double t = s.time;
    const Vec3 expected = x0 + v0 * t + 0.5 * t * t * Vec3(0, 0, -g);
    EXPECT_GT(t, 0.005);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.particles.position(c, 0), expected[c], 1e-12);
    EXPECT_NEAR(s.particles.velocity(2, 0), v0.z() - g * t, 1e-12);
}

// Cundall–Strack: below the cap F_t = −k_t·ξ (stick); above it |F_t| = μ|F_n| with ξ rescaled.
TEST(Friction, StickThenSlipAtTheCoulombCap) {
    const Vec3 n = Vec3::UnitZ();
    Vec3 xi = Vec3::Zero();
    const double kt = 1000.0, mu = 0.3, fn = 0.01, dt = 1e-6;
    const Vec3 vt(1e-3, 0, 0);
    Vec3 f = tangentialForce(xi, n, vt, dt, kt, mu, fn);
    EXPECT_NEAR(f.x(), -kt * 1e-9, 1e-20);  // stick: spring force of the accumulated displacement
    for (int k = 0; k < 100000; ++k) f = tangentialForce(xi, n, vt, dt, kt, mu, fn);
    EXPECT_NEAR(f.norm(), mu * fn, 1e-15);  // slip: capped
    EXPECT_NEAR(xi.norm(), mu * fn / kt, 1e-15);
    // History is rotated into a new tangent plane with its length kept.
    Vec3 xi2(1e-6, 0, 1e-6);
    tangentialForce(xi2, n, Vec3::Zero(), dt, kt, 1.0, 1.0);
    EXPECT_NEAR(xi2.z(), 0.0, 1e-20);
    EXPECT_NEAR(xi2.norm(), std::sqrt(2.0) * 1e-6, 1e-18);
}

namespace {

struct InclineRun {
    double acceleration = 0.0;  ///< fitted down-slope acceleration [m/s²]
    double maxCapRatio = 0.0;   ///< max over steps of |F_t| / (μ·F_n)
};

/// A pellet released at rest on a plane tilted by theta, gravity −z; fits s = ½·a·t².
InclineRun roll(double thetaDeg, double mu) {
    const double th = thetaDeg * kPi / 180.0;
    Model model = modelWith(kPaper, Unloading::kPlastic, mu, g);
    State s;
    const Vec3 n(-std::sin(th), 0, std::cos(th));
    const Vec3 down = -Vec3(std::cos(th), 0, std::sin(th));
    s.walls.push_back(plane(Vec3::Zero(), n));
    // Start at the static overlap f(δ) = m·g·cosθ.
    const double m = kPelletDensity * sphereVolume(kPelletRadius);
    double lo = 0, hi = 1e-4;
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (kPaper.force(mid) < m * g * std::cos(th) ? lo : hi) = mid;
    }
    s.particles.add(0, (kPelletRadius - lo) * n, kPelletRadius, kPelletDensity, 0);
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    const Vec3 x0 = s.particles.position.col(0);
    double st2 = 0, t4 = 0;
    InclineRun out;
    while (s.time < 0.04) {
        step(model, s, ws);
        const double t = s.time;
        const double dist = (Vec3(s.particles.position.col(0)) - x0).dot(down);
        st2 += dist * t * t;
        t4 += t * t * t * t;
        const Wall& w = s.walls[0];
        const double ft = (w.force - w.force.dot(n) * n).norm();
        if (w.normalForce > 0)
            out.maxCapRatio = std::max(out.maxCapRatio, ft / (mu * w.normalForce));
    }
    out.acceleration = 2.0 * st2 / t4;
    return out;
}

}  // namespace

// tanθ < 7/2·μ: rolls without slipping, a = 5/7·g·sinθ.
TEST(Motion, SphereRollsDownAGentleIncline) {
    const double mu = 0.3, theta = 20.0;
    ASSERT_LT(std::tan(theta * kPi / 180), 3.5 * mu);
    const InclineRun r = roll(theta, mu);
    EXPECT_NEAR(r.acceleration, 5.0 / 7.0 * g * std::sin(theta * kPi / 180), 5e-3 * g);
    EXPECT_LE(r.maxCapRatio, 1.0 + 1e-9);
}

// tanθ > 7/2·μ: slides, a = g·(sinθ − μ·cosθ), and |F_t| ≤ μ|F_n| holds at every step.
TEST(Motion, SphereSlidesDownASteepIncline) {
    const double mu = 0.3, theta = 60.0;
    ASSERT_GT(std::tan(theta * kPi / 180), 3.5 * mu);
    const InclineRun r = roll(theta, mu);
    const double th = theta * kPi / 180;
    EXPECT_NEAR(r.acceleration, g * (std::sin(th) - mu * std::cos(th)), 5e-3 * g);
    EXPECT_LE(r.maxCapRatio, 1.0 + 1e-9);
    EXPECT_GT(r.maxCapRatio, 1.0 - 1e-6);  // it does slide: the cap is reached
}

// The motion kernels, velocity Verlet's half-kicks and drift in vector lanes, give the bits of
// the engine's Eigen expressions in every variant this processor runs, over a range that starts
// and ends off the lanes' boundaries, and leave the particles outside it alone; the drift's
// measure (each coordinate's range of d = x − x_ref, the largest |d − c|² and |v|²) and the
// kick's largest |v|² are std::min and std::max over Eigen's expressions, to the bit.
TEST(Motion, TheMotionKernelsGiveTheEigenExpressionsBits) {
    const int n = 1037, begin = 3, end = 1030;
    Rng rng(5);
    Matrix3X velocity(3, n), spin(3, n), position(3, n), force(3, n), torque(3, n), reference(3, n);
    std::vector<double> mass(n), inertia(n);
    for (int i = 0; i < n; ++i) {
        mass[i] = rng.uniform(1e-7, 1e-6);       // [kg]
        inertia[i] = rng.uniform(1e-15, 1e-13);  // [kg·m²]
        for (int c = 0; c < 3; ++c) {
            velocity(c, i) = rng.uniform(-0.1, 0.1);  // [m/s]
            spin(c, i) = rng.uniform(-50.0, 50.0);    // [1/s]
            position(c, i) = rng.uniform(0.0, 9e-3);  // [m]
            force(c, i) = rng.uniform(-2.0, 2.0);     // [N]
            torque(c, i) = rng.uniform(-1e-4, 1e-4);  // [N·m]
            reference(c, i) = position(c, i) + rng.uniform(-1e-5, 1e-5);
        }
    }
    const double dt = 3.7e-7, half = 0.5 * dt;  // [s]
    const Vec3 centre(2e-6, -3e-6, 1e-6);       // [m]
    Matrix3X v = velocity, w = spin, x = position;
    DriftMeasure expected;
    for (int i = begin; i < end; ++i) {  // step()'s expressions
        v.col(i) += half * force.col(i) / mass[i];
        w.col(i) += half * torque.col(i) / inertia[i];
        x.col(i) += dt * v.col(i);
        const Vec3 moved = x.col(i) - reference.col(i);
        for (int c = 0; c < 3; ++c) {
            expected.low[c] = std::min(expected.low[c], moved[c]);
            expected.high[c] = std::max(expected.high[c], moved[c]);
        }
        expected.offCentre2 = std::max(expected.offCentre2, (moved - centre).squaredNorm());
        expected.fastest2 = std::max(expected.fastest2, v.col(i).squaredNorm());
    }
    auto sameBits = [](const Matrix3X& a, const Matrix3X& b) {
        return std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
    };
    auto sameDouble = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    int variants = 0;
    for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
        if (!kernelIsaAvailable(isa)) continue;
        ++variants;
        Matrix3X vk = velocity, wk = spin, xk = position;
        const MotionArrays arrays{vk.data(),     wk.data(),   xk.data(),      force.data(),
                                  torque.data(), mass.data(), inertia.data(), reference.data()};
        const DriftMeasure got =
            kernelsFor(isa).kickAndDrift(arrays, centre.data(), half, dt, begin, end);
        const std::string variant = "variant " + std::to_string(static_cast<int>(isa));
        EXPECT_TRUE(sameBits(v, vk)) << "velocities, " << variant;
        EXPECT_TRUE(sameBits(w, wk)) << "spins, " << variant;
        EXPECT_TRUE(sameBits(x, xk)) << "positions, " << variant;
        EXPECT_TRUE(sameDouble(got.offCentre2, expected.offCentre2))
            << "largest |d − c|², " << variant;
        EXPECT_TRUE(sameDouble(got.fastest2, expected.fastest2)) << "largest |v|², " << variant;
        for (int c = 0; c < 3; ++c) {
            EXPECT_TRUE(sameDouble(got.low[c], expected.low[c])) << "low " << c << ", " << variant;
            EXPECT_TRUE(sameDouble(got.high[c], expected.high[c]))
                << "high " << c << ", " << variant;
        }
    }
    EXPECT_GE(variants, 1);
    // The references sit within 10 µm of the start, so every coordinate's range spans zero.
    for (int c = 0; c < 3; ++c) EXPECT_LT(expected.low[c], 0.0);
    EXPECT_GT(expected.offCentre2, 0.0);

    // The force pass's half-kick (kickVelocities) against its Eigen expressions; it returns the
    // largest |v|².
    const double kick = 0.5 * 4.1e-7;  // [s]
    v = velocity;
    w = spin;
    double fastest = 0.0;
    for (int i = begin; i < end; ++i) {
        v.col(i) += kick * force.col(i) / mass[i];
        w.col(i) += kick * torque.col(i) / inertia[i];
        fastest = std::max(fastest, v.col(i).squaredNorm());
    }
    for (KernelIsa isa : {KernelIsa::kGeneric, KernelIsa::kAvx2, KernelIsa::kAvx512}) {
        if (!kernelIsaAvailable(isa)) continue;
        Matrix3X vk = velocity, wk = spin;
        const MotionArrays arrays{vk.data(),     wk.data(),   nullptr,        force.data(),
                                  torque.data(), mass.data(), inertia.data(), nullptr};
        const double got = kernelsFor(isa).kickVelocities(arrays, kick, begin, end);
        EXPECT_TRUE(sameBits(v, vk)) << "kicked velocities, variant " << static_cast<int>(isa);
        EXPECT_TRUE(sameBits(w, wk)) << "kicked spins, variant " << static_cast<int>(isa);
        EXPECT_EQ(std::memcmp(&got, &fastest, sizeof got), 0)
            << "largest |v|², variant " << static_cast<int>(isa);
    }
}
