// engine/wall_list.cpp — the particle–wall contact list and when it goes stale.
#include "engine/wall_list.h"

#include <cmath>
#include <numeric>

#include "engine/team.h"

namespace tabletsim {

namespace {

/// Reach of the list beyond contact [m]: a particle moves at most a skin between rebuilds (a bound
/// on the fastest one's path, summed over the drifts since, triggers one), and a wall at most half
/// the skin.
double wallReach(const Model& model) {
    return 1.5 * model.skin;
}

/// Whether a particle of radius r at x may touch wall w after moving, relative to the wall, by less
/// than `reach`: its overlap as wallOverlapLane computes it exceeds −reach.
bool withinReach(const Wall& w, const Vec3& x, double r, double reach) {
    if (w.kind == Wall::Kind::kPlane) return r - (x - w.point).dot(w.normal) > -reach;
    if (x.z() < w.zMin - reach || x.z() > w.zMax + reach) return false;
    Vec3 radial = x - w.point;
    radial.z() = 0.0;
    return r - (w.radius - std::sqrt(radial.squaredNorm())) > -reach;
}

WallListCache::WallPlacement placementOf(const Wall& w) {
    return {w.kind, w.enabled, w.point, w.normal, w.radius, w.zMin, w.zMax};
}

}  // namespace

bool wallListIsStale(const Model& model, const State& s, const WallListCache& cache) {
    if (cache.pathSinceBuild > model.skin) return true;
    if (cache.wallsAtBuild.size() != s.walls.size()) return true;
    const double halfSkin = 0.5 * model.skin;
    for (size_t w = 0; w < s.walls.size(); ++w) {
        const Wall& now = s.walls[w];
        const WallListCache::WallPlacement& then = cache.wallsAtBuild[w];
        if (now.kind != then.kind || now.enabled != then.enabled || now.normal != then.normal ||
            now.radius != then.radius || now.zMin != then.zMin || now.zMax != then.zMax ||
            (now.point - then.point).squaredNorm() > halfSkin * halfSkin)
            return true;
    }
    return false;
}

void buildWallContacts(const Model& model, State& s, WallListCache& cache) {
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
#pragma omp parallel for schedule(static) if (n > kMinParticlesForTeam)
    for (int i = 0; i < n; ++i) {
        int count = 0;
        for (int w = 0; w < nWalls; ++w) count += listed(i, w);
        next.start[i + 1] = count;
    }
    std::partial_sum(next.start.begin(), next.start.end(), next.start.begin());
    next.wall.resize(next.start[n]);
    next.history.assign(next.start[n], ContactHistory{});
#pragma omp parallel for schedule(static) if (n > kMinParticlesForTeam)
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
    cache.wallsAtBuild.clear();
    for (const Wall& w : s.walls) cache.wallsAtBuild.push_back(placementOf(w));
    cache.pathSinceBuild = 0.0;
    ++cache.builds;
}

void fitWallListToParticles(State& s) {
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

void reorderWallContacts(State& s, const std::vector<int>& order) {
    fitWallListToParticles(s);
    const WallContactList& old = s.wallContacts;
    WallContactList next;
    next.start.reserve(order.size() + 1);
    for (int i : order) {
        for (int k = old.start[i]; k < old.start[i + 1]; ++k) {
            next.wall.push_back(old.wall[k]);
            next.history.push_back(old.history[k]);
        }
        next.start.push_back(next.size());
    }
    s.wallContacts = std::move(next);
}

}  // namespace tabletsim
