// engine/neighbor_list.cpp — the cell grid, the pair list's build with histories and bonds carried
// across by id, and the Z-order re-sort's order.
#include "engine/neighbor_list.h"

#include <algorithm>
#include <numeric>

#include "engine/kernels/kernels.h"

namespace tabletsim {

namespace {

/// Particles per block of the neighbour search's split between threads (BlockSplit): fine enough
/// that a share of a 20 000 bed's 157 blocks is within 1 % of the balance.
constexpr int kSearchBlock = 128;

/// Cells of edge ≥ the interaction range over the particles' bounding box.
struct Grid {
    Vec3 origin;
    double cell = 1.0;
    int nx = 1, ny = 1, nz = 1;
    int index(int ix, int iy, int iz) const { return (iz * ny + iy) * nx + ix; }
    void locate(const Vec3& x, int& ix, int& iy, int& iz) const {
        ix = std::clamp(static_cast<int>((x.x() - origin.x()) / cell), 0, nx - 1);
        iy = std::clamp(static_cast<int>((x.y() - origin.y()) / cell), 0, ny - 1);
        iz = std::clamp(static_cast<int>((x.z() - origin.z()) / cell), 0, nz - 1);
    }
};

/// Bins the particles into cells of edge ≥ range; fills the cache's cellStart, cellParticles and
/// the cell-ordered copies cellX/Y/Z, cellRadius and cellId.
Grid binParticles(const ParticleStore& p, double range, NeighborCache& nc) {
    Grid g;
    const int n = p.size();
    Vec3 lo = p.position.rowwise().minCoeff();
    Vec3 hi = p.position.rowwise().maxCoeff();
    g.origin = lo;
    g.cell = range;
    const Vec3 extent = hi - lo;
    // Cap the cell count so a stray particle cannot blow up memory; cells then grow.
    const double maxCells = std::max(64.0, 8.0 * n);
    for (;;) {
        g.nx = std::max(1, static_cast<int>(extent.x() / g.cell) + 1);
        g.ny = std::max(1, static_cast<int>(extent.y() / g.cell) + 1);
        g.nz = std::max(1, static_cast<int>(extent.z() / g.cell) + 1);
        if (static_cast<double>(g.nx) * g.ny * g.nz <= maxCells) break;
        g.cell *= 1.5;
    }
    const int nCells = g.nx * g.ny * g.nz;
    // Locating and copying run on the team; counting and filling the cells in storage order, on
    // the calling thread, keep each cell's particles in storage order whatever the team.
    std::vector<int> cellOf(n);
#pragma omp parallel for schedule(static) if (n > kMinParticlesForTeam)
    for (int i = 0; i < n; ++i) {
        int ix, iy, iz;
        g.locate(p.position.col(i), ix, iy, iz);
        cellOf[i] = g.index(ix, iy, iz);
    }
    nc.cellStart.assign(nCells + 1, 0);
    for (int i = 0; i < n; ++i) ++nc.cellStart[cellOf[i] + 1];
    std::partial_sum(nc.cellStart.begin(), nc.cellStart.end(), nc.cellStart.begin());
    nc.cellParticles.resize(n);
    std::vector<int> fill(nc.cellStart.begin(), nc.cellStart.end() - 1);
    for (int i = 0; i < n; ++i) nc.cellParticles[fill[cellOf[i]]++] = i;
    // (padded for the neighbour kernel, which reads whole vectors: zeros, never reported)
    const int padded = n + kNeighborLanes - 1;
    nc.cellX.resize(padded);
    nc.cellY.resize(padded);
    nc.cellZ.resize(padded);
    nc.cellRadius.resize(padded);
    nc.cellId.resize(padded);
#pragma omp parallel for schedule(static) if (n > kMinParticlesForTeam)
    for (int k = 0; k < n; ++k) {
        const int i = nc.cellParticles[k];
        nc.cellX[k] = p.position(0, i);
        nc.cellY[k] = p.position(1, i);
        nc.cellZ[k] = p.position(2, i);
        nc.cellRadius[k] = p.radius[i];
        nc.cellId[k] = p.id[i];
    }
    // (the kept arrays may hold a larger bed's particles there)
    for (std::vector<double>* copy : {&nc.cellX, &nc.cellY, &nc.cellZ, &nc.cellRadius})
        std::fill(copy->begin() + n, copy->end(), 0.0);
    std::fill(nc.cellId.begin() + n, nc.cellId.end(), 0);
    return g;
}

/// Calls visit(j) for every particle j with id[j] > id[i] within R_i + R_j + skin of particle i
/// (|x_j − x_i|² < (R_i + R_j + skin)², the squared norm summed as Eigen's squaredNorm sums it).
/// The cells of one grid row are consecutive, so each of the 9 rows of the 3×3×3 block around i
/// is one run of the cell-ordered copies, read in order; the neighbour kernel tests the runs'
/// candidates in vector lanes and compresses the hits into `hits` (scratch, any size) without a
/// branch (a branch per candidate mispredicted for about half of the near ones, whose ids are
/// above or below at random), and they are visited in run order.
template <class Visit>
void forEachNeighbor(const ParticleStore& p, const Grid& g, const NeighborCache& nc, int i,
                     double skin, std::vector<int>& hits, Visit&& visit) {
    const NeighborQuery query{
        p.position(0, i), p.position(1, i), p.position(2, i), p.radius[i], skin, p.id[i]};
    const NeighborCandidates candidates{nc.cellX.data(), nc.cellY.data(), nc.cellZ.data(),
                                        nc.cellRadius.data(), nc.cellId.data()};
    int ix, iy, iz;
    g.locate(p.position.col(i), ix, iy, iz);
    const int x0 = std::max(0, ix - 1), x1 = std::min(g.nx - 1, ix + 1);
    int runBegin[9], runEnd[9], runs = 0;
    size_t room = 0;  // the kernel's hits: each run rounded up to whole vectors
    for (int z = std::max(0, iz - 1); z <= std::min(g.nz - 1, iz + 1); ++z)
        for (int y = std::max(0, iy - 1); y <= std::min(g.ny - 1, iy + 1); ++y) {
            runBegin[runs] = nc.cellStart[g.index(x0, y, z)];
            runEnd[runs] = nc.cellStart[g.index(x1, y, z) + 1];
            room += (runEnd[runs] - runBegin[runs] + kNeighborLanes - 1) / kNeighborLanes *
                    kNeighborLanes;
            ++runs;
        }
    if (hits.size() < room) hits.resize(room);
    const int found =
        kernels().nearCandidates(candidates, query, runBegin, runEnd, runs, hits.data());
    for (int h = 0; h < found; ++h) visit(nc.cellParticles[hits[h]]);
}

/// Sizes v to n entries that the caller overwrites: in its own storage where that holds them
/// (entries stale), else in storage for n/16 more, so that a list growing by a little at each
/// rebuild does not reallocate each time (vector's own growth would double it).
template <class T>
void resizeToOverwrite(std::vector<T>& v, size_t n) {
    if (v.capacity() < n) {
        std::vector<T>().swap(v);
        v.reserve(n + n / 16);
    }
    v.resize(n);
}

/// The list being replaced, as the new one's build reads it: its rows by owner id, and where its
/// broken bonds went when the store was compacted.
struct OldList {
    const PairList& pairs;
    std::vector<int> rowOfId;  ///< old row of each id, −1 where none
    std::vector<int> bondMap;  ///< old bond index → compacted index (−1: broken)
};

/// One neighbour search: each thread keeps the sorted rows of its range of particles, then copies
/// them into place once the row offsets are known, carrying each pair's history and bond over
/// from the old row of the same owner. Rows depend on their particle alone, so the list is the
/// same for any thread count. The ranges are blocks split by the threads' speeds at the last build
/// (BlockSplit), as the force pass's loops. The calling thread allocates, so that the list and the
/// rows live in its malloc arena and their memory is reused after the build.
void searchAndFillRows(const Model& model, const ParticleStore& p, const Grid& grid,
                       const OldList& old, PairList& next, NeighborCache& nc) {
    const int n = p.size();
    const int nThreads = omp_get_max_threads();
    const int blocks = (n + kSearchBlock - 1) / kSearchBlock;
    nc.searchSplit.rebalance(blocks, nThreads);
    nc.rowsPerThread.resize(nThreads);
    // About as many pairs as last time, plus room to grow without a doubling copy.
    const size_t oldPairs = old.pairs.secondId.size();
    for (int t = 0; t < nThreads; ++t) {
        const BlockRange range = rangeOfThisThread(nc.searchSplit, blocks, t, nThreads);
        const std::int64_t share =
            std::min(n, range.end * kSearchBlock) - std::min(n, range.begin * kSearchBlock);
        nc.rowsPerThread[t].value.clear();
        nc.rowsPerThread[t].value.reserve(oldPairs * share / std::max(n, 1) * 9 / 8 + 64);
    }
    const PairList& op = old.pairs;
    // Calls visit(j) for the old bonded partners of i that the grid search does not reach.
    auto forEachDistantBond = [&](int i, auto&& visit) {
        const int r = old.rowOfId[p.id[i]];
        if (r < 0) return;
        for (int c = op.rowStart[r]; c < op.rowStart[r + 1]; ++c) {
            if (op.bond[c] < 0) continue;
            const ParticleId partner = op.secondId[c];
            if (static_cast<size_t>(partner) >= nc.indexOfId.size()) continue;
            const int j = nc.indexOfId[partner];
            if (j < 0) continue;
            const double range = p.radius[i] + p.radius[j] + model.skin;
            if ((p.position.col(j) - p.position.col(i)).squaredNorm() >= range * range) visit(j);
        }
    };
#pragma omp parallel num_threads(nThreads)
    {
        const int t = omp_get_thread_num(), team = omp_get_num_threads();
        const BlockRange range = rangeOfThisThread(nc.searchSplit, blocks, t, team);
        const int begin = std::min(n, range.begin * kSearchBlock);
        const int end = std::min(n, range.end * kSearchBlock);
        std::vector<std::pair<ParticleId, int>>& rows = nc.rowsPerThread[t].value;  // reserved
        std::vector<int> hits;
        for (int i = begin; i < end; ++i) {
            const size_t rowBegin = rows.size();
            auto add = [&](int j) { rows.emplace_back(p.id[j], j); };
            forEachNeighbor(p, grid, nc, i, model.skin, hits, add);
            forEachDistantBond(i, add);
            std::sort(rows.begin() + rowBegin, rows.end());
            next.rowStart[i + 1] = static_cast<int>(rows.size() - rowBegin);
        }
        const double searchSeconds = omp_get_wtime() - range.start;
#pragma omp barrier
#pragma omp masked
        {
            std::partial_sum(next.rowStart.begin(), next.rowStart.end(), next.rowStart.begin());
            const int nPairs = next.rowStart[n];
            resizeToOverwrite(next.first, nPairs);
            resizeToOverwrite(next.second, nPairs);
            resizeToOverwrite(next.secondId, nPairs);
            resizeToOverwrite(next.history, nPairs);
            resizeToOverwrite(next.bond, nPairs);
        }
#pragma omp barrier
        const double copyStart = omp_get_wtime();
        size_t k = 0;
        for (int i = begin; i < end; ++i) {
            const int rowBegin = next.rowStart[i], rowEnd = next.rowStart[i + 1];
            for (int c = rowBegin; c < rowEnd; ++c, ++k) {
                next.first[c] = i;
                next.second[c] = rows[k].second;
                next.secondId[c] = rows[k].first;
                next.history[c] = ContactHistory{};
                next.bond[c] = -1;
            }
            nc.referencePosition.col(i) = p.position.col(i);
            // Merge walk with the old row of the same owner id: both are sorted by partner id.
            const int r = old.rowOfId[p.id[i]];
            if (r < 0) continue;
            int o = op.rowStart[r];
            const int oEnd = op.rowStart[r + 1];
            for (int c = rowBegin; c < rowEnd && o < oEnd; ++c) {
                while (o < oEnd && op.secondId[o] < next.secondId[c]) ++o;
                if (o < oEnd && op.secondId[o] == next.secondId[c]) {
                    next.history[c] = op.history[o];
                    next.bond[c] = op.bond[o] >= 0 ? old.bondMap[op.bond[o]] : -1;
                }
            }
        }
        // (its own work, not the waits at the barriers)
        if (team == nThreads)
            nc.searchSplit.seconds[t] = searchSeconds + omp_get_wtime() - copyStart;
    }
    for (auto& rows : nc.rowsPerThread) std::vector<std::pair<ParticleId, int>>().swap(rows.value);
}

/// Incoming lists: for each particle, the pairs where it is `second`, in owner-id order. Only the
/// force pass's per-pair buffers need them: with storage in id order it scatters.
void listIncomingPairs(PairList& pl, const std::vector<int>& indexOfId, int n) {
    const int nPairs = pl.size();
    pl.incomingStart.assign(n + 1, 0);
    for (int c = 0; c < nPairs; ++c) ++pl.incomingStart[pl.second[c] + 1];
    std::partial_sum(pl.incomingStart.begin(), pl.incomingStart.end(), pl.incomingStart.begin());
    pl.incoming.resize(nPairs);
    std::vector<int> fill(pl.incomingStart.begin(), pl.incomingStart.end() - 1);
    for (int id = 0; id < static_cast<int>(indexOfId.size()); ++id) {
        const int i = indexOfId[id];
        if (i < 0) continue;
        for (int c = pl.rowStart[i]; c < pl.rowStart[i + 1]; ++c)
            pl.incoming[fill[pl.second[c]]++] = c;
    }
}

}  // namespace

void buildPairs(const Model& model, State& s, NeighborCache& nc, double maxRadius) {
    const ParticleStore& p = s.particles;
    const int n = p.size();
    const Grid grid = binParticles(p, neighborCellEdge(model, maxRadius), nc);
    nc.indexOfId = indexById(p);

    PairList& old = s.pairs;
    // The new list's arrays reuse storage rather than allocate and zero it on the calling thread
    // while the team waits: the old list's storage indices, stale now, and the secondId, history
    // and bond arrays of the list before it (kept between builds where the pair loop scatters).
    // The team writes every entry.
    PairList next;
    next.first = std::move(old.first);
    next.second = std::move(old.second);
    next.secondId = std::move(nc.spareSecondId);
    next.history = std::move(nc.spareHistory);
    next.bond = std::move(nc.spareBond);
    std::vector<int>().swap(old.incomingStart);
    std::vector<int>().swap(old.incoming);
    // Broken bonds leave the store; the team points the new pairs at the compacted indices.
    OldList previous{old, std::vector<int>(nc.indexOfId.size(), -1), s.bonds.compact()};
    for (size_t r = 0; r < old.rowOwnerId.size(); ++r) {
        const ParticleId owner = old.rowOwnerId[r];
        if (owner >= 0 && static_cast<size_t>(owner) < previous.rowOfId.size())
            previous.rowOfId[owner] = int(r);
    }
    nc.referencePosition.resize(3, n);
    next.rowStart.assign(n + 1, 0);
    next.rowOwnerId = p.id;
    searchAndFillRows(model, p, grid, previous, next, nc);

    nc.storageInIdOrder = std::is_sorted(p.id.begin(), p.id.end());
    if (!nc.storageInIdOrder) listIncomingPairs(next, nc.indexOfId, n);
    // Where the pair loop scatters, a step holds no per-pair buffers, and keeping this list's
    // arrays for the next build leaves the peak where it was, at the build (old list + new list +
    // rows); with the buffers it would raise it, and they are freed. The grid's copies (36 B per
    // particle) serve the search only, and are kept on the same terms.
    if (nc.storageInIdOrder) {
        nc.spareSecondId = std::move(old.secondId);
        nc.spareHistory = std::move(old.history);
        nc.spareBond = std::move(old.bond);
    } else {
        for (std::vector<double>* copy : {&nc.cellX, &nc.cellY, &nc.cellZ, &nc.cellRadius})
            std::vector<double>().swap(*copy);
        std::vector<ParticleId>().swap(nc.cellId);
    }
    s.pairs = std::move(next);
    nc.displacementCentre.setZero();  // every d = x − x_ref is 0 now
    nc.needsRebuild = false;
    ++s.neighborBuilds;
}

std::vector<int> zOrder(const ParticleStore& p, double cell) {
    const int n = p.size();
    const Vec3 lo = p.position.rowwise().minCoeff();
    // Spread the low 21 bits of v so that two zero bits separate each (bit interleaving).
    auto spread = [](std::uint64_t v) {
        v &= 0x1fffff;
        v = (v | v << 32) & 0x1f00000000ffffULL;
        v = (v | v << 16) & 0x1f0000ff0000ffULL;
        v = (v | v << 8) & 0x100f00f00f00f00fULL;
        v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
        v = (v | v << 2) & 0x1249249249249249ULL;
        return v;
    };
    std::vector<std::pair<std::uint64_t, ParticleId>> key(n);
    for (int i = 0; i < n; ++i) {
        const Vec3 c = (p.position.col(i) - lo) / cell;
        key[i] = {spread(static_cast<std::uint64_t>(c.x())) |
                      spread(static_cast<std::uint64_t>(c.y())) << 1 |
                      spread(static_cast<std::uint64_t>(c.z())) << 2,
                  p.id[i]};
    }
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
    return order;
}

bool resortBringsPartnersNearer(const PairList& pairs, const std::vector<int>& order) {
    const size_t nPairs = pairs.first.size();
    if (nPairs == 0 || pairs.second.size() != nPairs) return true;
    std::vector<int> newIndex(order.size());
    for (size_t k = 0; k < order.size(); ++k) newIndex[order[k]] = static_cast<int>(k);
    std::int64_t now = 0, after = 0;  // sums of |index distance| over the pairs
    for (size_t c = 0; c < nPairs; ++c) {
        const int i = pairs.first[c], j = pairs.second[c];
        now += std::abs(i - j);
        after += std::abs(newIndex[i] - newIndex[j]);
    }
    return static_cast<double>(after) < kResortGain * static_cast<double>(now);
}

}  // namespace tabletsim
