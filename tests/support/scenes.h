// tests/support/scenes.h — small hand-built scenes for the physics tests (two spheres, a plane, an
// incline).
#pragma once

#include <cmath>
#include <vector>

#include "engine/engine.h"

namespace tabletsim::testing {

constexpr double kPelletRadius = 0.4275e-3;  ///< paper mean diameter 0.855 mm / 2 [m]
constexpr double kPelletDensity = 1530.0;    ///< [kg/m³]

inline Model modelWith(const ContactLaw& law, Unloading unloading, double mu = 0.0,
                       double gravity = 0.0, double stiffnessFactor = 0.0) {
    Model m;
    Material mat;
    mat.law = law;
    mat.friction = mu;
    mat.density = kPelletDensity;
    m.materials = {mat};
    m.unloading = unloading;
    m.timeStep.stiffnessFactor = stiffnessFactor;  // (0: resolveModel's default for the variant)
    m.gravity = Vec3(0, 0, -gravity);
    return m;
}

inline Wall plane(const Vec3& point, const Vec3& normal) {
    Wall w;
    w.kind = Wall::Kind::kPlane;
    w.name = "plane";
    w.point = point;
    w.normal = normal.normalized();
    return w;
}

/// Result of one head-on collision.
struct Collision {
    double restitution = 0.0;  ///< −v_n,after / v_n,before
    double peakOverlap = 0.0;  ///< [m]
    double energyRatio = 0.0;  ///< KE after / KE before
    int steps = 0;
};

/// Two equal pellets approaching head-on along x at relative speed v0 (or one pellet against a
/// plane when withWall), started `gap` apart (which sets the phase of the steps at first touch);
/// runs until they separate.
inline Collision collide(const Model& modelIn, double v0, bool withWall, double gap = 1e-7,
                         double radius = kPelletRadius) {
    Model model = modelIn;
    State s;
    if (withWall) {
        s.particles.add(0, Vec3(radius + gap, 0, 0), radius, kPelletDensity, 0);
        s.particles.velocity.col(0) = Vec3(-v0, 0, 0);
        s.walls.push_back(plane(Vec3::Zero(), Vec3::UnitX()));
    } else {
        s.particles.add(0, Vec3(-radius - gap / 2, 0, 0), radius, kPelletDensity, 0);
        s.particles.add(1, Vec3(radius + gap / 2, 0, 0), radius, kPelletDensity, 0);
        s.particles.velocity.col(0) = Vec3(0.5 * v0, 0, 0);
        s.particles.velocity.col(1) = Vec3(-0.5 * v0, 0, 0);
    }
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    const double ke0 = kineticEnergy(s, ws).translational;
    Collision out;
    bool touched = false;
    for (int k = 0; k < 10000000; ++k) {
        step(model, s, ws);
        ++out.steps;
        const double overlap =
            withWall ? radius - s.particles.position(0, 0)
                     : 2 * radius - (s.particles.position(0, 1) - s.particles.position(0, 0));
        out.peakOverlap = std::max(out.peakOverlap, overlap);
        if (overlap > 0) touched = true;
        if (touched && overlap < 0) break;
    }
    const double vAfter = withWall ? s.particles.velocity(0, 0)
                                   : s.particles.velocity(0, 1) - s.particles.velocity(0, 0);
    out.restitution = vAfter / v0;
    out.energyRatio = kineticEnergy(s, ws).translational / ke0;
    return out;
}

/// The particles of a kernel test's batch (packed x, v, ω by particle) as the scalar path reads
/// them: the pellet density, material 0, the batch's own masses.
inline ParticleStore batchParticles(const std::vector<double>& x, const std::vector<double>& v,
                                    const std::vector<double>& w, const std::vector<double>& radius,
                                    const std::vector<double>& mass) {
    ParticleStore p;
    for (int k = 0; k < static_cast<int>(radius.size()); ++k) {
        p.add(k, Vec3(&x[3 * k]), radius[k], kPelletDensity, 0);
        p.velocity.col(k) = Vec3(&v[3 * k]);
        p.angularVelocity.col(k) = Vec3(&w[3 * k]);
        p.mass[k] = mass[k];
    }
    return p;
}

}  // namespace tabletsim::testing
