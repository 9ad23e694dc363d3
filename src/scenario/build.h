// scenario/build.h — turns a validated RunConfig into the engine's Model and an initial State.
#pragma once

#include "engine/engine.h"
#include "scenario/run_config.h"

namespace tabletsim {

/// Index of the named material in Model::materials (same order as RunConfig::materials).
int materialIndex(const RunConfig& config, const std::string& name);

/// Model from the config: materials, unloading variant, time-step rule (C_c resolved), gravity.
/// Δt_max and the skin are resolved later by resolveModel once the particles exist.
Model buildModel(const RunConfig& config);

}  // namespace tabletsim
