// state/contact_store.h — per-contact history (tangential spring, largest overlap) and the pair
// list.
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace tabletsim {

/// What a contact remembers between steps. Zero when the bodies do not touch.
struct ContactHistory {
    Vec3 tangential = Vec3::Zero();  ///< elastic tangential displacement ξ [m] (docs/model.md §3)
    double maxOverlap = 0.0;         ///< δ_max of plastic unloading [m] (docs/model.md §2)

    /// True for the history of a contact that is not touching (nothing to remember).
    bool isZero() const { return maxOverlap == 0.0 && tangential.isZero(); }
};

/// Candidate particle pairs (a Verlet list) with their history, in rows: row i holds the partners j
/// of storage index i with id[j] > id[i], sorted by id[j]. The order of force summation follows
/// ids, so results do not depend on storage order, on when the list was rebuilt, or on thread
/// count.
struct PairList {
    std::vector<int> rowStart;           ///< (N + 1) offsets into the pair arrays, by storage index
    std::vector<ParticleId> rowOwnerId;  ///< (N) id of the particle owning each row at build time
    std::vector<int> first;              ///< storage index of the lower-id particle
    std::vector<int> second;             ///< storage index of the higher-id particle
    std::vector<ParticleId> secondId;    ///< id of `second` (rows are sorted by it)
    std::vector<ContactHistory> history;
    std::vector<int> bond;  ///< index into the bond store, −1 when unbonded
    /// (N + 1) offsets into incoming; both empty where storage is in id order (not needed there)
    std::vector<int> incomingStart;
    std::vector<int> incoming;  ///< pairs in which a particle is `second`, by partner id

    int size() const { return static_cast<int>(first.size()); }
};

/// The walls each particle may touch before the list is next rebuilt, with their contact history:
/// the entries of storage index i are start[i] … start[i + 1] − 1, in wall order. A particle–wall
/// pair that is not listed is out of reach and its history is zero, so the die's walls cost memory
/// and time only for the particles next to them.
struct WallContactList {
    std::vector<int> start = {0};  ///< (N + 1) offsets into wall/history, by storage index
    std::vector<int> wall;         ///< wall index of each entry
    std::vector<ContactHistory> history;

    int size() const { return static_cast<int>(wall.size()); }
    /// History of particle i with wall w, or nullptr when the pair is not listed.
    const ContactHistory* find(int i, int w) const {
        for (int k = start[i]; k < start[i + 1]; ++k)
            if (wall[k] == w) return &history[k];
        return nullptr;
    }
};

}  // namespace tabletsim
