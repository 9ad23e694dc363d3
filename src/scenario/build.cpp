// scenario/build.cpp — turns a validated RunConfig into the engine's Model.
#include "scenario/build.h"

#include "core/errors.h"

namespace tabletsim {

int materialIndex(const RunConfig& config, const std::string& name) {
    for (size_t i = 0; i < config.materials.size(); ++i)
        if (config.materials[i].name == name) return static_cast<int>(i);
    throw ConfigError("materials." + name + ": not defined; add a [materials." + name + "] table");
}

Model buildModel(const RunConfig& c, bool bondsForm) {
    Model m;
    for (const MaterialConfig& mc : c.materials) {
        Material mat;
        mat.law = ContactLaw{mc.k, mc.a, mc.A, mc.B};
        mat.friction = mc.friction;
        mat.density = mc.density;
        m.materials.push_back(mat);
    }
    m.unloading = c.unloading;
    m.timeStep.maxStep = c.time.maxStep;
    m.timeStep.stiffnessFactor = c.time.stiffnessFactor;
    m.timeStep.velocityFactor = c.time.velocityFactor;
    m.timeStep.growthLimit = c.time.growthLimit;
    m.gravity = Vec3(0.0, 0.0, -c.gravity);
    m.skin = c.skin;
    m.bond = BondParams{c.bonds.minForce, c.bonds.coefficient, c.bonds.relaxation,
                        c.bonds.reformLimit, c.bonds.dampingRatio};
    m.bondsForm = bondsForm && c.bonds.enabled;
    return m;
}

}  // namespace tabletsim
