// engine/engine.cpp — neighbor list, force assembly and the velocity-Verlet step loop.
#include "engine/engine.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numeric>
#include <thread>
#include <type_traits>

#include "model/friction.h"

namespace tabletsim {

/// Below this many particles the per-particle loops (the drift, the wall contact list) run on one
/// thread: a parallel region costs more than it saves. Results are the same either way. (The
/// force pass has its own threshold, Model::teamMinWork.)
constexpr int kParallelThreshold = 2000;

/// Particles per block of the neighbour search's split between threads (BlockSplit): fine enough
/// that a share of the 20 000 bed's 157 blocks is within 1 % of the balance.
constexpr int kSearchBlock = 128;

std::vector<int> indexById(const ParticleStore& particles) {
    ParticleId maxId = -1;
    for (ParticleId id : particles.id) maxId = std::max(maxId, id);
    std::vector<int> index(static_cast<size_t>(maxId + 1), -1);
    for (int i = 0; i < particles.size(); ++i) index[particles.id[i]] = i;
    return index;
}

void resolveModel(Model& model, const ParticleStore& particles, const std::vector<Wall>& walls) {
    const size_t nm = model.materials.size();
    model.pairLaws.resize(nm * nm);
    model.pairFrictions.resize(nm * nm);
    for (size_t p = 0; p < nm; ++p)
        for (size_t q = 0; q < nm; ++q) {
            const Material& a = model.materials[p];
            const Material& b = model.materials[q];
            model.pairLaws[p * nm + q] = p == q ? a.law : mixLaws(a.law, b.law);
            model.pairFrictions[p * nm + q] = 0.5 * (a.friction + b.friction);
        }
    double rMax = 0.0;
    for (double r : particles.radius) rMax = std::max(rMax, r);
    if (model.skin <= 0.0) model.skin = 0.2 * rMax;
    if (model.timeStep.maxStep > 0.0 || particles.size() == 0) return;
    // Stiffness at first touch: f'(0) = k + A·a, or the plastic unloading slope f'(0)/B.
    auto firstTouchStiffness = [&](const ContactLaw& law) {
        const double s0 = law.k + law.A * law.a;
        return model.unloading == Unloading::kPlastic && law.B > 0.0 ? s0 / law.B : s0;
    };
    double limit = std::numeric_limits<double>::infinity();
    const int nMat = static_cast<int>(model.materials.size());
    // The lightest particle of each material bounds its pairs and wall contacts.
    std::vector<double> lightest(nMat, std::numeric_limits<double>::infinity());
    for (int i = 0; i < particles.size(); ++i)
        lightest[particles.material[i]] =
            std::min(lightest[particles.material[i]], particles.mass[i]);
    for (int p = 0; p < nMat; ++p) {
        if (!std::isfinite(lightest[p])) continue;
        for (int q = 0; q < nMat; ++q) {
            if (!std::isfinite(lightest[q])) continue;
            const double m = effectiveMass(lightest[p], lightest[q]);
            limit = std::min(limit, contactStepLimit(model.timeStep.stiffnessFactor, m,
                                                     firstTouchStiffness(model.pairLaw(p, q))));
        }
        for (const Wall& w : walls) {
            limit = std::min(limit,
                             contactStepLimit(model.timeStep.stiffnessFactor, lightest[p],
                                              firstTouchStiffness(model.pairLaw(w.material, p))));
        }
    }
    model.timeStep.maxStep = limit;
}

void moveWalls(std::vector<Wall>& walls, double t, double dt) {
    for (Wall& w : walls) {
        if (w.motion.kind == WallMotion::Kind::kFixed) {
            w.velocity.setZero();
            continue;
        }
        w.point.z() = w.motion.position(t);
        // Velocity over the last drift, consistent with the particles' half-step velocities.
        const double tMid = dt > 0.0 ? t - 0.5 * dt : t;
        w.velocity = Vec3(0.0, 0.0, w.motion.speed(tMid));
    }
}

namespace {

/// A thread's range of a loop's blocks, and when it started on them [s] (omp_get_wtime).
struct BlockRange {
    int begin, end;
    double start;
};

/// Thread t's blocks of a loop of `blocks` in a team of `team` threads: all of them for one
/// thread, its range of `split` in a team of the split's size, an equal share in a team of another
/// size.
BlockRange rangeOfThisThread(const BlockSplit& split, int blocks, int t, int team) {
    const double start = omp_get_wtime();
    if (team == 1) return {0, blocks, start};
    if (static_cast<int>(split.bounds.size()) == team + 1 && split.bounds.back() == blocks)
        return {split.bounds[t], split.bounds[t + 1], start};
    return {static_cast<int>(static_cast<std::int64_t>(blocks) * t / team),
            static_cast<int>(static_cast<std::int64_t>(blocks) * (t + 1) / team), start};
}

/// Bins particles into cells of edge >= the interaction range; fills ws.cellStart, cellParticles
/// and the cell-ordered copies cellX/Y/Z, cellRadius and cellId.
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

Grid binParticles(const ParticleStore& p, double range, Workspace& ws) {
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
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
    for (int i = 0; i < n; ++i) {
        int ix, iy, iz;
        g.locate(p.position.col(i), ix, iy, iz);
        cellOf[i] = g.index(ix, iy, iz);
    }
    ws.cellStart.assign(nCells + 1, 0);
    for (int i = 0; i < n; ++i) ++ws.cellStart[cellOf[i] + 1];
    std::partial_sum(ws.cellStart.begin(), ws.cellStart.end(), ws.cellStart.begin());
    ws.cellParticles.resize(n);
    std::vector<int> fill(ws.cellStart.begin(), ws.cellStart.end() - 1);
    for (int i = 0; i < n; ++i) ws.cellParticles[fill[cellOf[i]]++] = i;
    // (padded for the neighbour kernel, which reads whole vectors: zeros, never reported)
    const int padded = n + kNeighborLanes - 1;
    ws.cellX.resize(padded);
    ws.cellY.resize(padded);
    ws.cellZ.resize(padded);
    ws.cellRadius.resize(padded);
    ws.cellId.resize(padded);
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
    for (int k = 0; k < n; ++k) {
        const int i = ws.cellParticles[k];
        ws.cellX[k] = p.position(0, i);
        ws.cellY[k] = p.position(1, i);
        ws.cellZ[k] = p.position(2, i);
        ws.cellRadius[k] = p.radius[i];
        ws.cellId[k] = p.id[i];
    }
    // (the kept arrays may hold a larger bed's particles there)
    for (std::vector<double>* copy : {&ws.cellX, &ws.cellY, &ws.cellZ, &ws.cellRadius})
        std::fill(copy->begin() + n, copy->end(), 0.0);
    std::fill(ws.cellId.begin() + n, ws.cellId.end(), 0);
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
void forEachNeighbor(const ParticleStore& p, const Grid& g, const Workspace& ws, int i, double skin,
                     std::vector<int>& hits, Visit&& visit) {
    const NeighborQuery query{
        p.position(0, i), p.position(1, i), p.position(2, i), p.radius[i], skin, p.id[i]};
    const NeighborCandidates candidates{ws.cellX.data(), ws.cellY.data(), ws.cellZ.data(),
                                        ws.cellRadius.data(), ws.cellId.data()};
    int ix, iy, iz;
    g.locate(p.position.col(i), ix, iy, iz);
    const int x0 = std::max(0, ix - 1), x1 = std::min(g.nx - 1, ix + 1);
    int runBegin[9], runEnd[9], runs = 0;
    size_t room = 0;  // the kernel's hits: each run rounded up to whole vectors
    for (int z = std::max(0, iz - 1); z <= std::min(g.nz - 1, iz + 1); ++z)
        for (int y = std::max(0, iy - 1); y <= std::min(g.ny - 1, iy + 1); ++y) {
            runBegin[runs] = ws.cellStart[g.index(x0, y, z)];
            runEnd[runs] = ws.cellStart[g.index(x1, y, z) + 1];
            room += (runEnd[runs] - runBegin[runs] + kNeighborLanes - 1) / kNeighborLanes *
                    kNeighborLanes;
            ++runs;
        }
    if (hits.size() < room) hits.resize(room);
    const int found = findNearCandidates(candidates, query, runBegin, runEnd, runs, hits.data());
    for (int h = 0; h < found; ++h) visit(ws.cellParticles[hits[h]]);
}

}  // namespace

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

/// Frees what a neighbour rebuild makes stale — the per-pair force buffers (recomputed by the next
/// force evaluation) and the old list's storage indices — so that a rebuild or a re-sort holds
/// about as much memory as a step, not two pair lists at once.
static void releaseStalePairBuffers(PairList& pl, Workspace& ws) {
    ws.pairForce = Matrix3X();
    ws.pairTorqueAxis = Matrix3X();
    std::vector<std::uint8_t>().swap(ws.pairTouching);
    std::vector<int>().swap(pl.first);
    std::vector<int>().swap(pl.second);
    std::vector<int>().swap(pl.incomingStart);
    std::vector<int>().swap(pl.incoming);
}

/// Sizes v to n entries that the caller overwrites: in its own storage where that holds them
/// (entries stale), else in storage for n/16 more, so that a list growing by a little at each
/// rebuild does not reallocate each time (vector's own growth would double it).
template <class T>
static void resizeToOverwrite(std::vector<T>& v, size_t n) {
    if (v.capacity() < n) {
        std::vector<T>().swap(v);
        v.reserve(n + n / 16);
    }
    v.resize(n);
}

/// Rebuilds the pair list from the grid, carrying each pair's history and bond across by id.
/// Bonded partners stay listed at any distance (a stretched bond acts until it breaks).
static void buildPairs(const Model& model, State& s, Workspace& ws) {
    const ParticleStore& p = s.particles;
    const int n = p.size();
    const Grid grid = binParticles(p, neighborCellEdge(model, ws.maxRadius), ws);
    ws.indexOfId = indexById(p);

    PairList& old = s.pairs;
    const size_t oldPairs = old.secondId.size();
    // The new list's arrays reuse storage rather than allocate and zero it on the calling thread
    // while the team waits (~4 ms of 44 MB per rebuild at 200 000 pellets): the old list's storage
    // indices, stale now, and the secondId, history and bond arrays of the list before it (kept
    // between rebuilds where the pair loop scatters). The team writes every entry.
    PairList next;
    next.first = std::move(old.first);
    next.second = std::move(old.second);
    next.secondId = std::move(ws.spareSecondId);
    next.history = std::move(ws.spareHistory);
    next.bond = std::move(ws.spareBond);
    releaseStalePairBuffers(old, ws);
    // Broken bonds leave the store; the team points the new pairs at the compacted indices.
    const std::vector<int> bondMap = s.bonds.compact();
    ws.referencePosition.resize(3, n);
    std::vector<int> oldRowOfId(ws.indexOfId.size(), -1);
    for (size_t r = 0; r < old.rowOwnerId.size(); ++r) {
        const ParticleId owner = old.rowOwnerId[r];
        if (owner >= 0 && static_cast<size_t>(owner) < oldRowOfId.size())
            oldRowOfId[owner] = int(r);
    }
    // Calls visit(j) for the old bonded partners of i that the grid search does not reach.
    auto forEachDistantBond = [&](int i, auto&& visit) {
        const int r = oldRowOfId[p.id[i]];
        if (r < 0) return;
        for (int c = old.rowStart[r]; c < old.rowStart[r + 1]; ++c) {
            if (old.bond[c] < 0) continue;
            const ParticleId partner = old.secondId[c];
            if (static_cast<size_t>(partner) >= ws.indexOfId.size()) continue;
            const int j = ws.indexOfId[partner];
            if (j < 0) continue;
            const double range = p.radius[i] + p.radius[j] + model.skin;
            if ((p.position.col(j) - p.position.col(i)).squaredNorm() >= range * range) visit(j);
        }
    };

    next.rowStart.assign(n + 1, 0);
    next.rowOwnerId = p.id;
    // One neighbour search: each thread keeps the sorted rows of its range of particles, then
    // copies them into place once the row offsets are known. Rows depend on i only, so the list
    // is the same for any thread count. The ranges are blocks split by the threads' speeds at the
    // last rebuild (BlockSplit), as the force pass's loops.
    const int nThreads = omp_get_max_threads();
    const int blocks = (n + kSearchBlock - 1) / kSearchBlock;
    ws.searchSplit.rebalance(blocks, nThreads);
    ws.rowsPerThread.resize(nThreads);
    // About as many pairs as last time, plus room to grow without a doubling copy; reserved by the
    // calling thread, so that the rows live in its malloc arena and their memory is reused after
    // the rebuild (another thread's arena keeps it).
    for (int t = 0; t < nThreads; ++t) {
        const BlockRange range = rangeOfThisThread(ws.searchSplit, blocks, t, nThreads);
        const std::int64_t share =
            std::min(n, range.end * kSearchBlock) - std::min(n, range.begin * kSearchBlock);
        ws.rowsPerThread[t].value.clear();
        ws.rowsPerThread[t].value.reserve(oldPairs * share / std::max(n, 1) * 9 / 8 + 64);
    }
#pragma omp parallel num_threads(nThreads)
    {
        const int t = omp_get_thread_num(), team = omp_get_num_threads();
        const BlockRange range = rangeOfThisThread(ws.searchSplit, blocks, t, team);
        const int begin = std::min(n, range.begin * kSearchBlock);
        const int end = std::min(n, range.end * kSearchBlock);
        std::vector<std::pair<ParticleId, int>>& rows = ws.rowsPerThread[t].value;  // reserved
        std::vector<int> hits;
        for (int i = begin; i < end; ++i) {
            const size_t rowBegin = rows.size();
            auto add = [&](int j) { rows.emplace_back(p.id[j], j); };
            forEachNeighbor(p, grid, ws, i, model.skin, hits, add);
            forEachDistantBond(i, add);
            std::sort(rows.begin() + rowBegin, rows.end());
            next.rowStart[i + 1] = static_cast<int>(rows.size() - rowBegin);
        }
        const double searchSeconds = omp_get_wtime() - range.start;
#pragma omp barrier
        // The calling thread allocates, so the list lives in its malloc arena whatever the team.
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
            ws.referencePosition.col(i) = p.position.col(i);
            // Merge walk with the old row of the same owner id: both are sorted by partner id.
            const int r = oldRowOfId[p.id[i]];
            if (r < 0) continue;
            int o = old.rowStart[r];
            const int oEnd = old.rowStart[r + 1];
            for (int c = rowBegin; c < rowEnd && o < oEnd; ++c) {
                while (o < oEnd && old.secondId[o] < next.secondId[c]) ++o;
                if (o < oEnd && old.secondId[o] == next.secondId[c]) {
                    next.history[c] = old.history[o];
                    next.bond[c] = old.bond[o] >= 0 ? bondMap[old.bond[o]] : -1;
                }
            }
        }
        // (its own work, not the waits at the barriers)
        if (team == nThreads)
            ws.searchSplit.seconds[t] = searchSeconds + omp_get_wtime() - copyStart;
    }
    for (auto& rows : ws.rowsPerThread) std::vector<std::pair<ParticleId, int>>().swap(rows.value);
    const int nPairs = next.rowStart[n];

