// engine/wall_list.h — the particle–wall contact list: each particle lists the walls within reach
// with their contact history, rebuilt when a wall or a particle may have come into reach.
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec.h"
#include "model/model.h"
#include "state/state.h"

namespace tabletsim {

/// What the wall list keeps between steps; never needed to continue a run.
struct WallListCache {
    /// A wall's geometry when the list was built.
    struct WallPlacement {
        Wall::Kind kind;
        bool enabled;
        Vec3 point, normal;
        double radius, zMin, zMax;
    };
    std::vector<WallPlacement> wallsAtBuild;
    /// Bound on any particle's path since the build: Δt·max |v| summed over the drifts [m].
    double pathSinceBuild = 0.0;
    std::int64_t builds = 0;  ///< wall lists built so far
};

/// Rebuilds the list: each particle lists the enabled walls within reach (1.5 skins beyond
/// contact), carrying the history over; a disabled wall keeps a particle's non-zero history (it
/// touches nothing and leaves the history as it was). Unlisted pairs are out of reach until the
/// next rebuild, so their history stays zero, as the force evaluation would have left it.
void buildWallContacts(const Model& model, State& state, WallListCache& cache);

/// Whether the list must be rebuilt before the next force evaluation: a wall moved more than half
/// the skin since the build or changed in any other way (enabled, kind, shape, extent, count), or
/// a particle may have travelled a skin (pathSinceBuild).
bool wallListIsStale(const Model& model, const State& state, const WallListCache& cache);

/// Sizes the list to the particle count: particles appended since the last step start with no
/// walls listed (the next build lists those within reach); removed ones take theirs along.
void fitWallListToParticles(State& state);

/// Reorders the list with particle storage: new index k takes old index order[k]'s entries.
void reorderWallContacts(State& state, const std::vector<int>& order);

}  // namespace tabletsim
