// engine/guards.h — divergence checks on a State: non-finite values, overlaps too deep to be
// physical, particles through a wall, kinetic energy exploding.
#pragma once

#include <optional>
#include <string>

#include "engine/engine.h"

namespace tabletsim {

/// Where the run must stop, and how far it may go (docs/model.md §10).
struct GuardLimits {
    double maxOverlapFraction = 1.0;  ///< overlap / smaller radius above which a pair diverged [-]
    double energyJump = 1e4;          ///< kinetic energy growth between two checks [-]
    double energyFloor = 0.0;         ///< below this kinetic energy [J] no jump is reported
};

/// What went wrong, in words for the user: the quantity, the particle and a likely cause.
struct Divergence {
    std::string quantity;  ///< "non-finite position", "overlap", "outside the die", …
    ParticleId particle = -1;
    std::string description;  ///< what is wrong, with the numbers and the instant
    std::string message;      ///< the description and its likely cause in a run (the time step)
};

/// Checks a state after a step. previousEnergy: translational + rotational kinetic energy at the
/// previous check (negative: none yet) [J]. Walls are the die's planes and cylinder: a particle
/// whose centre lies beyond a plane it should stay in front of, or outside a cylinder's radius
/// (within the cylinder's z extent), went through it. Returns nothing when all is well.
std::optional<Divergence> findDivergence(const State& state, const GuardLimits& limits,
                                         double energy, double previousEnergy);

}  // namespace tabletsim
