// analysis/tablet_strength.cpp — pieces, tablet shape, and the bonds across a plane.
#include "analysis/tablet_strength.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace tabletsim {

namespace {

int root(std::vector<int>& parent, int i) {
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

void join(std::vector<int>& parent, int a, int b) {
    a = root(parent, a);
    b = root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

}  // namespace

Pieces findPieces(const State& state, bool touching) {
    const ParticleStore& p = state.particles;
    const int n = p.size();
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    const std::vector<int> indexOfId = indexById(p);
    const BondStore& bonds = state.bonds;
    for (int b = 0; b < bonds.size(); ++b)
        if (bonds.alive[b]) join(parent, indexOfId[bonds.idA[b]], indexOfId[bonds.idB[b]]);
    if (touching)
        for (int k = 0; k < state.pairs.size(); ++k) {
            const int i = state.pairs.first[k], j = state.pairs.second[k];
            const double s = p.radius[i] + p.radius[j];
            if ((p.position.col(i) - p.position.col(j)).squaredNorm() < s * s) join(parent, i, j);
        }
    // Pieces by falling mass, ties by their smallest id: the same labels whatever the storage.
    std::vector<double> mass(n, 0.0);
    std::vector<ParticleId> smallestId(n, ~ParticleId{0});
    double total = 0.0;
    for (int i = 0; i < n; ++i) {
        const int r = root(parent, i);
        mass[r] += p.mass[i];
        smallestId[r] = std::min(smallestId[r], p.id[i]);
        total += p.mass[i];
    }
    std::vector<int> roots;
    for (int i = 0; i < n; ++i)
        if (root(parent, i) == i) roots.push_back(i);
    std::sort(roots.begin(), roots.end(), [&](int a, int b) {
        return mass[a] != mass[b] ? mass[a] > mass[b] : smallestId[a] < smallestId[b];
    });
    std::vector<int> pieceOfRoot(n, -1);
    Pieces pieces;
    for (size_t k = 0; k < roots.size(); ++k) {
        pieceOfRoot[roots[k]] = static_cast<int>(k);
        pieces.massFraction.push_back(total > 0.0 ? mass[roots[k]] / total : 0.0);
    }
    pieces.label.resize(n);
    for (int i = 0; i < n; ++i) pieces.label[i] = pieceOfRoot[root(parent, i)];
    return pieces;
}

TabletShape measureTablet(const ParticleStore& p, const Vec3& axis) {
    TabletShape shape;
    if (p.size() == 0) return shape;
    double mass = 0.0;
    for (int i = 0; i < p.size(); ++i) {
        shape.centroid += p.mass[i] * p.position.col(i);
        mass += p.mass[i];
    }
    shape.centroid /= mass;
    double lo = std::numeric_limits<double>::infinity(), hi = -lo, farthest = 0.0;
    for (int i = 0; i < p.size(); ++i) {
        const Vec3 d = p.position.col(i) - shape.centroid;
        const double along = d.dot(axis);
        lo = std::min(lo, along - p.radius[i]);
        hi = std::max(hi, along + p.radius[i]);
        farthest = std::max(farthest, (d - along * axis).norm() + p.radius[i]);
    }
    shape.thickness = hi - lo;
    shape.diameter = 2.0 * farthest;
    return shape;
}

namespace {

/// The live bonds, in key order, whose particles' centres lie on opposite sides of the plane.
std::vector<int> crossingBonds(const State& state, const Vec3& point, const Vec3& normal) {
    const ParticleStore& p = state.particles;
    const std::vector<int> indexOfId = indexById(p);
    const BondStore& bonds = state.bonds;
    std::vector<int> crossing;
    for (int b : bonds.byKey()) {
        const double sa = (p.position.col(indexOfId[bonds.idA[b]]) - point).dot(normal);
        const double sb = (p.position.col(indexOfId[bonds.idB[b]]) - point).dot(normal);
        if ((sa < 0.0) != (sb < 0.0)) crossing.push_back(b);
    }
    return crossing;
}

}  // namespace

std::vector<std::uint64_t> bondsAcrossPlane(const State& state, const Vec3& point,
                                            const Vec3& normal) {
    std::vector<std::uint64_t> keys;
    for (int b : crossingBonds(state, point, normal)) keys.push_back(state.bonds.key[b]);
    return keys;
}

double bondStrengthAcrossPlane(const State& state, const Vec3& point, const Vec3& normal) {
    double sum = 0.0;
    for (int b : crossingBonds(state, point, normal)) sum += state.bonds.breakForce[b];
    return sum;
}

double shareBroken(const std::vector<std::uint64_t>& plane, std::span<const BrokenBond> log) {
    if (plane.empty()) return 0.0;
    std::vector<std::uint64_t> broken;
    for (const BrokenBond& b : log) {
        const std::uint64_t key = pairKey(b.idA, b.idB);
        if (std::binary_search(plane.begin(), plane.end(), key)) broken.push_back(key);
    }
    std::sort(broken.begin(), broken.end());
    broken.erase(std::unique(broken.begin(), broken.end()), broken.end());
    return static_cast<double>(broken.size()) / static_cast<double>(plane.size());
}

}  // namespace tabletsim
