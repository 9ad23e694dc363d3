// state/state.h — everything that changes while the engine steps (MuJoCo's mjData): particles,
// walls, contact histories, bonds and the clock. A run continues from a State alone.
#pragma once

#include <cstdint>
#include <vector>

#include "state/bond_store.h"
#include "state/contact_store.h"
#include "state/particle_store.h"
#include "state/walls.h"

namespace tabletsim {

struct State {
    ParticleStore particles;
    std::vector<Wall> walls;
    WallContactList wallContacts;  ///< particle–wall pairs within reach, with their history
    PairList pairs;
    BondStore bonds;
    double time = 0.0;  ///< simulated time [s]
    double dt = 0.0;    ///< step to take next [s]
    std::int64_t steps = 0;
    std::int64_t neighborBuilds = 0;
    double maxSpeed = 0.0;  ///< max |v| after the last step [m/s]
};

}  // namespace tabletsim
