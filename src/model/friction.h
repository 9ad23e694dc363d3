// model/friction.h — Cundall–Strack tangential friction with a Coulomb cap (MODEL.md §3, a
// [choice]).
#pragma once

#include <cmath>

#include "core/vec.h"

namespace tabletsim {

/// Tangential stiffness k_t = (2/7)·f'(δ): normal and tangential periods alike [N/m].
inline double tangentialStiffness(double normalStiffness) {
    return 2.0 / 7.0 * normalStiffness;
}

/// Advances the elastic tangential displacement ξ [m] of one contact by one step and returns the
/// tangential force on the first body [N]:
///   ξ is first rotated into the current tangent plane (its length kept), then ξ += v_t·Δt;
///   F_t = −k_t·ξ, capped by Coulomb |F_t| ≤ μ·|F_n| (on slip ξ is rescaled to the cap).
/// n: unit normal; vt: tangential velocity of the first body relative to the second at the contact
/// point [m/s]; dt [s]; kt [N/m]; mu [-]; normalForce [N] (magnitude used).
[[gnu::always_inline]] inline Vec3 tangentialForce(Vec3& xi, const Vec3& n, const Vec3& vt,
                                                   double dt, double kt, double mu,
                                                   double normalForce) {
    const double oldLength2 = xi.squaredNorm();
    if (oldLength2 > 0.0) {
        xi -= xi.dot(n) * n;
        const double newLength2 = xi.squaredNorm();
        if (newLength2 > 0.0) xi *= std::sqrt(oldLength2 / newLength2);
    }
    xi += vt * dt;
    Vec3 ft = -kt * xi;
    const double cap = mu * std::abs(normalForce);
    const double ftLength2 = ft.squaredNorm();
    if (ftLength2 > cap * cap) {
        ft *= cap / std::sqrt(ftLength2);
        xi = kt > 0.0 ? Vec3(-ft / kt) : Vec3::Zero();
    }
    return ft;
}

}  // namespace tabletsim
