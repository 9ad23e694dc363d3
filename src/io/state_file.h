// io/state_file.h — a State as HDF5 (fill_state.h5): particles, contact and wall histories, bonds,
// walls, clock.
#pragma once

#include <string>

#include "engine/engine.h"

namespace tabletsim {

/// Writes everything needed to continue from this state (atomically: temp file + rename).
/// Pair histories are stored by particle id pair, only where non-zero. Throws IoError.
void writeStateFile(const std::string& path, const State& state, const std::string& runName);

/// Reads a state written by writeStateFile. Throws IoError naming the file and what is wrong
/// (missing, not HDF5, missing or inconsistent datasets); never returns a half-loaded state.
State readStateFile(const std::string& path);

}  // namespace tabletsim
