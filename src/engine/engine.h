// engine/engine.h — the engine's public face: resolve a Model against its particles, then
// initialize() and step() a State with a Workspace (MuJoCo's mj_step(m, d)).
#pragma once

#include "engine/integrator.h"
#include "engine/resolve_model.h"
#include "model/model.h"
#include "state/state.h"
