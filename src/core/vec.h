// core/vec.h — 3-vectors, particle-array shapes and ids shared by every module (Eigen).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "core/constants.h"

namespace tabletsim {

using Vec3 = Eigen::Vector3d;
using Matrix3X = Eigen::Matrix3Xd;  ///< (3 x N) arrays, one column per particle
using ParticleId = std::int32_t;    ///< stable particle id, independent of storage order

/// Key of an unordered particle pair: (lower id << 32) | higher id.
inline std::uint64_t pairKey(ParticleId a, ParticleId b) {
    const auto lo = static_cast<std::uint64_t>(a < b ? a : b);
    const auto hi = static_cast<std::uint64_t>(a < b ? b : a);
    return (lo << 32) | hi;
}

}  // namespace tabletsim
