// scenario/build.cpp — turns a validated RunConfig into the engine's Model.
#include "scenario/build.h"

#include "core/errors.h"
#include "engine/resolve_model.h"

namespace tabletsim {

int materialIndex(const RunConfig& config, const std::string& name) {
    for (size_t i = 0; i < config.materials.size(); ++i)
        if (config.materials[i].name == name) return static_cast<int>(i);
    throw ConfigError("materials." + name + ": not defined; add a [materials." + name + "] table");
}

Model buildModel(const RunConfig& c, bool bondsForm) {
    Model m;
    for (const MaterialConfig& mc : c.materials) m.materials.push_back(mc.material);
    m.unloading = c.unloading;
    m.timeStep = c.time.rule;
    m.gravity = Vec3(0.0, 0.0, -c.gravity);
    m.skin = c.skin;
    m.bond = c.bonds.law;
    m.bondsForm = bondsForm && c.bonds.enabled;
    return m;
}

namespace {
Vec3 vec(const std::array<double, 3>& a) {
    return Vec3(a[0], a[1], a[2]);
}
}  // namespace

State buildFreeState(const RunConfig& c) {
    State s;
    for (size_t i = 0; i < c.free.particles.size(); ++i) {
        const FreeParticle& fp = c.free.particles[i];
        const int mat = materialIndex(c, fp.material);
        const int idx =
            s.particles.add(static_cast<ParticleId>(i), vec(fp.position), fp.radius,
                            c.materials[mat].material.density, static_cast<std::uint8_t>(mat));
        s.particles.velocity.col(idx) = vec(fp.velocity);
        s.particles.angularVelocity.col(idx) = vec(fp.angularVelocity);
    }
    for (size_t i = 0; i < c.free.planes.size(); ++i) {
        const FreePlane& pl = c.free.planes[i];
        Wall w;
        w.kind = Wall::Kind::kPlane;
        w.name = "plane_" + std::to_string(i);
        w.point = vec(pl.point);
        w.normal = vec(pl.normal).normalized();
        w.material = materialIndex(c, pl.material);
        s.walls.push_back(w);
    }
    return s;
}

Model freeRunModel(const RunConfig& c, const State& s) {
    return resolveModel(buildModel(c), s.particles, s.walls);
}

}  // namespace tabletsim
