// engine/resolve_model.h — a Model made ready for its particles and walls: the pair-law tables,
// and what its config leaves automatic (Δt_max, C_c, the skin).
#pragma once

#include <vector>

#include "model/model.h"
#include "state/particle_store.h"
#include "state/walls.h"

namespace tabletsim {

/// The model with its (materials x materials) pair tables filled and its automatic values set:
/// C_c (when ≤ 0) by defaultStiffnessFactor, the skin (when ≤ 0) as 0.2 × the largest radius, and
/// Δt_max (when ≤ 0) so that it satisfies the stiffness rule at first touch for the lightest pair
/// and the lightest particle against every wall (docs/model.md §6).
Model resolveModel(Model model, const ParticleStore& particles, const std::vector<Wall>& walls);

}  // namespace tabletsim
