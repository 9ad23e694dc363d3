// engine/contact_network.h — the forces of every contact at a State's instant, evaluated by the
// scalar contacts without advancing any history (for frames and analysis, never for stepping).
#pragma once

#include "model/model.h"
#include "state/contact_network.h"
#include "state/state.h"

namespace tabletsim {

/// The contact forces of `state` under the resolved `model`: each touching pair's collision, each
/// live bond's force and each wall contact, at the current positions and velocities and with the
/// stored tangential springs (the laws of docs/model.md §2–4 with a step of zero, so a spring is
/// read, not stretched). The state is not changed.
ContactNetwork contactNetwork(const Model& model, const State& state);

}  // namespace tabletsim
