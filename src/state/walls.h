// state/walls.h — die cylinder and punch planes: geometry, prescribed motion, recorded forces.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/vec.h"

namespace tabletsim {

/// Prescribed motion of a plane along its normal axis (docs/model.md §5, §12, §13).
struct WallMotion {
    /// kSinusoid: the compaction cycle, start → turn → start over 2·halfPeriod. kLinear, kCosine:
    /// one stroke from start to turn in halfPeriod, at constant speed or along a half cosine, then
    /// at rest at turn.
    enum class Kind { kFixed, kSinusoid, kLinear, kCosine } kind = Kind::kFixed;
    double start = 0.0;  ///< position at t0 [m] (height of the plane along z for punches)
    double turn = 0.0;   ///< sinusoid: position at t0 + halfPeriod (h_min); stroke: its end [m]
    double t0 = 0.0;     ///< start time [s]
    double halfPeriod = 0.5;  ///< sinusoid: T_c; stroke: its duration [s]

    /// Sinusoid: z_u(t) = turn + (start − turn)·(1 + cos(π·(t − t0)/T_c))/2 for t0 ≤ t ≤ t0 +
    /// 2·T_c (§5). Linear: start + (turn − start)·s; cosine: start + (turn − start)·(1 − cos πs)/2,
    /// s = (t − t0)/duration in [0, 1].
    double position(double t) const {
        switch (kind) {
            case Kind::kFixed:
                return start;
            case Kind::kSinusoid: {
                const double s = std::clamp((t - t0) / halfPeriod, 0.0, 2.0);
                return turn + (start - turn) * 0.5 * (1.0 + std::cos(kPi * s));
            }
            case Kind::kLinear:
                return start + (turn - start) * std::clamp((t - t0) / halfPeriod, 0.0, 1.0);
            case Kind::kCosine: {
                const double s = std::clamp((t - t0) / halfPeriod, 0.0, 1.0);
                return start + (turn - start) * 0.5 * (1.0 - std::cos(kPi * s));
            }
        }
        return start;
    }
    /// Time derivative of position [m/s].
    double speed(double t) const {
        const double s = (t - t0) / halfPeriod;
        switch (kind) {
            case Kind::kFixed:
                return 0.0;
            case Kind::kSinusoid:
                if (s < 0.0 || s > 2.0) return 0.0;
                return -(start - turn) * 0.5 * kPi / halfPeriod * std::sin(kPi * s);
            case Kind::kLinear:
                return s < 0.0 || s > 1.0 ? 0.0 : (turn - start) / halfPeriod;
            case Kind::kCosine:
                if (s < 0.0 || s > 1.0) return 0.0;
                return (turn - start) * 0.5 * kPi / halfPeriod * std::sin(kPi * s);
        }
        return 0.0;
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
