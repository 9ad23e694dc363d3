// state/particle_store.h — particles as a structure of arrays with stable ids (plain data).
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "core/vec.h"

namespace tabletsim {

/// Hot arrays (position, velocity, force) apart from cold ones (id, material). Storage index i is
/// not the particle id: particles may be reordered or removed; ids stay.
struct ParticleStore {
    Matrix3X position;                   ///< (3 x N) centre [m]
    Matrix3X velocity;                   ///< (3 x N) [m/s]
    Matrix3X angularVelocity;            ///< (3 x N) ω [rad/s]
    Matrix3X force;                      ///< (3 x N) total force of the last evaluation [N]
    Matrix3X torque;                     ///< (3 x N) total torque of the last evaluation [N·m]
    std::vector<double> radius;          ///< [m]
    std::vector<double> mass;            ///< m = ρ·4/3·π·R³ [kg]
    std::vector<double> inertia;         ///< I = 2/5·m·R² [kg·m²]
    std::vector<ParticleId> id;          ///< stable id
    std::vector<std::uint8_t> material;  ///< index into Model::materials

    int size() const { return static_cast<int>(radius.size()); }

    /// Appends one particle at rest; returns its storage index.
    int add(ParticleId pid, const Vec3& x, double r, double density, std::uint8_t mat) {
        const int n = size();
        auto grow = [n](Matrix3X& m) {
            m.conservativeResize(3, n + 1);
            m.col(n).setZero();
        };
        grow(position);
        grow(velocity);
        grow(angularVelocity);
        grow(force);
        grow(torque);
        position.col(n) = x;
        radius.push_back(r);
        const double m = density * sphereVolume(r);
        mass.push_back(m);
        inertia.push_back(0.4 * m * r * r);
        id.push_back(pid);
        material.push_back(mat);
        return n;
    }

    /// Rebuilds storage from a list of old indices: new index k holds old index order[k]
    /// (a permutation reorders; a subset removes).
    void select(const std::vector<int>& order) {
        const auto n = static_cast<Eigen::Index>(order.size());
        auto pick = [&](Matrix3X& m) {
            Matrix3X out(3, n);
            for (Eigen::Index k = 0; k < n; ++k) out.col(k) = m.col(order[k]);
            m.swap(out);
        };
        pick(position);
        pick(velocity);
        pick(angularVelocity);
        pick(force);
        pick(torque);
        auto pickVec = [&](auto& v) {
            std::remove_reference_t<decltype(v)> out;
            out.reserve(order.size());
            for (int i : order) out.push_back(v[i]);
            v.swap(out);
        };
        pickVec(radius);
        pickVec(mass);
        pickVec(inertia);
        pickVec(id);
        pickVec(material);
    }
};

/// Storage index for each id (−1 where absent); deterministic reductions iterate it.
inline std::vector<int> indexById(const ParticleStore& particles) {
    ParticleId maxId = -1;
    for (ParticleId id : particles.id) maxId = std::max(maxId, id);
    std::vector<int> index(static_cast<size_t>(maxId + 1), -1);
    for (int i = 0; i < particles.size(); ++i) index[particles.id[i]] = i;
    return index;
}

}  // namespace tabletsim