    // Incoming lists: for each particle, the pairs where it is `second`, in owner-id order. Only
    // the per-pair buffers' sums read them: with storage in id order the pair loop scatters.
    ws.storageInIdOrder = std::is_sorted(p.id.begin(), p.id.end());
    if (!ws.storageInIdOrder) {
        next.incomingStart.assign(n + 1, 0);
        for (int c = 0; c < nPairs; ++c) ++next.incomingStart[next.second[c] + 1];
        std::partial_sum(next.incomingStart.begin(), next.incomingStart.end(),
                         next.incomingStart.begin());
        next.incoming.resize(nPairs);
        std::vector<int> fill(next.incomingStart.begin(), next.incomingStart.end() - 1);
        for (int id = 0; id < static_cast<int>(ws.indexOfId.size()); ++id) {
            const int i = ws.indexOfId[id];
            if (i < 0) continue;
            for (int c = next.rowStart[i]; c < next.rowStart[i + 1]; ++c)
                next.incoming[fill[next.second[c]]++] = c;
        }
    }
    // Where the pair loop scatters, a step holds no per-pair buffers, and keeping this list's
    // arrays for the next rebuild leaves the peak where it was, at the rebuild (old list + new
    // list + rows); with the buffers it would raise it, and they are freed.
    // The grid's copies (36 B per particle) serve the search only, and are kept on the same terms.
    if (ws.storageInIdOrder) {
        ws.spareSecondId = std::move(old.secondId);
        ws.spareHistory = std::move(old.history);
        ws.spareBond = std::move(old.bond);
    } else {
        std::vector<double>().swap(ws.cellX);
        std::vector<double>().swap(ws.cellY);
        std::vector<double>().swap(ws.cellZ);
        std::vector<double>().swap(ws.cellRadius);
        std::vector<ParticleId>().swap(ws.cellId);
    }
    s.pairs = std::move(next);
    ws.displacementCentre.setZero();  // every d = x − x_ref is 0 now
    ws.needsRebuild = false;
    ++s.neighborBuilds;
}

/// Reach of the wall contact list beyond contact [m]: a particle moves at most a skin between its
/// rebuilds (a bound on the fastest one's path, summed over the drifts since, triggers one), and a
/// wall at most half the skin.
static double wallReach(const Model& model) {
    return 1.5 * model.skin;
}

/// Whether a particle of radius r at x may touch wall w after moving, relative to the wall, by less
/// than `reach`: the overlap of wallContact (the same formulas) exceeds −reach.
static bool withinReach(const Wall& w, const Vec3& x, double r, double reach) {
    if (w.kind == Wall::Kind::kPlane) return r - (x - w.point).dot(w.normal) > -reach;
    if (x.z() < w.zMin - reach || x.z() > w.zMax + reach) return false;
    Vec3 radial = x - w.point;
    radial.z() = 0.0;
    return r - (w.radius - std::sqrt(radial.squaredNorm())) > -reach;
}

static Workspace::WallPlacement placementOf(const Wall& w) {
    return {w.kind, w.enabled, w.point, w.normal, w.radius, w.zMin, w.zMax};
}

/// True when a wall moved more than half the skin since the wall list was built, or changed in
/// any other way (enabled, kind, shape, extent, count).
static bool wallsLeftTheirReach(const Model& model, const State& s, const Workspace& ws) {
    if (ws.wallsAtBuild.size() != s.walls.size()) return true;
    const double halfSkin = 0.5 * model.skin;
    for (size_t w = 0; w < s.walls.size(); ++w) {
        const Wall& now = s.walls[w];
        const Workspace::WallPlacement& then = ws.wallsAtBuild[w];
        if (now.kind != then.kind || now.enabled != then.enabled || now.normal != then.normal ||
            now.radius != then.radius || now.zMin != then.zMin || now.zMax != then.zMax ||
            (now.point - then.point).squaredNorm() > halfSkin * halfSkin)
            return true;
    }
    return false;
}

/// Rebuilds the wall contact list: each particle lists the enabled walls within reach, carrying
/// the history over; a disabled wall keeps a particle's non-zero history (it touches nothing and
/// leaves the history as it was, as it always has). Unlisted pairs are out of reach until the next
/// rebuild, so their history stays zero, as the force evaluation would have left it.
static void buildWallContacts(const Model& model, State& s, Workspace& ws) {
    const ParticleStore& p = s.particles;
    const int n = p.size();
    const int nWalls = static_cast<int>(s.walls.size());
    const double reach = wallReach(model);
    const WallContactList& old = s.wallContacts;
    auto listed = [&](int i, int w) {
        const Wall& wall = s.walls[w];
        if (wall.enabled) return withinReach(wall, p.position.col(i), p.radius[i], reach);
        const ContactHistory* h = old.find(i, w);
        return h != nullptr && !h->isZero();
    };
    WallContactList next;
    next.start.assign(n + 1, 0);
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
    for (int i = 0; i < n; ++i) {
        int count = 0;
        for (int w = 0; w < nWalls; ++w) count += listed(i, w);
        next.start[i + 1] = count;
    }
    std::partial_sum(next.start.begin(), next.start.end(), next.start.begin());
    next.wall.resize(next.start[n]);
    next.history.assign(next.start[n], ContactHistory{});
#pragma omp parallel for schedule(static) if (n > kParallelThreshold)
    for (int i = 0; i < n; ++i) {
        int k = next.start[i];
        for (int w = 0; w < nWalls; ++w) {
            if (!listed(i, w)) continue;
            next.wall[k] = w;
            if (const ContactHistory* h = old.find(i, w)) next.history[k] = *h;
            ++k;
        }
    }
    s.wallContacts = std::move(next);
    ws.wallsAtBuild.clear();
    for (const Wall& w : s.walls) ws.wallsAtBuild.push_back(placementOf(w));
    ws.pathSinceWallBuild = 0.0;
    ++ws.wallListBuilds;
}

namespace {

/// Result of one body–body or body–wall contact, on the first body.
struct ContactResult {
    Vec3 force = Vec3::Zero();       ///< [N]
    Vec3 torqueAxis = Vec3::Zero();  ///< n × F_t; torque = R·(n × F_t) [N]
    double normalForce = 0.0;        ///< [N]
    double effectiveMass = 0.0;      ///< m_eff, for the time-step rule [kg]
    double stiffness = 0.0;          ///< k_eff, for the time-step rule (none when ≤ 0) [N/m]
    double loadingForce = 0.0;       ///< f(δ), for bond formation [N]
    bool bondBroke = false;
};

/// Contact of body 1 with body 2 along unit normal n (from 1 towards 2) at overlap δ: normal law
/// (paper or plastic variant) and Cundall–Strack friction. vRel: velocity of body 1 relative to
/// body 2 at the contact point [m/s]. Updates the contact's history.
[[gnu::always_inline]] inline ContactResult contactForce(const Model& model, const ContactLaw& law,
                                                         double mu, double overlap, const Vec3& n,
                                                         const Vec3& vRel, double mEff, double dt,
                                                         ContactHistory& h) {
    ContactResult out;
    const double overlapRate = vRel.dot(n);  // > 0 while the bodies approach
    const NormalForce normal = model.unloading == Unloading::kPaper
                                   ? paperNormalForce(law, overlap, overlapRate)
                                   : plasticNormalForce(law, overlap, h.maxOverlap);
    const Vec3 vt = vRel - overlapRate * n;
    const double kt = tangentialStiffness(normal.loadingStiffness);
    const Vec3 ft = tangentialForce(h.tangential, n, vt, dt, kt, mu, normal.force);
    out.force = -normal.force * n + ft;
    out.torqueAxis = n.cross(ft);
    out.normalForce = normal.force;
    out.effectiveMass = mEff;
    out.stiffness = normal.stiffness;
    out.loadingForce = normal.loadingForce;
    return out;
}

/// A bonded pair at centre distance r: the bond force of MODEL.md §4 along the normal instead of
/// the collision, B' as for collisions (paper variant: 1 while |r − R_r| grows, B while it
/// shrinks) or, with plastic unloading, B' = 1 plus a viscous term −c·ṙ, c = ζ·2·√(m_eff·k_eff).
/// Friction acts while r < S, capped by μ·|F|. Flags a break (the bond transmits more tension
/// than F_BMax); the broken pair carries no force in this step.
[[gnu::always_inline]] inline ContactResult bondedPairForce(
    const Model& model, const ContactLaw& law, double mu, BondStore& bonds, int b, double touching,
    double r, const Vec3& n, const Vec3& vRel, double mEff, double dt, ContactHistory& h) {
    ContactResult out;
    const BondShape shape = bonds.shape(b);
    const BondForce bf = bondForce(law, touching, shape, r);
    const double rRate = -vRel.dot(n);  // dr/dt
    double applied = bf.force;
    if (model.unloading == Unloading::kPaper) {
        const bool movingAwayFromRest = (r - shape.relaxedDistance) * rRate >= 0.0;
        applied *= movingAwayFromRest ? 1.0 : law.B;
    }
    out.effectiveMass = mEff;
    out.stiffness = bf.stiffness;
    if (bondBreaks(applied, shape.breakForce)) {
        out.bondBroke = true;
        bonds.force[b] = 0.0;
        return out;
    }
    double normal = applied;
    if (model.unloading == Unloading::kPlastic)
        normal -= model.bond.dampingRatio * 2.0 * std::sqrt(mEff * bf.stiffness) * rRate;
    Vec3 ft = Vec3::Zero();
    if (r < touching) {
        const Vec3 vt = vRel + rRate * n;
        ft = tangentialForce(h.tangential, n, vt, dt, tangentialStiffness(bf.loadingStiffness), mu,
                             applied);
    } else {
        h.tangential.setZero();
    }
    bonds.force[b] = applied;
    out.force = -normal * n + ft;
    out.torqueAxis = n.cross(ft);
    out.normalForce = applied;
    return out;
}

/// The bonded kernel's entry e as bondedPairForce returns it (plastic unloading) but for the step
/// limit, which the kernel takes over all its entries; takes over its ξ and the bond's applied
/// force, as bondedPairForce writes them.
[[gnu::always_inline]] inline ContactResult kernelResult(const BondedKernelOutput& o, int e,
                                                         BondStore& bonds, int b,
                                                         ContactHistory& h) {
    ContactResult out;  // (no stiffness: the kernel took its step limit, minMassPerStiffness)
    out.bondBroke = o.broke[e] != 0.0;
    h.tangential = Vec3(o.xi0[e], o.xi1[e], o.xi2[e]);
    bonds.force[b] = o.applied[e];
    out.force = Vec3(o.fx[e], o.fy[e], o.fz[e]);
    out.torqueAxis = Vec3(o.ax[e], o.ay[e], o.az[e]);
    out.normalForce = o.applied[e];
    return out;
}

/// The contact kernel's touching pair k as contactForce returns it (plastic unloading) but for the
/// step limit, which the kernel takes over its touching pairs; takes over its ξ and δ_max, as
/// contactForce writes them.
[[gnu::always_inline]] inline ContactResult contactKernelResult(const ContactKernelOutput& o, int k,
                                                                ContactHistory& h) {
    ContactResult out;
    h.tangential = Vec3(o.xi0[k], o.xi1[k], o.xi2[k]);
    h.maxOverlap = o.maxOverlap[k];
    out.force = Vec3(o.fx[k], o.fy[k], o.fz[k]);
    out.torqueAxis = Vec3(o.ax[k], o.ay[k], o.az[k]);
    out.loadingForce = o.loadingForce[k];
    return out;
}

/// After the parallel pair loop: forms and breaks bonds in contact order (the same for any thread
/// count), counts re-formings, logs breaks.
void applyBondEvents(const Model& model, State& s, Workspace& ws) {
    BondStore& bonds = s.bonds;
    PairList& pl = s.pairs;
    const ParticleStore& p = s.particles;
    for (const auto& [reformed] : ws.reformedPerThread) bonds.reformed += reformed;
    // The events go in pair order, whichever thread found them.
    auto inPairOrder =
        [](const std::vector<ThreadSlot<std::vector<Workspace::BondEvent>>>& perThread,
           std::vector<Workspace::BondEvent>& all) -> const std::vector<Workspace::BondEvent>& {
        all.clear();
        for (const auto& [events] : perThread) all.insert(all.end(), events.begin(), events.end());
        std::sort(all.begin(), all.end(),
                  [](const Workspace::BondEvent& a, const Workspace::BondEvent& b) {
                      return a.pair < b.pair;
                  });
        return all;
    };
    for (const Workspace::BondEvent& e : inPairOrder(ws.brokenPerThread, ws.bondEvents)) {
        const int b = pl.bond[e.pair];
        const int i = pl.first[e.pair], j = pl.second[e.pair];
        bonds.alive[b] = 0;
        ++bonds.broken;
        bonds.brokenLog.push_back({s.time, bonds.idA[b], bonds.idB[b],
                                   0.5 * (p.position.col(i) + p.position.col(j)),
                                   bonds.breakForce[b]});
        pl.bond[e.pair] = -1;
        // The pair goes on as an unbonded contact carrying no force at its current overlap.
        const double overlap =
            p.radius[i] + p.radius[j] - (p.position.col(j) - p.position.col(i)).norm();
        pl.history[e.pair].maxOverlap =
            overlap > 0.0
                ? maxOverlapForZeroForce(model.pairLaw(p.material[i], p.material[j]), overlap)
                : 0.0;
    }
    for (const Workspace::BondEvent& e : inPairOrder(ws.formedPerThread, ws.bondEvents)) {
        const int i = pl.first[e.pair], j = pl.second[e.pair];
        pl.bond[e.pair] = bonds.add(p.id[i], p.id[j], e.shape, s.time);
        ++bonds.formed;
    }
}

/// Contact of particle i with wall w, or none. Normal n points from the particle to the wall.
[[gnu::always_inline]] inline ContactResult wallContact(const Model& model, const Wall& w,
                                                        const ParticleStore& p, int i, double dt,
                                                        ContactHistory& h) {
    if (!w.enabled) return {};
    const Vec3 x = p.position.col(i);
    const double r = p.radius[i];
    double overlap = 0.0;
    Vec3 n = Vec3::Zero();  // (set wherever the particle overlaps the wall)
    if (w.kind == Wall::Kind::kPlane) {
        const double gap = (x - w.point).dot(w.normal);
        overlap = r - gap;
        n = -w.normal;
    } else {
        Vec3 radial = x - w.point;
        radial.z() = 0.0;
        const double rho2 = radial.squaredNorm();
        // Clearly inside (a margin far above rounding): no contact, and no square root.
        const double inside = (w.radius - r) * (1.0 - 1e-9);
        if (x.z() < w.zMin || x.z() > w.zMax || (inside > 0.0 && rho2 < inside * inside))
            overlap = -1.0;
        else {
            const double rho = std::sqrt(rho2);
            overlap = r - (w.radius - rho);
            n = rho > 0.0 ? Vec3(radial / rho) : Vec3::UnitX();
        }
    }
    if (overlap <= 0.0) {
        h = ContactHistory{};
        return {};
    }
    const Vec3 vRel = p.velocity.col(i) - w.velocity + r * Vec3(p.angularVelocity.col(i)).cross(n);
    const int mp = p.material[i];
    return contactForce(model, model.pairLaw(w.material, mp), model.pairFriction(w.material, mp),
                        overlap, n, vRel, p.mass[i], dt, h);
}

/// The contact history a force evaluation works on: the stored one, or a copy of it.
template <bool kAdvanceHistory>
[[gnu::always_inline]] inline ContactHistory& historyToUse(ContactHistory& stored,
                                                           ContactHistory& scratch) {
    if constexpr (kAdvanceHistory) {
        return stored;
    } else {
        scratch = stored;
        return scratch;
    }
}

/// Order of the wall totals' sums: by wall, then by particle id (a function object, so that the
/// sort inlines it).
constexpr auto byWallThenId = [](const Workspace::WallTouch& a, const Workspace::WallTouch& b) {
    return a.wall != b.wall ? a.wall < b.wall : a.id < b.id;
};

/// Orders one thread's wall touches by (wall, id), as byWallThenId sorts them. They arrive in
/// storage order, walls ascending within a particle: a stable counting sort by wall, then each
/// wall's run sorted by id unless it already is (storage is id order until a bed is re-sorted along
/// the Z curve, e.g. always in the paper's tablet). Keys are unique (a particle touches a wall
/// once), so the result is the sorted order whichever way it was reached.
static void orderByWallThenId(std::vector<Workspace::WallTouch>& touches,
                              std::vector<Workspace::WallTouch>& scratch, int nWalls) {
    constexpr int kMaxCountedWalls = 16;
    if (nWalls > kMaxCountedWalls) {
        std::sort(touches.begin(), touches.end(), byWallThenId);
        return;
    }
    std::array<int, kMaxCountedWalls + 1> start{};
    for (const Workspace::WallTouch& t : touches) ++start[t.wall + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    scratch.resize(touches.size());
    std::array<int, kMaxCountedWalls + 1> fill = start;
    for (const Workspace::WallTouch& t : touches) scratch[fill[t.wall]++] = t;
    const auto byId = [](const Workspace::WallTouch& x, const Workspace::WallTouch& y) {
        return x.id < y.id;
    };
    for (int w = 0; w < nWalls; ++w) {
        const auto first = scratch.begin() + start[w], last = scratch.begin() + start[w + 1];
        if (!std::is_sorted(first, last, byId)) std::sort(first, last, byId);
    }
    touches.swap(scratch);
}

/// Whether this step's pairs go through the vector kernels: plastic unloading (the kernels' law),
/// one pellet material (one set of constants), and a processor with vector gathers (AVX2 or
/// AVX-512; without them the bonded kernel's generic loop ran ~10 % slower than the scalar one).
static bool usesPairKernels(const Model& model, const State& s) {
    const ParticleStore& p = s.particles;
    return model.vectorKernel && widestKernelIsa() != KernelIsa::kGeneric &&
           model.unloading == Unloading::kPlastic && p.size() > 0 &&
           std::all_of(p.material.begin(), p.material.end(),
                       [&](std::uint8_t m) { return m == p.material.front(); });
}

namespace {

/// Particles per block of the per-particle loop (their wall contacts go through the wall kernel
/// together).
constexpr int kParticleBlock = 512;

/// Pairs per block of the pair loop: each block's unbonded and bonded pairs go through the vector
/// kernels together, their results stay in the cache until the loop takes them.
constexpr int kPairBlock = 512;

/// From this many pairs on (a bed of ~25 000 pellets and more, whose pairs and particles, ~30 MB,
/// outgrow the L3), the contact kernel asks for the lines of the pairs a block ahead
/// (ContactKernelInput::prefetchAhead): the particles of pair c + kPairBlock and the history of
/// c + kPairBlock / 2 while it evaluates pair c. Below it the data stay in the L3, and the requests
/// cost more than they save (docs/performance.md).
constexpr int kPrefetchMinPairs = 1 << 17;

}  // namespace

// The kernels read ξ as doubles 0–2 and δ_max as double 3 of each 4-double history.
static_assert(sizeof(ContactHistory) == 4 * sizeof(double) &&
              offsetof(ContactHistory, tangential) == 0 &&
              offsetof(ContactHistory, maxOverlap) == 3 * sizeof(double));

/// The pair list and particle arrays the pair kernels read this step.
static PairArrays pairArrays(const State& s) {
    const PairList& pl = s.pairs;
    const ParticleStore& p = s.particles;
    return {pl.first.data(),
            pl.second.data(),
            p.position.data(),
            p.velocity.data(),
            p.angularVelocity.data(),
            p.radius.data(),
            p.mass.data(),
            reinterpret_cast<const double*>(pl.history.data()),
            pl.size()};
}

/// The contact kernel's input for this step (its pair list is each block's, set per block).
static ContactKernelInput contactBatch(const Model& model, const State& s, double dt) {
    const int m = s.particles.material.front();
    const ContactLaw& law = model.pairLaw(m, m);
    ContactKernelInput in{
        nullptr, pairArrays(s), law.k, law.a, law.A, law.B, model.pairFriction(m, m), dt};
    if (s.pairs.size() >= kPrefetchMinPairs) in.prefetchAhead = kPairBlock;
    return in;
}

/// The bonded kernel's input for this step (its pair list is each block's, set per block).
static BondedKernelInput bondedBatch(const Model& model, const State& s, double dt) {
    const int m = s.particles.material.front();
    const ContactLaw& law = model.pairLaw(m, m);
    return {nullptr,
            pairArrays(s),
            s.pairs.bond.data(),
            s.bonds.formDistance.data(),
            s.bonds.relaxedDistance.data(),
            s.bonds.breakForce.data(),
            law.k,
            law.a,
            law.A,
            model.bond.dampingRatio,
            model.pairFriction(m, m),
            dt,
            model.bond.reformLimit};
}

/// The wall kernel's memo of exp(a·δ_max), at least n entries (new ones hold no argument). (Pairs
/// have none: its 16 B per pair would add ~10 % to a large bed's memory, for the few unbonded
/// pairs of a tablet.)
static ExpMemo wallExpMemo(Workspace& ws, int n) {
    if (ws.wallExpArgument.size() < static_cast<size_t>(n)) {
        ws.wallExpArgument.resize(n, std::numeric_limits<double>::quiet_NaN());
        ws.wallExpValue.resize(n);
    }
    return {ws.wallExpArgument.data(), ws.wallExpValue.data()};
}

/// The wall kernel's input for this step: every wall with its law against the pellet material,
/// the particle of every wall-list entry and the exp memo (ws.wallLanes, ws.wallEntryParticle,
/// ws.wallExpArgument/Value).
static WallKernelInput wallBatch(const Model& model, const State& s, Workspace& ws, double dt) {
    const ParticleStore& p = s.particles;
    const int m = p.material.front();
    ws.wallLanes.clear();
    for (const Wall& w : s.walls) {
        const ContactLaw& law = model.pairLaw(w.material, m);
        ws.wallLanes.push_back({w.kind == Wall::Kind::kPlane ? 1.0 : 0.0, w.enabled ? 1.0 : 0.0,
                                w.point.x(), w.point.y(), w.point.z(), w.normal.x(), w.normal.y(),
                                w.normal.z(), w.radius, w.zMin, w.zMax, w.velocity.x(),
                                w.velocity.y(), w.velocity.z(), law.k, law.a, law.A, law.B,
                                model.pairFriction(w.material, m)});
    }
    const WallContactList& wc = s.wallContacts;
    ws.wallEntryParticle.resize(wc.wall.size());  // (filled by each block of the particle loop)
    return {ws.wallEntryParticle.data(),
            wc.wall.data(),
            ws.wallLanes.data(),
            p.position.data(),
            p.velocity.data(),
            p.angularVelocity.data(),
            p.radius.data(),
            reinterpret_cast<const double*>(wc.history.data()),
            dt,
            wallExpMemo(ws, static_cast<int>(wc.wall.size()))};
}

/// The wall kernel's entry k (from its block's first) as wallContact returns it; t counts the
/// block's touching entries taken so far. Takes over ξ and δ_max, or resets them when apart, as
/// wallContact does; a disabled wall leaves them.
[[gnu::always_inline]] inline ContactResult wallKernelResult(const WallKernelOutput& o, int k,
                                                             int& t, double mass,
                                                             ContactHistory& h) {
    if (o.status[k] == 0.0) return {};
    if (o.status[k] == 1.0) {
        h = ContactHistory{};
        return {};
    }
    const int u = t++;
    h.tangential = Vec3(o.xi0[u], o.xi1[u], o.xi2[u]);
    h.maxOverlap = o.maxOverlap[u];
    ContactResult out;
    out.force = Vec3(o.fx[u], o.fy[u], o.fz[u]);
    out.torqueAxis = Vec3(o.ax[u], o.ay[u], o.az[u]);
    out.normalForce = o.normal[u];
    out.effectiveMass = mass;
    out.stiffness = o.stiffness[u];
    return out;
}

/// The scatter's sums for the particle whose row the one-thread pair loop is in (its force, its
/// sum of n × F_t, its contacts), kept out of memory while the row lasts: a row's pairs come one
/// after another and no pair of the row adds to its own first particle through the partner side,
/// so these are the sums the loop would have stored, added in the same order. (Each pair adding
/// into the stored column waited on the previous pair's store.)
struct RowSums {
    int owner = -1;
    Vec3 force = Vec3::Zero(), torqueAxis = Vec3::Zero();
    int contacts = 0;
    /// Stores the sums of the present row's particle, and loads particle i's (none for i < 0).
    [[gnu::always_inline]] void moveTo(int i, ParticleStore& p, std::vector<int>& coordination) {
        if (owner >= 0) {
            p.force.col(owner) = force;
            p.torque.col(owner) = torqueAxis;
            coordination[owner] = contacts;
        }
        owner = i;
        if (i < 0) return;
        force = p.force.col(i);
        torqueAxis = p.torque.col(i);
        contacts = coordination[i];
    }
    /// One touching pair of the row: its force and n × F_t on the row's particle.
    [[gnu::always_inline]] void add(const Vec3& pairForce, const Vec3& pairTorqueAxis) {
        force += pairForce;
        torqueAxis += pairTorqueAxis;
        ++contacts;
    }
};

/// A touching pair's result on its partner j (the scatter, in j's sum order): −F, +n × F_t and
/// one contact more.
[[gnu::always_inline]] inline void addToPartner(ParticleStore& p, std::vector<int>& coordination,
                                                int j, const Vec3& force, const Vec3& torqueAxis) {
    p.force.col(j) -= force;
    p.torque.col(j) += torqueAxis;
    ++coordination[j];
}

}  // namespace

void BlockSplit::rebalance(int blocks, int threads) {
    const bool fresh =
        static_cast<int>(bounds.size()) != threads + 1 ||
        static_cast<int>(share.size()) != threads || static_cast<int>(seconds.size()) != threads ||
        std::any_of(seconds.begin(), seconds.end(), [](double t) { return !(t > 0.0); });
    if (fresh) {
        share.assign(threads, 1.0 / threads);
    } else {
        // Blocks per second of each thread (one with no blocks counts as one, so that it keeps a
        // share it can measure), then halfway from the last shares to the rates' shares.
        std::vector<double> rate(threads);
        double sum = 0.0;
        for (int t = 0; t < threads; ++t) {
            rate[t] = std::max(bounds[t + 1] - bounds[t], 1) / seconds[t];
            sum += rate[t];
        }
        for (int t = 0; t < threads; ++t) share[t] = 0.5 * share[t] + 0.5 * rate[t] / sum;
    }
    bounds.assign(threads + 1, 0);
    double cumulative = 0.0;
    for (int t = 0; t + 1 < threads; ++t) {
        cumulative += share[t];
        bounds[t + 1] =
            std::clamp(static_cast<int>(std::lround(cumulative * blocks)), bounds[t], blocks);
    }
    bounds[threads] = blocks;
    seconds.assign(threads, 0.0);
}

namespace {

/// Asks for the histories of the next block's pairs [c1, c1 + (c1 − c0)) to be brought into the
/// cache while this block runs. The kernels gather the touching pairs' histories, about every
/// other pair's, and the processor's own prefetcher does not follow gathers: their misses were
/// the largest single stall of the 20 000 bed's step. Not for a list whose histories fit the L2
/// (1 MB here; the paper tablet's take 0.1 MB).
static void prefetchNextHistories(const PairList& pl, int c0, int c1) {
    constexpr int kMinPairs = (1 << 20) / sizeof(ContactHistory);
    if (pl.size() < kMinPairs) return;
    const char* history = reinterpret_cast<const char*>(pl.history.data());
    const int end = std::min(pl.size(), c1 + (c1 - c0));
    constexpr int kPairsPerLine = 64 / sizeof(ContactHistory);
    for (int c = c1; c < end; c += kPairsPerLine)
        __builtin_prefetch(history + sizeof(ContactHistory) * static_cast<std::size_t>(c));
}

/// Waits until `flag`, which another thread of the team sets by release stores, is above `value`
/// (spinning first: the wait is short where the team has a core per thread).
static void waitUntilAbove(int& flag, int value) {
    const std::atomic_ref<int> published(flag);
    for (int spins = 0; published.load(std::memory_order_acquire) <= value; ++spins)
        if (spins > 1000) std::this_thread::yield();
}

/// Thread t's first pair whose partner lies in a later segment, from what the later segments'
/// threads listed (CrossingPairs: the pairs from segment t into theirs begin at
/// firstOfSegment[t], in pair order); `none` if there is no such pair, −1 while a later thread
/// has not listed yet.
static int firstCrossingPairIfListed(Workspace& ws, int t, int none) {
    int first = none;
    for (size_t v = t + 1; v < ws.crossingPerThread.size(); ++v) {
        Workspace::CrossingPairs& theirs = ws.crossingPerThread[v];
        if (std::atomic_ref<int>(theirs.listed).load(std::memory_order_acquire) == 0) return -1;
        const int k = theirs.firstOfSegment[t];
        if (k < theirs.firstOfSegment[t + 1]) first = std::min(first, theirs.pairs[k]);
    }
    return first;
}

/// Runs the two kernels on the block's batches of unbonded and bonded pairs (a kernel with no
/// pairs reports no step limit).
static void runPairKernels(const ContactKernelInput& contact, const BondedKernelInput& bonded,
                           Workspace::PairBlock& block) {
    block.touchingCount = 0;
    block.contact.minMassPerStiffness = std::numeric_limits<double>::infinity();
    if (block.contactCount > 0) {
        ContactKernelInput in = contact;
        in.pair = block.contactPairs.data();
        block.touchingCount = evaluateContactPairs(in, block.contact, block.contactCount);
    }
    block.bonded.minMassPerStiffness = std::numeric_limits<double>::infinity();
    if (block.bondedCount > 0) {
        BondedKernelInput in = bonded;
        in.pair = block.bondedPairs.data();
        evaluateBondedPairs(in, block.bonded, 0, block.bondedCount);
    }
}

/// Whether a parallel region opened here runs on `threads` threads, as a team's scatter needs
/// (every segment has its thread, and threads wait for each other's crossing pairs): not where
/// the runtime may give fewer (dynamic adjustment, a thread limit, a region nested in an active
/// one, which gets one thread).
static bool regionGetsEveryThread(int threads) {
    return !omp_get_dynamic() && omp_get_thread_limit() >= threads &&
           omp_get_active_level() < omp_get_max_active_levels();
}

/// Puts the pairs pairAt(0 … count − 1) into the block's batches of unbonded and bonded pairs,
/// in order, leaving out those for which leftOut(c) holds, and runs the kernels on them.
template <class PairAt, class LeftOut>
static void batchAndEvaluate(const PairList& pl, const ContactKernelInput& contact,
                             const BondedKernelInput& bonded, int count, PairAt pairAt,
                             LeftOut leftOut, Workspace::PairBlock& block) {
    int nContact = 0, nBonded = 0, nLeftOut = 0;
    for (int q = 0; q < count; ++q) {
        const int c = pairAt(q);
        if (leftOut(c)) {
            block.leftOutPairs[nLeftOut++] = c;
            continue;
        }
        if (pl.bond[c] < 0)
            block.contactPairs[nContact++] = c;
        else
            block.bondedPairs[nBonded++] = c;
    }
    block.contactCount = nContact;
    block.bondedCount = nBonded;
    block.leftOutCount = nLeftOut;
    runPairKernels(contact, bonded, block);
}

/// The kernels on the block's pairs [c0, c1), split into unbonded and bonded ones (pair order
/// kept). Pairs whose partner's index is `crossingFrom` or above are left out: a team's scatter
/// has their partners' threads evaluate them (crossing pairs; INT_MAX: no such pairs).
static void evaluatePairBlock(const PairList& pl, const ContactKernelInput& contact,
                              const BondedKernelInput& bonded, int c0, int c1, int crossingFrom,
                              Workspace::PairBlock& block) {
    prefetchNextHistories(pl, c0, c1);
    const auto inRange = [c0](int q) { return c0 + q; };
    if (crossingFrom == std::numeric_limits<int>::max())
        batchAndEvaluate(
            pl, contact, bonded, c1 - c0, inRange, [](int) { return false; }, block);
    else
        batchAndEvaluate(
            pl, contact, bonded, c1 - c0, inRange,
            [&](int c) { return pl.second[c] >= crossingFrom; }, block);
}

/// The same for the listed pairs [pairs, pairs + count), count ≤ kPairBlock.
static void evaluatePairList(const PairList& pl, const ContactKernelInput& contact,
                             const BondedKernelInput& bonded, const int* pairs, int count,
                             Workspace::PairBlock& block) {
    batchAndEvaluate(
        pl, contact, bonded, count, [pairs](int q) { return pairs[q]; }, [](int) { return false; },
        block);
}

/// The histories of a block of unbonded pairs as the scatter leaves them: a fresh history and the
/// touching flag for every pair, then ξ and δ_max from the kernel for the touching ones. Neither
/// loop branches on whether a pair touches (close to a coin toss in a dense bed: a select
/// between the two results compiled to a branch, which mispredicted).
static void storeUnbondedHistories(const Workspace::PairBlock& block, PairList& pl, Workspace& ws) {
    const ContactKernelOutput& o = block.contact;
    double* __restrict history = reinterpret_cast<double*>(pl.history.data());
    std::uint8_t* __restrict touchingOut = ws.pairTouching.data();
    const int* __restrict pairs = block.contactPairs.data();
    const double* __restrict touching = o.touching.data();
    for (int e = 0; e < block.contactCount; ++e) {
        const int c = pairs[e];
        history[4 * c] = history[4 * c + 1] = history[4 * c + 2] = history[4 * c + 3] = 0.0;
        touchingOut[c] = static_cast<std::uint8_t>(touching[e] != 0.0);
    }
    const int* __restrict touchingPair = o.touchingPair.data();
    const double* __restrict xi0 = o.xi0.data();
    const double* __restrict xi1 = o.xi1.data();
    const double* __restrict xi2 = o.xi2.data();
    const double* __restrict maxOverlap = o.maxOverlap.data();
    for (int k = 0; k < block.touchingCount; ++k) {
        const int c = touchingPair[k];
        history[4 * c] = xi0[k];
        history[4 * c + 1] = xi1[k];
        history[4 * c + 2] = xi2[k];
        history[4 * c + 3] = maxOverlap[k];
    }
}

/// The block's unbonded pairs' results stored as the pair loop stores them with the per-pair
/// buffers: ξ and δ_max into the history, the force and n × F_t into the buffers, the touching
/// flag; an apart pair gets a fresh history and zero force. Every pair's history and force are
/// first zeroed, then the touching pairs' results written (storeUnbondedHistories does the same
/// without the buffers): no loop branches on whether a pair touches.
static void storeUnbondedResults(const Workspace::PairBlock& block, PairList& pl, Workspace& ws) {
    storeUnbondedHistories(block, pl, ws);
    const ContactKernelOutput& o = block.contact;
    double* __restrict force = ws.pairForce.data();
    double* __restrict axis = ws.pairTorqueAxis.data();
    const int* __restrict pairs = block.contactPairs.data();
    for (int e = 0; e < block.contactCount; ++e) {
        const int c = pairs[e];
        force[3 * c] = force[3 * c + 1] = force[3 * c + 2] = 0.0;
        axis[3 * c] = axis[3 * c + 1] = axis[3 * c + 2] = 0.0;
    }
    const int* __restrict touchingPair = o.touchingPair.data();
    for (int k = 0; k < block.touchingCount; ++k) {
        const int c = touchingPair[k];
        force[3 * c] = o.fx[k];
        force[3 * c + 1] = o.fy[k];
        force[3 * c + 2] = o.fz[k];
        axis[3 * c] = o.ax[k];
        axis[3 * c + 1] = o.ay[k];
        axis[3 * c + 2] = o.az[k];
    }
}

/// The bonds the block's touching unbonded pairs form (MODEL.md §4: f(δ) above the threshold),
/// in pair order, shaped at the current distance; none where bonds are off.
static void formBondsOfBlock(const Model& model, const ParticleStore& p, const PairList& pl,
                             const Workspace::PairBlock& block,
                             std::vector<Workspace::BondEvent>& formed) {
    if (!model.bondsEnabled) return;
    const ContactKernelOutput& o = block.contact;
    for (int k = 0; k < block.touchingCount; ++k) {
        if (!bondForms(model.bond, o.loadingForce[k])) continue;
        const int c = o.touchingPair[k];
        formed.push_back(
            {c, shapeBond(model.bond, p.radius[pl.first[c]], p.radius[pl.second[c]], o.dist[k])});
    }
}

/// Pair c's result r, where it is entry e of its block's kernel batch (block null: no kernels)
/// and nextTouching counts the batch's touching unbonded pairs taken so far; its history advanced
/// (kAdvanceHistory), its bond events recorded as thread t's. Returns whether the pair touches.
template <bool kAdvanceHistory>
[[gnu::always_inline]] inline bool evaluatePair(const Model& model, State& s, Workspace& ws, int t,
                                                double dt, int c, int i, int j, int bond,
                                                const Workspace::PairBlock* block, int e,
                                                int& nextTouching, ContactResult& r) {
    const ParticleStore& p = s.particles;
    PairList& pl = s.pairs;
    ContactHistory scratch;
    ContactHistory& h = historyToUse<kAdvanceHistory>(pl.history[c], scratch);
    double dist = 0.0;
    bool touching = true;
    bool reforms = false;  // a bonded pair pressed past Eq. 4's limit
    if (block && bond < 0) {
        touching = block->contact.touching[e] != 0.0;
        if (touching) {
            const int k = nextTouching++;
            r = contactKernelResult(block->contact, k, h);
            dist = block->contact.dist[k];
        }
    } else if (block && block->bonded.dist[e] != 0.0) {
        // (coincident centres, no normal, take the scalar path, which skips the pair)
        r = kernelResult(block->bonded, e, s.bonds, bond, h);
        dist = block->bonded.dist[e];
        reforms = block->bonded.reforms[e] != 0.0;
    } else {
        const Vec3 d = p.position.col(j) - p.position.col(i);
        const double sumR = p.radius[i] + p.radius[j];
        const double dist2 = d.squaredNorm();
        touching = !((bond < 0 && dist2 >= sumR * sumR) || dist2 == 0.0);
        if (touching) {
            dist = std::sqrt(dist2);
            const Vec3 nrm = d / dist;
            const Vec3 vRel = p.velocity.col(i) - p.velocity.col(j) +
                              (p.radius[i] * Vec3(p.angularVelocity.col(i)) +
                               p.radius[j] * Vec3(p.angularVelocity.col(j)))
                                  .cross(nrm);
            const int mi = p.material[i], mj = p.material[j];
            const ContactLaw& law = model.pairLaw(mi, mj);
            const double mEff = effectiveMass(p.mass[i], p.mass[j]);
            r = bond >= 0 ? bondedPairForce(model, law, model.pairFriction(mi, mj), s.bonds, bond,
                                            sumR, dist, nrm, vRel, mEff, dt, h)
                          : contactForce(model, law, model.pairFriction(mi, mj), sumR - dist, nrm,
                                         vRel, mEff, dt, h);
            reforms = bond >= 0 && !r.bondBroke &&
                      bondReforms(model.bond, s.bonds.formDistance[bond], sumR, dist);
        }
    }
    if (!touching) {
        h = ContactHistory{};
        ws.pairTouching[c] = 0;
        return false;
    }
    if (bond < 0) {
        if (model.bondsEnabled && bondForms(model.bond, r.loadingForce))
            ws.formedPerThread[t].value.push_back(
                {c, shapeBond(model.bond, p.radius[i], p.radius[j], dist)});
    } else if (r.bondBroke) {
        ws.brokenPerThread[t].value.push_back({c, {}});
    } else if (reforms) {
        // Eq. 4: pressed further, the bond re-forms at the current distance.
        s.bonds.setShape(bond, shapeBond(model.bond, p.radius[i], p.radius[j], dist));
        ++s.bonds.reformCount[bond];
        ++ws.reformedPerThread[t].value;
    }
    ws.pairTouching[c] = 1;
    return true;
}

/// Forces and torques on every particle and wall at the current positions, using the current
/// (half-step) velocities for rates; history advances by dt unless kAdvanceHistory is false (then
/// every contact works on a copy and the stored histories keep their bits). Then kicks velocities
/// by `kick` [s].
template <bool kAdvanceHistory>
void computeForcesAndKick(const Model& model, State& s, Workspace& ws, double dt, double kick) {
    ParticleStore& p = s.particles;
    PairList& pl = s.pairs;
    const int n = p.size();
    const int nPairs = pl.size();
    const int nThreads = omp_get_max_threads();
    const bool team = nThreads > 1 && n + nPairs >= model.teamMinWork;
    // With storage in id order each pair adds its force to both particles as it is computed (the
    // scatter): pairs come in row order, so every particle receives its incoming pairs (by owner
    // id) and then its own row (by partner id), the order in which the per-particle loop sums them
    // from the per-pair buffers. The same sums bit for bit, with no buffers.
    // A team splits the particles into segments, thread t taking the rows of segment t. A pair
    // whose partner lies in a later segment (a crossing pair) is evaluated by the partner's
    // thread, which takes all the crossing pairs into its segment, in pair order, before its own
    // rows, and publishes their results; the owner's thread adds each to its row where the row
    // reaches it. A particle's crossing pairs come first in its order (their owners' ids are
    // lower than its segment's), so every particle's sums are one thread's, to the bit.
    const bool scatter = ws.storageInIdOrder;
    const bool teamScatter = team && scatter && regionGetsEveryThread(nThreads);
    if (scatter) {  // (each thread zeroes its segment's sums)
        ws.pairForce = Matrix3X();
        ws.pairTorqueAxis = Matrix3X();
    } else {
        ws.pairForce.resize(3, nPairs);
        ws.pairTorqueAxis.resize(3, nPairs);
    }
    ws.coordination.resize(n);
    ws.pairTouching.resize(nPairs);
    const bool kernels = usesPairKernels(model, s);
    // With the buffers, the unbonded pairs' kernel results are stored in one pass of their own
    // (storeUnbondedResults); the pair-by-pair loop then takes the bonded pairs alone.
    const bool storesUnbondedApart = kernels && !scatter && kAdvanceHistory;
    const ContactKernelInput contactIn =
        kernels ? contactBatch(model, s, dt) : ContactKernelInput{};
    const BondedKernelInput bondedIn = kernels ? bondedBatch(model, s, dt) : BondedKernelInput{};
    const WallKernelInput wallIn = kernels ? wallBatch(model, s, ws, dt) : WallKernelInput{};
    if (kernels && ws.wallBlocksPerThread.size() < static_cast<size_t>(nThreads))
        ws.wallBlocksPerThread.resize(nThreads);
    if (kernels && ws.pairBlocksPerThread.size() < static_cast<size_t>(nThreads)) {
        ws.pairBlocksPerThread.resize(nThreads);
        for (Workspace::PairBlock& block : ws.pairBlocksPerThread) {
            block.contactPairs.resize(kPairBlock);
            block.bondedPairs.resize(kPairBlock);
            block.leftOutPairs.resize(kPairBlock);
            block.contact.resize(kPairBlock);
            block.bonded.resize(kPairBlock);
        }
    }
    const int pairBlocks = (nPairs + kPairBlock - 1) / kPairBlock;
    const int particleBlocks = (n + kParticleBlock - 1) / kParticleBlock;
    if (team) {
        ws.pairSplit.rebalance(pairBlocks, nThreads);
        ws.particleSplit.rebalance(particleBlocks, nThreads);
    }
    // The scatter's segments: a team's start at the owner of the pair where the pair split puts
    // each thread's first block (so the split's measured shares carry over).
    std::vector<int>& segment = ws.scatterSegment;
    segment.assign(nThreads + 1, n);
    segment[0] = 0;
    if (teamScatter) {
        for (int t = 1; t < nThreads; ++t) {
            const std::int64_t c = std::min<std::int64_t>(
                static_cast<std::int64_t>(ws.pairSplit.bounds[t]) * kPairBlock, nPairs);
            segment[t] = std::max(segment[t - 1], c < nPairs ? pl.first[c] : n);
        }
        ws.crossingPerThread.resize(nThreads);
        for (Workspace::CrossingPairs& crossing : ws.crossingPerThread) {
            crossing.listed = 0;
            crossing.done = 0;
        }
    }
    ws.massPerStiffnessPerThread.assign(nThreads, std::numeric_limits<double>::infinity());
    std::vector<double>& speedPerThread = ws.speedPerThread;
    speedPerThread.assign(nThreads, 0.0);
    ws.formedPerThread.resize(nThreads);
    ws.brokenPerThread.resize(nThreads);
    ws.reformedPerThread.assign(nThreads, {0});
    ws.wallTouchesPerThread.resize(nThreads);
    ws.wallTouchScratchPerThread.resize(nThreads);
    // Cleared here, not by each thread: below the team threshold only thread 0 runs, and a
    // list left from the last team step would be applied again.
    for (int t = 0; t < nThreads; ++t) {
        ws.formedPerThread[t].value.clear();
        ws.brokenPerThread[t].value.clear();
        ws.wallTouchesPerThread[t].value.clear();
    }

    // The work of one thread (its share of each `omp for`). Without a team it runs directly: an
    // `omp parallel if (false)` still has libgomp build a one-thread team at each call (with the
    // drift's, ~5 % of the tablet's step at maximum compression).
    auto forcesOfThisThread = [&] {
        // (Without a team this is thread 0 of 1, whatever region a caller may have it in.)
        const int t = team ? omp_get_thread_num() : 0;
        const int threadsHere = team ? omp_get_num_threads() : 1;
        StepLimitMinimum limit;
        // 1. Pair forces, each computed once, on the lower-id particle.
        std::vector<Workspace::BondEvent>& formed = ws.formedPerThread[t].value;
        std::vector<Workspace::WallTouch>& wallTouches = ws.wallTouchesPerThread[t].value;

        // This thread's pairs [cBegin, cEnd): with the scatter, the rows of its segment, whose
        // sums it zeroes first; with the buffers, its range of the pair split's blocks.
        int cBegin = 0, cEnd = nPairs, crossingFrom = n;
        const double pairStart = omp_get_wtime();
        if (scatter) {
            const int m0 = segment[t], m1 = segment[t + 1];
            cBegin = pl.rowStart[m0];
            cEnd = pl.rowStart[m1];
            crossingFrom = m1;
            p.force.middleCols(m0, m1 - m0).setZero();   // pair force sums first
            p.torque.middleCols(m0, m1 - m0).setZero();  // sums of n × F_t first
            std::fill(ws.coordination.begin() + m0, ws.coordination.begin() + m1, 0);
        } else {
            const BlockRange range = rangeOfThisThread(ws.pairSplit, pairBlocks, t, threadsHere);
            cBegin = range.begin * kPairBlock;
            cEnd = std::min(nPairs, range.end * kPairBlock);
        }
        // A team's scatter, thread t as the partners' thread: lists the crossing pairs into its
        // segment (from the earlier segments' rows), evaluates them in pair order through the
        // kernels, adds each to its partner's sums (they come first in the partner's order), and
        // publishes the results block by block for the owners' threads.
        auto evaluateCrossingPairs = [&] {
            Workspace::CrossingPairs& mine = ws.crossingPerThread[t];
            mine.pairs.clear();
            mine.firstOfSegment.assign(t + 1, 0);
            mine.taken.assign(nThreads, 0);
            for (int u = 0; u < t; ++u) {
                mine.firstOfSegment[u] = static_cast<int>(mine.pairs.size());
                // A row lists its partners by id, which here is storage order: it has pairs
                // into this segment only where its last partner reaches it, one after another.
                // (Testing each row's end instead of every pair took the listing from ~33 to
                // ~11 µs a step at 20 000 pellets.)
                for (int i = segment[u]; i < segment[u + 1]; ++i) {
                    const int rowEnd = pl.rowStart[i + 1];
                    if (rowEnd == pl.rowStart[i] || pl.second[rowEnd - 1] < segment[t]) continue;
                    int c = pl.rowStart[i];
                    while (pl.second[c] < segment[t]) ++c;
                    for (; c < rowEnd && pl.second[c] < crossingFrom; ++c) mine.pairs.push_back(c);
                }
            }
            mine.firstOfSegment[t] = static_cast<int>(mine.pairs.size());
            mine.results.resize(mine.pairs.size());
            std::atomic_ref<int>(mine.listed).store(1, std::memory_order_release);
            const int count = static_cast<int>(mine.pairs.size());
            for (int q0 = 0; q0 < count; q0 += kPairBlock) {
                const int q1 = std::min(count, q0 + kPairBlock);
                Workspace::PairBlock* block = nullptr;
                if (kernels) {
                    block = &ws.pairBlocksPerThread[t];
                    evaluatePairList(pl, contactIn, bondedIn, mine.pairs.data() + q0, q1 - q0,
                                     *block);
                    limit.addMinimum(block->contact.minMassPerStiffness);
                    limit.addMinimum(block->bonded.minMassPerStiffness);
                }
                // A block without bonded pairs, as the pair loop takes its own such blocks: the
                // histories stored without a branch, then the touching pairs' results alone.
                // (Pair by pair, the loop after the kernels took ~29 ns a crossing pair at 20 000
                // pellets on two threads, this way ~21 ns; docs/performance.md.)
                if (block && kAdvanceHistory && block->bondedCount == 0) {
                    storeUnbondedHistories(*block, pl, ws);
                    formBondsOfBlock(model, p, pl, *block, formed);
                    const ContactKernelOutput& o = block->contact;
                    for (int q = q0; q < q1; ++q) mine.results[q].touching = false;
                    int q = q0;
                    for (int k = 0; k < block->touchingCount; ++k) {
                        const int c = o.touchingPair[k];
                        while (mine.pairs[q] != c) ++q;
                        Workspace::CrossingResult& x = mine.results[q];
                        x.touching = true;
                        x.force = Vec3(o.fx[k], o.fy[k], o.fz[k]);
                        x.torqueAxis = Vec3(o.ax[k], o.ay[k], o.az[k]);
                        addToPartner(p, ws.coordination, pl.second[c], x.force, x.torqueAxis);
                    }
                    std::atomic_ref<int>(mine.done).store(q1, std::memory_order_release);
                    continue;
                }
                int nextContact = 0, nextBonded = 0, nextTouching = 0;
                for (int q = q0; q < q1; ++q) {
                    const int c = mine.pairs[q];
                    const int i = pl.first[c], j = pl.second[c];
                    const int bond = pl.bond[c];
                    const int e = bond < 0 ? nextContact++ : nextBonded++;
                    ContactResult r;
                    Workspace::CrossingResult& x = mine.results[q];
                    x.touching = evaluatePair<kAdvanceHistory>(model, s, ws, t, dt, c, i, j, bond,
                                                               block, e, nextTouching, r);
                    x.force = r.force;
                    x.torqueAxis = r.torqueAxis;
                    if (!x.touching) continue;
                    limit.add(r.effectiveMass, r.stiffness);
                    addToPartner(p, ws.coordination, j, r.force, r.torqueAxis);
                }
                std::atomic_ref<int>(mine.done).store(q1, std::memory_order_release);
            }
        };
        // A team's scatter, thread t as the owner: the result of its next crossing pair into
        // particle j's segment, once j's thread has published it.
        auto takeCrossingResult = [&](int j) -> const Workspace::CrossingResult& {
            int v = t + 1;  // j's thread
            while (j >= segment[v + 1]) ++v;
            Workspace::CrossingPairs& theirs = ws.crossingPerThread[v];
            waitUntilAbove(theirs.listed, 0);
            const int k = theirs.firstOfSegment[t] + ws.crossingPerThread[t].taken[v]++;
            waitUntilAbove(theirs.done, k);
            return theirs.results[k];
        };
        // 2. Per particle, in a fixed order: incoming pairs, own row, walls, gravity; then the
        // kick. In blocks of particles; with the kernels each block's wall contacts are first
        // evaluated in vector lanes, and the loop takes each result where it would have called
        // wallContact.
        double vmax2 = 0.0;
        const MotionArrays motion{
            p.velocity.data(), p.angularVelocity.data(), nullptr, p.force.data(), p.torque.data(),
            p.mass.data(),     p.inertia.data(),         nullptr};
        // Particles [i0, i1), at most kParticleBlock of them, whose pair sums are complete.
        auto finishParticles = [&](int i0, int i1) {
            const int k0 = s.wallContacts.start[i0];
            WallKernelOutput* walls = nullptr;
            int nextWallTouch = 0;
            if (kernels) {
                walls = &ws.wallBlocksPerThread[t];
                const int k1 = s.wallContacts.start[i1];
                for (int i = i0; i < i1; ++i)
                    for (int k = s.wallContacts.start[i]; k < s.wallContacts.start[i + 1]; ++k)
                        ws.wallEntryParticle[k] = i;
                if (walls->status.size() < static_cast<size_t>(k1 - k0)) walls->resize(k1 - k0);
                evaluateWallContacts(wallIn, *walls, k0, k1);
            }
            for (int i = i0; i < i1; ++i) {
                Vec3 f = Vec3::Zero();
                Vec3 axisSum = Vec3::Zero();
                if (scatter) {  // the pair loop summed forces and contact counts already
                    f = p.force.col(i);
                    axisSum = p.torque.col(i);
                } else {
                    int touching = 0;
                    for (int k = pl.incomingStart[i]; k < pl.incomingStart[i + 1]; ++k) {
                        const int c = pl.incoming[k];
                        f -= ws.pairForce.col(c);
                        axisSum += ws.pairTorqueAxis.col(c);
                        touching += ws.pairTouching[c];
                    }
                    for (int c = pl.rowStart[i]; c < pl.rowStart[i + 1]; ++c) {
                        f += ws.pairForce.col(c);
                        axisSum += ws.pairTorqueAxis.col(c);
                        touching += ws.pairTouching[c];
                    }
                    ws.coordination[i] = touching;
                }
                Vec3 torque = p.radius[i] * axisSum;
                // Only the walls within reach (the others are out of contact, with zero history).
                for (int k = s.wallContacts.start[i]; k < s.wallContacts.start[i + 1]; ++k) {
                    const int w = s.wallContacts.wall[k];
                    ContactHistory scratch;
                    ContactHistory& h =
                        historyToUse<kAdvanceHistory>(s.wallContacts.history[k], scratch);
                    const ContactResult r =
                        walls ? wallKernelResult(*walls, k - k0, nextWallTouch, p.mass[i], h)
                              : wallContact(model, s.walls[w], p, i, dt, h);
                    f += r.force;
                    torque += p.radius[i] * r.torqueAxis;
                    if (r.normalForce != 0.0 || !r.force.isZero())
                        wallTouches.push_back({p.id[i], w, -r.force, r.normalForce});
                    limit.add(r.effectiveMass, r.stiffness);
                }
                f += p.mass[i] * model.gravity;
                p.force.col(i) = f;
                p.torque.col(i) = torque;
            }
            // The block's kick, its divisions in vector lanes (kickVelocities), or as these
            // Eigen expressions, whose bits the kernel gives.
            if (model.vectorKernel) {
                vmax2 = std::max(vmax2, kickVelocities(motion, kick, i0, i1));
            } else {
                for (int i = i0; i < i1; ++i) {
                    p.velocity.col(i) += kick * p.force.col(i) / p.mass[i];
                    p.angularVelocity.col(i) += kick * p.torque.col(i) / p.inertia[i];
                    vmax2 = std::max(vmax2, p.velocity.col(i).squaredNorm());
                }
            }
        };
        // With the scatter, where this thread's pair loop takes the rows of exactly the particles
        // it then finishes (all of them without a team, its segment in a team's scatter), a
        // particle's sums are complete once the loop has passed its row: its incoming pairs lie
        // in lower rows, and its crossing pairs' results are taken in its row (their partners'
        // threads have read the particle by then). Nothing later reads the velocities the kick
        // changes: later rows' owners and partners have higher indices. So the loop finishes the
        // particles behind it, a block at a time, while the rows' evaluation has their lines in
        // the cache, instead of a pass of their own that reads them again.
        const bool finishBehindRows = scatter && (!team || teamScatter);
        const int ownEnd = segment[t + 1];
        int finishedUpTo = segment[t];
        // Finishes whole blocks of the particles below `ready`, and the rest too if `all`.
        auto finishBelow = [&](int ready, bool all) {
            while (ready - finishedUpTo >= kParticleBlock || (all && finishedUpTo < ready)) {
                const int i1 = std::min(ready, finishedUpTo + kParticleBlock);
                finishParticles(finishedUpTo, i1);
                finishedUpTo = i1;
            }
        };
        // After the pair loop's block ending before pair c1: whole blocks of the particles whose
        // rows lie before c1 (below pair c1's owner; to the segment's end after its last block).
        auto finishBeforePair = [&](int c1) {
            if (finishBehindRows) finishBelow(c1 < cEnd ? pl.first[c1] : ownEnd, false);
        };
        if (teamScatter) evaluateCrossingPairs();
        // One block of this thread's pairs, [c0, c1), compiled apart for a block that may hold
        // crossing pairs to take, to keep the other blocks' code as lean as one thread's.
        auto pairBlock = [&](auto crossingTag, const int c0, const int c1) {
            constexpr bool kCrossing = decltype(crossingTag)::value;
            RowSums row;  // the scatter's sums for the row's particle
            // A crossing pair c: evaluated by its partner's thread, which added it to the
            // partner's sums; its result goes into the row's.
            const auto addCrossingPair = [&](int c) {
                const Workspace::CrossingResult& x = takeCrossingResult(pl.second[c]);
                if (!x.touching) return;
                if (row.owner != pl.first[c]) row.moveTo(pl.first[c], p, ws.coordination);
                row.add(x.force, x.torqueAxis);
            };
            // With the kernels the block's pairs are first evaluated in vector lanes, and the
            // loop takes each result in pair order where it would have called contactForce or
            // bondedPairForce (with the per-pair buffers, the bonded ones only: the unbonded ones
            // go through storeUnbondedResults).
            Workspace::PairBlock* block = nullptr;
            if (kernels) {
                block = &ws.pairBlocksPerThread[t];
                evaluatePairBlock(pl, contactIn, bondedIn, c0, c1,
                                  kCrossing ? crossingFrom : std::numeric_limits<int>::max(),
                                  *block);
                limit.addMinimum(block->contact.minMassPerStiffness);
                limit.addMinimum(block->bonded.minMassPerStiffness);
            }
            // A block without bonded pairs, with the scatter: its histories stored without a
            // branch (storeUnbondedHistories), then the touching pairs' results alone, in pair
            // order, with the block's crossing pairs merged in where they fall. (Whether a
            // listed pair touches is close to a coin toss in a dense bed; the loop below, over
            // every pair, mispredicts it.)
            if (block && scatter && kAdvanceHistory && block->bondedCount == 0) {
                storeUnbondedHistories(*block, pl, ws);
                formBondsOfBlock(model, p, pl, *block, formed);
                const ContactKernelOutput& o = block->contact;
                int nextCrossing = 0;  // the block's next crossing pair (leftOutPairs)
                const auto addCrossingPairsBefore = [&](int cLimit) {
                    while (nextCrossing < block->leftOutCount &&
                           block->leftOutPairs[nextCrossing] < cLimit)
                        addCrossingPair(block->leftOutPairs[nextCrossing++]);
                };
                for (int k = 0; k < block->touchingCount; ++k) {
                    const int c = o.touchingPair[k];
                    if constexpr (kCrossing) addCrossingPairsBefore(c);
                    const int i = pl.first[c], j = pl.second[c];
                    if (row.owner != i) row.moveTo(i, p, ws.coordination);
                    const Vec3 force(o.fx[k], o.fy[k], o.fz[k]);
                    const Vec3 torqueAxis(o.ax[k], o.ay[k], o.az[k]);
                    row.add(force, torqueAxis);
                    addToPartner(p, ws.coordination, j, force, torqueAxis);
                }
                if constexpr (kCrossing) addCrossingPairsBefore(c1);
                row.moveTo(-1, p, ws.coordination);
                finishBeforePair(c1);
                return;
            }
            const bool bondedOnly = block && storesUnbondedApart;
            if (bondedOnly) {
                storeUnbondedResults(*block, pl, ws);
                formBondsOfBlock(model, p, pl, *block, formed);
            }
            // The pair's entry in the block's batch, and the next touching unbonded pair's
            // result.
            int nextContact = 0, nextBonded = 0, nextTouching = 0;
            const int count = bondedOnly ? block->bondedCount : c1 - c0;
            for (int q = 0; q < count; ++q) {
                const int c = bondedOnly ? block->bondedPairs[q] : c0 + q;
                const int i = pl.first[c], j = pl.second[c];
                // A crossing pair: evaluated by j's thread, which added it to j's sums.
                if (kCrossing && j >= crossingFrom) {
                    addCrossingPair(c);
                    continue;
                }
                const int bond = pl.bond[c];
                const int e = bondedOnly ? q : bond < 0 ? nextContact++ : nextBonded++;
                ContactResult r;
                if (!evaluatePair<kAdvanceHistory>(model, s, ws, t, dt, c, i, j, bond, block, e,
                                                   nextTouching, r)) {
                    if (!scatter) {  // a sum that adds ±0 is unchanged: the scatter skips them
                        ws.pairForce.col(c).setZero();
                        ws.pairTorqueAxis.col(c).setZero();
                    }
                    continue;
                }
                if (scatter) {
                    if (row.owner != i) row.moveTo(i, p, ws.coordination);
                    row.add(r.force, r.torqueAxis);
                    addToPartner(p, ws.coordination, j, r.force, r.torqueAxis);
                } else {
                    ws.pairForce.col(c) = r.force;
                    ws.pairTorqueAxis.col(c) = r.torqueAxis;
                }
                limit.add(r.effectiveMass, r.stiffness);
            }
            if (scatter) row.moveTo(-1, p, ws.coordination);
            finishBeforePair(c1);
        };
        // This thread's first pair whose partner lies in a later segment (cEnd: none, as without
        // a team's scatter), once the later segments' threads have listed their crossing pairs
        // (-1 before). Blocks that end before it take the lean code; those that reach it, or come
        // before it is known, the crossing code.
        int firstCrossing = teamScatter && t + 1 < threadsHere ? -1 : cEnd;
        auto blockMayCross = [&](int c1) {
            if (firstCrossing < 0) firstCrossing = firstCrossingPairIfListed(ws, t, cEnd);
            return firstCrossing < 0 || c1 > firstCrossing;
        };
        for (int c0 = cBegin; c0 < cEnd; c0 += kPairBlock) {
            const int c1 = std::min(cEnd, c0 + kPairBlock);
            if (blockMayCross(c1))
                pairBlock(std::true_type{}, c0, c1);
            else
                pairBlock(std::false_type{}, c0, c1);
        }
        if (finishBehindRows) {
            finishBelow(ownEnd, true);
            // (In a team's scatter the pair split times both loops, so it balances the two.)
            if (team) ws.pairSplit.seconds[t] = omp_get_wtime() - pairStart;
        } else {
            // The per-particle sums read every thread's pairs, so a team waits for all of them.
            // (Without a team there is no barrier to pass: one here would bind to a caller's
            // enclosing parallel region and wait for its threads.)
            if (team) {
                ws.pairSplit.seconds[t] = omp_get_wtime() - pairStart;
#pragma omp barrier
            }
            const BlockRange particleRange =
                rangeOfThisThread(ws.particleSplit, particleBlocks, t, threadsHere);
            const int iEnd = std::min(n, particleRange.end * kParticleBlock);
            for (int i0 = particleRange.begin * kParticleBlock; i0 < iEnd; i0 += kParticleBlock)
                finishParticles(i0, std::min(iEnd, i0 + kParticleBlock));
            if (team) ws.particleSplit.seconds[t] = omp_get_wtime() - particleRange.start;
        }
        ws.massPerStiffnessPerThread[t] = limit.massPerStiffness;
        speedPerThread[t] = vmax2;
        orderByWallThenId(wallTouches, ws.wallTouchScratchPerThread[t].value,
                          static_cast<int>(s.walls.size()));
    };
    if (team) {
#pragma omp parallel num_threads(nThreads)
        forcesOfThisThread();
    } else {
        forcesOfThisThread();
    }
    if (teamScatter)
        for (const Workspace::CrossingPairs& crossing : ws.crossingPerThread)
            ws.crossingPairsEvaluated += static_cast<std::int64_t>(crossing.pairs.size());
    const double minMassPerStiffness =
        *std::min_element(ws.massPerStiffnessPerThread.begin(), ws.massPerStiffnessPerThread.end());
    ws.contactStepLimit = std::isfinite(minMassPerStiffness)
                              ? model.timeStep.stiffnessFactor * std::sqrt(minMassPerStiffness)
                              : std::numeric_limits<double>::infinity();
    s.maxSpeed = std::sqrt(*std::max_element(speedPerThread.begin(), speedPerThread.end()));
    applyBondEvents(model, s, ws);

    // 3. Wall totals, summed in id order so they do not depend on storage order or threads.
    // Only the particles touching a wall are listed, each thread's list sorted by the thread, so
    // this merge costs O(wall contacts).
    ws.wallTouches.clear();
    for (const auto& [touches] : ws.wallTouchesPerThread) {
        ws.wallTouchesMerged.resize(ws.wallTouches.size() + touches.size());
        std::merge(ws.wallTouches.begin(), ws.wallTouches.end(), touches.begin(), touches.end(),
                   ws.wallTouchesMerged.begin(), byWallThenId);
        ws.wallTouches.swap(ws.wallTouchesMerged);
    }
    for (Wall& wall : s.walls) {
        wall.force.setZero();
        wall.normalForce = 0.0;
        wall.contacts = 0;
    }
    for (const Workspace::WallTouch& touch : ws.wallTouches) {
        Wall& wall = s.walls[touch.wall];
        wall.force += touch.force;
        wall.normalForce += touch.normal;
        ++wall.contacts;
    }
}

/// Particles appended since the last step start with no wall contacts listed; the next build lists
/// those within reach.
void ensureSizes(State& s) {
    WallContactList& wc = s.wallContacts;
    const size_t need = static_cast<size_t>(s.particles.size()) + 1;
    if (wc.start.empty()) wc.start.push_back(0);
    if (wc.start.size() == need) return;
    if (wc.start.size() < need) {
        wc.start.resize(need, wc.start.back());
    } else {
        wc.start.resize(need);
        wc.wall.resize(wc.start.back());
        wc.history.resize(wc.start.back());
    }
}

}  // namespace

void initialize(const Model& model, State& s, Workspace& ws) {
    ensureSizes(s);
    double rMin = std::numeric_limits<double>::infinity(), rMax = 0.0;
    for (double r : s.particles.radius) {
        rMin = std::min(rMin, r);
        rMax = std::max(rMax, r);
    }
    ws.minRadius = rMin;
    ws.maxRadius = rMax;
    moveWalls(s.walls, s.time, 0.0);
    buildPairs(model, s, ws);
    buildWallContacts(model, s, ws);
    // The evaluation must not touch the contact histories: even with Δt = 0 the friction update
    // rotates ξ into the tangent plane and caps it, which would make a run continued from a
    // saved state differ in the last bits from one that never stopped.
    computeForcesAndKick</*kAdvanceHistory=*/false>(model, s, ws, 0.0, 0.0);
    s.dt = nextTimeStep(model.timeStep, 0.0, ws.contactStepLimit, ws.minRadius, s.maxSpeed);
}

void step(const Model& model, State& s, Workspace& ws) {
    ParticleStore& p = s.particles;
    const int n = p.size();
    const double dt = s.dt;
    const double half = 0.5 * dt;
    // Kicks and drifts particles [begin, end); returns the measure of their displacements since
    // the last rebuild about ws.displacementCentre. Through the drift kernel (its divisions in
    // vector lanes), or with vectorKernel off as these Eigen expressions, whose bits the kernel
    // gives.
    const MotionArrays arrays{p.velocity.data(), p.angularVelocity.data(),
                              p.position.data(), p.force.data(),
                              p.torque.data(),   p.mass.data(),
                              p.inertia.data(),  ws.referencePosition.data()};
    const Vec3 centre = ws.displacementCentre;
    auto kickAndDriftRange = [&](int begin, int end) {
        if (model.vectorKernel) return kickAndDrift(arrays, centre.data(), half, dt, begin, end);
        DriftMeasure m;
        for (int i = begin; i < end; ++i) {
            p.velocity.col(i) += half * p.force.col(i) / p.mass[i];
            p.angularVelocity.col(i) += half * p.torque.col(i) / p.inertia[i];
            p.position.col(i) += dt * p.velocity.col(i);
            const Vec3 moved = p.position.col(i) - ws.referencePosition.col(i);
            for (int c = 0; c < 3; ++c) {
                m.low[c] = std::min(m.low[c], moved[c]);
                m.high[c] = std::max(m.high[c], moved[c]);
            }
            m.offCentre2 = std::max(m.offCentre2, (moved - centre).squaredNorm());
            m.fastest2 = std::max(m.fastest2, p.velocity.col(i).squaredNorm());
        }
        return m;
    };
    DriftMeasure drift;
    const int nThreads = omp_get_max_threads();
    if (nThreads > 1 && n > kParallelThreshold) {
        // In blocks split by the threads' speeds, as the force pass's loops (BlockSplit).
        const int blocks = (n + kParticleBlock - 1) / kParticleBlock;
        ws.driftSplit.rebalance(blocks, nThreads);
        ws.driftPerThread.assign(nThreads, DriftMeasure{});
#pragma omp parallel
        {
            const int t = omp_get_thread_num();
            const BlockRange range =
                rangeOfThisThread(ws.driftSplit, blocks, t, omp_get_num_threads());
            const int begin = std::min(n, range.begin * kParticleBlock);
            const int end = std::min(n, range.end * kParticleBlock);
            ws.driftPerThread[t] = kickAndDriftRange(begin, end);
            ws.driftSplit.seconds[t] = omp_get_wtime() - range.start;
        }
        for (const DriftMeasure& m : ws.driftPerThread) drift.merge(m);
    } else {  // (no team: `parallel for if (false)` would still build one)
        drift = kickAndDriftRange(0, n);
    }
    s.time += dt;
    moveWalls(s.walls, s.time, dt);
    // The pair list holds every pair within R_i + R_j + skin at its build. Two particles that
    // were not listed have since come nearer by at most |d_i − d_j| ≤ |d_i − c| + |d_j − c| for
    // any vector c, so none can touch while every |d − c| is at most half the skin. c is the
    // centre of the displacements' bounding box at the last step: a bed carried as a whole is not
    // rebuilt for the carrying, and one pressed from one side (each layer moving less than the
    // one above it) ~40 % less often than under |d| ≤ skin / 2 (docs/performance.md).
    const double halfSkin = 0.5 * model.skin;
    ws.pathSinceWallBuild += dt * std::sqrt(drift.fastest2);
    if (ws.needsRebuild || drift.offCentre2 > halfSkin * halfSkin) {
        if (model.sortEveryBuilds > 0 && n >= model.sortMinParticles &&
            s.neighborBuilds % model.sortEveryBuilds == 0) {
            const std::vector<int> order = zOrder(p, neighborCellEdge(model, ws.maxRadius));
            if (resortBringsPartnersNearer(s.pairs, order)) {
                reorderParticles(s, ws, order);
                ++ws.resorts;
            }
        }
        buildPairs(model, s, ws);
        buildWallContacts(model, s, ws);
    } else {
        if (n > 0)
            for (int c = 0; c < 3; ++c)
                ws.displacementCentre[c] = 0.5 * (drift.low[c] + drift.high[c]);
        if (wallsLeftTheirReach(model, s, ws) || ws.pathSinceWallBuild > model.skin)
            buildWallContacts(model, s, ws);
    }
    computeForcesAndKick</*kAdvanceHistory=*/true>(model, s, ws, dt, half);
    ++s.steps;
    s.dt = nextTimeStep(model.timeStep, dt, ws.contactStepLimit, ws.minRadius, s.maxSpeed);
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

void reorderParticles(State& s, Workspace& ws, const std::vector<int>& order) {
    // The pair list's storage indices go stale; it is rebuilt before the next force evaluation.
    releaseStalePairBuffers(s.pairs, ws);
    ensureSizes(s);
    const WallContactList& old = s.wallContacts;
    WallContactList wallContacts;
    wallContacts.start.reserve(order.size() + 1);
    for (int i : order) {
        for (int k = old.start[i]; k < old.start[i + 1]; ++k) {
            wallContacts.wall.push_back(old.wall[k]);
            wallContacts.history.push_back(old.history[k]);
        }
        wallContacts.start.push_back(wallContacts.size());
    }
    s.wallContacts = std::move(wallContacts);
    s.particles.select(order);
    ws.indexOfId = indexById(s.particles);
    ws.needsRebuild = true;
}

EnergySummary kineticEnergy(const State& s, const Workspace& ws) {
    EnergySummary e;
    const ParticleStore& p = s.particles;
    for (int i : ws.indexOfId) {
        if (i < 0) continue;
        e.translational += 0.5 * p.mass[i] * p.velocity.col(i).squaredNorm();
        e.rotational += 0.5 * p.inertia[i] * p.angularVelocity.col(i).squaredNorm();
    }
    return e;
}

}  // namespace tabletsim
