// model/collision.h — a collision of two bodies (or a body and a wall): the normal force of Eq. 1
// and the friction of §3 combined into the force and torque axis on the first body, in one
// branch-free form that the scalar path and every vector kernel evaluate (docs/model.md §2–3).
#pragma once

#include "model/contact_law.h"
#include "model/friction.h"

namespace tabletsim {

/// A collision's results on the first body and its new history.
struct Collision {
    double fx, fy, fz;     ///< force [N]
    double ax, ay, az;     ///< n × F_t; the torque on a side is R·(n × F_t) [N]
    double normal;         ///< normal force magnitude [N]
    double stiffness;      ///< k_eff for the time-step rule [N/m]
    double loadingForce;   ///< f(δ), for bond formation [N]
    double xi0, xi1, xi2;  ///< new tangential displacement ξ [m]
    double maxOverlap;     ///< new δ_max [m]
};

// Internal linkage: one copy per translation unit, as the laws in contact_law.h.
namespace {

/// The collision with normal force `normal` (either unloading variant) along unit normal n (from
/// the first body towards the second), relative velocity v of the first body at the contact point
/// [m/s] and tangential history ξ = (h0, h1, h2) [m]: F = −F_n·n + F_t with the tangential spring
/// of k_t = (2/7)·f'(δ) on v_t = v − (v·n)·n, capped by μ·F_n.
[[gnu::always_inline]] inline Collision collisionLane(const NormalForce& normal, double mu,
                                                      double nx, double ny, double nz, double vx,
                                                      double vy, double vz, double h0, double h1,
                                                      double h2, double dt) {
    const double overlapRate = (vx * nx + vy * ny) + vz * nz;  // > 0 while approaching
    const TangentialForce t = tangentialLane(
        h0, h1, h2, nx, ny, nz, vx - overlapRate * nx, vy - overlapRate * ny, vz - overlapRate * nz,
        dt, tangentialStiffness(normal.loadingStiffness), mu, normal.force);
    const double fn = normal.force;
    return {-fn * nx + t.fx,
            -fn * ny + t.fy,
            -fn * nz + t.fz,
            ny * t.fz - nz * t.fy,
            nz * t.fx - nx * t.fz,
            nx * t.fy - ny * t.fx,
            fn,
            normal.stiffness,
            normal.loadingForce,
            t.xi0,
            t.xi1,
            t.xi2,
            normal.maxOverlap};
}

}  // namespace
}  // namespace tabletsim
