// model/bond_law.h — bonds between pressed particles: formation, Eq. 2 relaxation, Eq. 3 force with
// the smoothing multiplier L, Eq. 4 re-forming, Eq. 5 breaking force (MODEL.md §4).
#pragma once

#include <algorithm>
#include <cmath>

#include "core/exp.h"
#include "core/vec.h"
#include "model/contact_law.h"

namespace tabletsim {

/// Bond constants. The paper gives B_lim only; F_mb, K_b and k_rel are inputs (docs/model.md).
struct BondParams {
    double minForce = 0.003;     ///< F_mb: a touching pair bonds when f(S − r) exceeds it [N]
    double coefficient = 1.0e6;  ///< K_b: breaking force per contact area, F_BMax = K_b·A_s [N/m²]
    double relaxation = 0.5;     ///< k_rel of Eq. 2, in [0, 1] [-]
    double reformLimit = 1.05;   ///< B_lim of Eq. 4, ≥ 1 [-]
    double dampingRatio = 0.1;   ///< plastic unloading: bond damping as a fraction of critical [-]
};

/// Area of the circle in which spheres of radii ri, rj intersect at centre distance d [m²]:
/// π·ρ², ρ² = ri² − ((d² + ri² − rj²)/(2d))²; zero when they do not intersect.
inline double intersectionArea(double ri, double rj, double d) {
    if (d >= ri + rj || d <= 0.0) return 0.0;
    const double x = (d * d + ri * ri - rj * rj) / (2.0 * d);
    return kPi * std::max(0.0, ri * ri - x * x);
}

/// What a bond remembers of its forming: R_f, R_r, A_s and F_BMax.
struct BondShape {
    double formDistance = 0.0;     ///< R_f: centre distance at forming [m]
    double relaxedDistance = 0.0;  ///< R_r = R_f + (S − R_f)·k_rel (Eq. 2) [m]
    double area = 0.0;             ///< A_s: intersection circle at R_f [m²]
    double breakForce = 0.0;       ///< F_BMax = K_b·A_s (Eq. 5) [N]
};

/// Shape of a bond formed (or re-formed) at centre distance r between spheres ri, rj.
inline BondShape shapeBond(const BondParams& p, double ri, double rj, double r) {
    const double touching = ri + rj;  // S
    BondShape b;
    b.formDistance = r;
    b.relaxedDistance = r + (touching - r) * p.relaxation;  // Eq. 2
    b.area = intersectionArea(ri, rj, r);
    b.breakForce = p.coefficient * b.area;  // Eq. 5
    return b;
}

/// Formation: an unbonded pair in contact bonds when the force needed to keep it overlapped,
/// the loading force f(S − r) (B' not applied), exceeds F_mb.
inline bool bondForms(const BondParams& p, double loadingForce) {
    return loadingForce > p.minForce;
}

/// Eq. 4: pressed further, the bond re-forms shorter when r < B_lim·R_f + (1 − B_lim)·S.
inline bool bondReforms(const BondParams& p, double formDistance, double touching, double r) {
    return r < p.reformLimit * formDistance + (1.0 - p.reformLimit) * touching;
}

/// Bond force along the normal (positive = repulsive) and its stiffness |dF/dr|.
struct BondForce {
    double force = 0.0;             ///< [N]
    double stiffness = 0.0;         ///< [N/m], for the time-step rule
    double loadingStiffness = 0.0;  ///< f' at the branch's overlap, for the tangential spring [N/m]
};

/// MODEL.md §4, with S = touching distance, δ_r = S − R_r and w = R_r − R_f:
///   r ≤ R_f            : F =  f(S − r)                        (the collision force, Eq. 1)
///   R_f < r ≤ R_r      : F =  f(S − r)·(R_r − r)/w            (L = |r − R_r|/w)
///   R_r < r < R_r + w  : F = −f(δ_r + (r − R_r))·(r − R_r)/w  (Eq. 3 mirrored about R_r, with L)
///   r ≥ R_r + w        : F = −f(δ_r + (r − R_r))              (Eq. 3)
/// so F(R_r + x) = −F(R_r − x) and F(R_r) = 0. With w = 0 (k_rel = 0) there is no smoothing zone.
inline BondForce bondForce(const ContactLaw& law, double touching, const BondShape& b, double r) {
    const double rf = b.formDistance, rr = b.relaxedDistance;
    const double w = rr - rf;
    const bool compressed = r <= rr;
    // Overlap at which f is evaluated: S − r below R_r, its mirror δ_r + (r − R_r) above.
    const double overlap = compressed ? touching - r : (touching - rr) + (r - rr);
    // Eq. 1's exponential as the vector kernel evaluates it (engine/bonded_kernel_body.inc), so
    // the scalar loop and the kernel give the same bits; within 1 ulp of std::exp.
    const double e = reproducibleExp(law.a * overlap);
    const double f = law.k * overlap + law.A * (e - 1.0);
    const double fPrime = law.k + law.A * law.a * e;
    const double sign = compressed ? 1.0 : -1.0;
    const double distanceFromRest = std::abs(r - rr);
    if (w > 0.0 && distanceFromRest < w && (compressed ? r > rf : true)) {
        const double L = distanceFromRest / w;
        return {sign * f * L, fPrime * L + f / w, fPrime};
    }
    return {sign * f, fPrime, fPrime};
}

/// Breaking: the attractive force the bond transmits exceeds F_BMax [choice: the force as applied,
/// with L and B'].
inline bool bondBreaks(double appliedForce, double breakForce) {
    return appliedForce < 0.0 && -appliedForce > breakForce;
}

}  // namespace tabletsim
