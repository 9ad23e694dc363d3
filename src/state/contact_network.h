// state/contact_network.h — the force every contact carries at one instant (pairs, bonds, walls),
// for frames and the stress analysis; the engine never steps with it.
#pragma once

#include <vector>

#include "core/vec.h"

namespace tabletsim {

/// One contact at an instant: two touching particles, a bonded pair (touching or not), or a
/// particle touching a wall. Forces are on particle A.
struct ContactForce {
    ParticleId idA = 0;           ///< the particle (the lower id of a pair)
    ParticleId idB = -1;          ///< the partner's id, −1 for a wall
    int wall = -1;                ///< index of the wall in State::walls, −1 for a pair
    bool bonded = false;          ///< the pair is held by a bond
    Vec3 point = Vec3::Zero();    ///< contact point [m]: on the wall, or halfway into the overlap
    Vec3 normal = Vec3::UnitZ();  ///< unit normal from A towards B or the wall
    double overlap = 0.0;         ///< δ [m]; negative for a bonded pair pulled apart
    double normalForce = 0.0;     ///< −F·n, positive when it pushes A away [N]
    Vec3 tangentialForce = Vec3::Zero();  ///< F − (F·n)n [N]
    Vec3 force = Vec3::Zero();            ///< total on A [N]
};

/// Every contact of a State: the pairs in (idA, idB) order, then the wall contacts in (idA, wall)
/// order, so sums over it are the same for any storage order or thread count.
struct ContactNetwork {
    std::vector<ContactForce> contacts;
};

}  // namespace tabletsim
