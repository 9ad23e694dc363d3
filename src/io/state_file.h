// io/state_file.h — a State as HDF5 (fill_state.h5): particles, contact and wall histories, bonds,
// walls, clock.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "state/state.h"

namespace tabletsim {

/// Named arrays and texts stored beside a state (a checkpoint's loop variables, config, …), under
/// extra/ in the file.
struct StateFileExtras {
    std::map<std::string, std::vector<double>> doubles;
    std::map<std::string, std::string> texts;
};

/// Writes everything needed to continue from this state (atomically: temp file + rename), plus
/// the extras when given. Pair histories are stored by particle id pair, only where non-zero.
/// Throws IoError.
void writeStateFile(const std::string& path, const State& state, const std::string& runName,
                    const StateFileExtras* extras = nullptr);

/// Reads a state written by writeStateFile, and the named extras into `extras` (every name
/// already in extras->doubles / ->texts is read; a missing one is an error). Throws IoError
/// naming the file and what is wrong (missing, not HDF5, missing or inconsistent datasets); never
/// returns a half-loaded state.
State readStateFile(const std::string& path, StateFileExtras* extras = nullptr);

}  // namespace tabletsim
