// engine/neighbor_list.h — the Verlet pair list: a cell grid one interaction range wide, the pair
// list built from it with each pair's history and bond carried across by id, the test for when it
// must be rebuilt, and the Z-order re-sort of particle storage.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "core/vec.h"
#include "engine/team.h"
#include "model/model.h"
#include "state/state.h"

namespace tabletsim {

/// What the neighbour list keeps between steps; never needed to continue a run.
struct NeighborCache {
    Matrix3X referencePosition;  ///< (3 x N) positions at the last build [m]
    /// The centre c the next drift measures the displacements since the last build about: the
    /// centre of their bounding box at the last step; zero after a build [m].
    Vec3 displacementCentre = Vec3::Zero();
    /// The grid: each cell's particles (storage indices) from cellStart[cell], and their
    /// positions [m], radii [m] and ids copied in the same order, so that a search reads a run of
    /// cells as one run of arrays (kept between builds as the spare arrays below are).
    std::vector<int> cellStart, cellParticles;
    std::vector<double> cellX, cellY, cellZ, cellRadius;
    std::vector<ParticleId> cellId;
    /// The secondId, history and bond arrays of the pair list before the current one: their
    /// storage becomes the next build's list (contents stale; empty where storage is out of id
    /// order).
    std::vector<ParticleId> spareSecondId;
    std::vector<ContactHistory> spareHistory;
    std::vector<int> spareBond;
    /// Rows (partner id, index) found by each thread during a build.
    std::vector<ThreadSlot<std::vector<std::pair<ParticleId, int>>>> rowsPerThread;
    BlockSplit searchSplit;         ///< the search's particle blocks among a team's threads
    std::vector<int> indexOfId;     ///< storage index of each id, −1 where absent
    bool needsRebuild = true;       ///< the particles or their order changed outside step()
    bool storageInIdOrder = false;  ///< storage indices were in id order at the last build
    std::int64_t resorts = 0;       ///< Z-order re-sorts done
};

/// Rebuilds the pair list of every pair within R_i + R_j + skin (row i: the partners of higher
/// id, sorted by id), carrying each pair's history and bond across by id; bonded partners stay
/// listed at any distance (a stretched bond acts until it breaks). Compacts broken bonds out of
/// the bond store first. maxRadius: the largest particle radius [m].
void buildPairs(const Model& model, State& state, NeighborCache& cache, double maxRadius);

/// Whether the list must be rebuilt before the next force evaluation: some particle's
/// displacement since the build, d = x − x_ref, strays more than half the skin from the centre c
/// of the displacements (offCentre2 = max |d − c|² [m²]). Two unlisted particles have come
/// nearer by at most |d_i − c| + |d_j − c|, so none can touch before then.
inline bool pairListIsStale(const Model& model, const NeighborCache& cache, double offCentre2) {
    const double halfSkin = 0.5 * model.skin;
    return cache.needsRebuild || offCentre2 > halfSkin * halfSkin;
}

/// Edge of the grid's cells [m]: a particle's partners within the skin lie in the 3×3×3 cells
/// around its own.
inline double neighborCellEdge(const Model& model, double maxRadius /*[m]*/) {
    return 2.0 * maxRadius + model.skin;
}

/// Storage order along a Z-order (Morton) curve through cells of edge `cell` [m]: new index k holds
/// old index order[k]. Ties (same cell) keep id order, so the order depends on positions only.
std::vector<int> zOrder(const ParticleStore& particles, double cell);

/// A due re-sort is done only when it cuts the pairs' mean index distance to this fraction or less
/// [choice]: after a few particle moves the present order is as local as a fresh one, and keeping
/// it keeps storage in id order where it was (the force pass's scatter, docs/engine.md).
inline constexpr double kResortGain = 0.8;

/// Whether storage order `order` (new index k holds old index order[k]) brings the pairs' partners
/// nearer in storage than they are: their mean index distance falls below kResortGain times the
/// present one. Without a pair list to judge by, it does.
bool resortBringsPartnersNearer(const PairList& pairs, const std::vector<int>& order);

}  // namespace tabletsim
