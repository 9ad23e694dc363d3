// state/walls.h — die cylinder and punch planes: geometry, prescribed motion, recorded forces.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/vec.h"

namespace tabletsim {

/// Prescribed motion of a plane along its normal axis (docs/model.md §5).
struct WallMotion {
    enum class Kind { kFixed, kSinusoid } kind = Kind::kFixed;
    double start = 0.0;       ///< position at t0 [m] (height of the plane along z for punches)
    double turn = 0.0;        ///< sinusoid: position at t0 + halfPeriod (h_min) [m]
    double t0 = 0.0;          ///< start time [s]
    double halfPeriod = 0.5;  ///< T_c [s]

    /// z_u(t) = turn + (start − turn)·(1 + cos(π·(t − t0)/T_c))/2 for t0 ≤ t ≤ t0 + 2·T_c (§5).
    double position(double t) const {
        if (kind == Kind::kFixed) return start;
        const double s = std::clamp((t - t0) / halfPeriod, 0.0, 2.0);
        return turn + (start - turn) * 0.5 * (1.0 + std::cos(kPi * s));
    }
    /// Time derivative of position [m/s].
    double speed(double t) const {
        if (kind == Kind::kFixed) return 0.0;
        const double s = (t - t0) / halfPeriod;
        if (s < 0.0 || s > 2.0) return 0.0;
        return -(start - turn) * 0.5 * kPi / halfPeriod * std::sin(kPi * s);
    }
};

/// One rigid wall. Particles touch a plane from the side its normal points to and the die cylinder
/// from inside. A wall is infinitely heavy and carries its own material.
struct Wall {
    enum class Kind { kPlane, kCylinder } kind = Kind::kPlane;
    std::string name;
    Vec3 point = Vec3::Zero();    ///< plane: a point on it; cylinder: a point on the axis [m]
    Vec3 normal = Vec3::UnitZ();  ///< plane: unit normal towards the particles; cylinder: axis
    double radius = 0.0;          ///< cylinder radius [m]
    double zMin = -std::numeric_limits<double>::infinity();  ///< cylinder extent along z [m]
    double zMax = std::numeric_limits<double>::infinity();
    Vec3 velocity = Vec3::Zero();  ///< current translational velocity [m/s]
    WallMotion motion;             ///< planes: prescribed motion of point.z along z
    int material = 0;
    bool enabled =
        true;  ///< a disabled wall touches nothing (e.g. the upper punch during the fill)

    // Recorded by the engine at every force evaluation:
    Vec3 force = Vec3::Zero();  ///< total force the particles exert on the wall [N]
    double normalForce = 0.0;   ///< Σ of the normal force magnitudes on the wall [N]
    int contacts = 0;           ///< particles touching it
};

}  // namespace tabletsim
