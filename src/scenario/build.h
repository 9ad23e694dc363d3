// scenario/build.h — turns a validated RunConfig into the engine's Model.
#pragma once

#include <string>

#include "model/model.h"
#include "scenario/run_config.h"
#include "state/state.h"

namespace tabletsim {

/// Index of the named material in Model::materials (same order as RunConfig::materials).
int materialIndex(const RunConfig& config, const std::string& name);

/// Model from the config: materials, unloading variant, time-step rule, gravity, skin, bond law;
/// bonds form where `bondsForm`. Δt_max, C_c and the skin where the config leaves them automatic,
/// and the pair tables, are set by resolveModel (engine/resolve_model.h) once the particles exist.
Model buildModel(const RunConfig& config, bool bondsForm = false);

/// Builds the particles (ids in config order) and planes of the free scenario.
State buildFreeState(const RunConfig& config);

/// The model of a free run, resolved (time step, skin) from its config and initial state.
Model freeRunModel(const RunConfig& config, const State& state);

}  // namespace tabletsim
