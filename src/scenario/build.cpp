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
    for (const MaterialConfig& mc : c.materials) m.materials.push_back(mc.material);
    m.unloading = c.unloading;
    m.timeStep = c.time.rule;
    m.gravity = Vec3(0.0, 0.0, -c.gravity);
    m.skin = c.skin;
    m.bond = c.bonds.law;
    m.bondsForm = bondsForm && c.bonds.enabled;
    return m;
}

}  // namespace tabletsim
