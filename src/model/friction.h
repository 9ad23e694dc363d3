// model/friction.h — Cundall–Strack tangential friction with a Coulomb cap (docs/model.md §3, a
// [choice]), in one branch-free form that the scalar path and every vector kernel evaluate.
#pragma once

#include <cmath>

namespace tabletsim {

/// The tangential spring's new elastic displacement ξ [m] and its force on the first body [N].
struct TangentialForce {
    double fx, fy, fz;
    double xi0, xi1, xi2;
};

// Internal linkage: one copy per translation unit, as the laws in contact_law.h.
namespace {

/// Tangential stiffness k_t = (2/7)·f'(δ): normal and tangential periods alike [N/m].
[[gnu::always_inline]] inline double tangentialStiffness(double normalStiffness) {
    return 2.0 / 7.0 * normalStiffness;
}

/// One step of the tangential spring of a contact with unit normal n, history ξ = (h0, h1, h2)
/// and tangential velocity v_t of the first body relative to the second at the contact point
/// [m/s]: ξ is first rotated into the current tangent plane (its length kept), then ξ += v_t·Δt;
/// F_t = −k_t·ξ, capped by Coulomb |F_t| ≤ μ·|F_n| (on slip ξ is rescaled to the cap). dt [s],
/// kt [N/m], mu [-], normalForce [N] (its magnitude is used). Branch-free: every condition is a
/// select.
[[gnu::always_inline]] inline TangentialForce tangentialLane(double h0, double h1, double h2,
                                                             double nx, double ny, double nz,
                                                             double vtx, double vty, double vtz,
                                                             double dt, double kt, double mu,
                                                             double normalForce) {
    const double oldLength2 = (h0 * h0 + h1 * h1) + h2 * h2;
    const double hn = (h0 * nx + h1 * ny) + h2 * nz;
    double t0 = h0 - hn * nx, t1 = h1 - hn * ny, t2 = h2 - hn * nz;
    const double newLength2 = (t0 * t0 + t1 * t1) + t2 * t2;
    const double keepLength = std::sqrt(oldLength2 / newLength2);
    const bool rotated = oldLength2 > 0.0;
    const bool rescaled = rotated & (newLength2 > 0.0);
    t0 = rescaled ? t0 * keepLength : (rotated ? t0 : h0);
    t1 = rescaled ? t1 * keepLength : (rotated ? t1 : h1);
    t2 = rescaled ? t2 * keepLength : (rotated ? t2 : h2);
    t0 = t0 + vtx * dt;
    t1 = t1 + vty * dt;
    t2 = t2 + vtz * dt;
    double g0 = -kt * t0, g1 = -kt * t1, g2 = -kt * t2;
    const double cap = mu * std::abs(normalForce);
    const double ftLength2 = (g0 * g0 + g1 * g1) + g2 * g2;
    const bool slips = ftLength2 > cap * cap;
    const double toCap = cap / std::sqrt(ftLength2);
    g0 = slips ? g0 * toCap : g0;
    g1 = slips ? g1 * toCap : g1;
    g2 = slips ? g2 * toCap : g2;
    const bool springy = kt > 0.0;
    t0 = slips ? (springy ? -g0 / kt : 0.0) : t0;
    t1 = slips ? (springy ? -g1 / kt : 0.0) : t1;
    t2 = slips ? (springy ? -g2 / kt : 0.0) : t2;
    return {g0, g1, g2, t0, t1, t2};
}

}  // namespace
}  // namespace tabletsim
