// model/bond_law.h — bonds between pressed particles: formation, Eq. 2 relaxation, Eq. 3 force with
// the smoothing multiplier L, Eq. 4 re-forming, Eq. 5 breaking force (docs/model.md §4); a bonded
// pair in one branch-free form that the scalar path and the bonded vector kernel evaluate.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/constants.h"
#include "core/exp.h"
#include "model/contact_law.h"
#include "model/friction.h"

namespace tabletsim {

/// How a pressed bond pushes back on its way from R_f to R_r (docs/model.md §4).
enum class BondRepulsion {
    kElastic,  ///< along Eq. 1's loading curve f, smoothed by L: the work of pressing returns
    kPlastic,  ///< [choice] along the plastic variant's unloading line from the forming overlap
};

/// Bond constants. The paper gives B_lim only; F_mb, K_b and k_rel are inputs whose defaults give
/// the paper's bond counts (docs/calibration.md).
struct BondParams {
    double minForce = 0.003;     ///< F_mb: a touching pair bonds when f(S − r) exceeds it [N]
    double coefficient = 1.0e6;  ///< K_b: breaking force per contact area, F_BMax = K_b·A_s [N/m²]
    double relaxation = 0.5;     ///< k_rel of Eq. 2, in [0, 1] [-]
    double reformLimit = 1.05;   ///< B_lim of Eq. 4, ≥ 1 [-]
    double dampingRatio = 0.1;   ///< plastic unloading: bond damping as a fraction of critical [-]
    BondRepulsion repulsion = BondRepulsion::kElastic;  ///< plastic unloading only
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

/// Bond force along the normal (positive = repulsive) and its stiffness |dF/dr|.
struct BondForce {
    double force = 0.0;             ///< [N]
    double stiffness = 0.0;         ///< [N/m], for the time-step rule
    double loadingStiffness = 0.0;  ///< f' at the branch's overlap, for the tangential spring [N/m]
};

/// One step of a bonded pair: its results on the first particle and its new history.
struct BondedPair {
    double fx, fy, fz;     ///< force [N] (0 when the bond broke)
    double ax, ay, az;     ///< n × F_t [N]
    double applied;        ///< bond force as applied, + repulsive [N] (0 when the bond broke)
    double stiffness;      ///< k_eff for the time-step rule [N/m]
    double xi0, xi1, xi2;  ///< new tangential displacement ξ [m] (kept when the bond broke)
    bool broke;            ///< the bond transmitted more tension than F_BMax
    bool reforms;          ///< unbroken and pressed past Eq. 4's limit
};

// Internal linkage: one copy per translation unit, as the laws in contact_law.h.
namespace {

/// Eq. 4: pressed further, the bond re-forms shorter when r < B_lim·R_f + (1 − B_lim)·S.
[[gnu::always_inline]] inline bool bondReforms(const BondParams& p, double formDistance,
                                               double touching, double r) {
    return r < p.reformLimit * formDistance + (1.0 - p.reformLimit) * touching;
}

/// Breaking: the attractive force the bond transmits exceeds F_BMax [choice: the force as applied,
/// with L and B'].
[[gnu::always_inline]] inline bool bondBreaks(double appliedForce, double breakForce) {
    return (appliedForce < 0.0) & (-appliedForce > breakForce);
}

/// docs/model.md §4, with S = touching distance, R_f, R_r, δ_r = S − R_r and w = R_r − R_f:
///   r ≤ R_f            : F =  f(S − r)                        (the collision force, Eq. 1)
///   R_f < r ≤ R_r      : F =  f(S − r)·(R_r − r)/w            (L = |r − R_r|/w)
///   R_r < r < R_r + w  : F = −f(δ_r + (r − R_r))·(r − R_r)/w  (Eq. 3 mirrored about R_r, with L)
///   r ≥ R_r + w        : F = −f(δ_r + (r − R_r))              (Eq. 3)
/// so F(R_r + x) = −F(R_r − x) and F(R_r) = 0. With w = 0 (k_rel = 0) there is no smoothing zone.
/// With `plasticRepulsion` the pressed branch above R_f is instead the smaller of f(S − r)·L and
/// the plastic variant's unloading line from the forming overlap S − R_f (plasticNormalLane), so
/// a bond released from its forming distance returns at most the fraction B of the work that
/// pressed it, as an unbonded contact does [choice, docs/model.md §4]; the pulled branch is
/// unchanged. Eq. 1's exponential is reproducibleExp (core/exp.h), the same bits in every vector
/// width.
[[gnu::always_inline]] inline BondForce bondForceLane(const ContactLaw& law, double touching,
                                                      double rf, double rr, double r,
                                                      bool plasticRepulsion = false) {
    const double w = rr - rf;
    const bool compressed = r <= rr;
    // Overlap at which f is evaluated: S − r below R_r, its mirror δ_r + (r − R_r) above.
    const double overlap = compressed ? touching - r : (touching - rr) + (r - rr);
    const double e = reproducibleExp(law.a * overlap);
    const double f = law.k * overlap + law.A * (e - 1.0);
    const double fPrime = law.k + law.A * law.a * e;
    const double sign = compressed ? 1.0 : -1.0;
    const double distanceFromRest = std::abs(r - rr);
    const bool smoothed = (w > 0.0) & (distanceFromRest < w) & ((r > rf) | !compressed);
    const double L = distanceFromRest / w;
    const double force = smoothed ? sign * f * L : sign * f;
    const double stiffness = smoothed ? fPrime * L + f / w : fPrime;
    if (!plasticRepulsion) return {force, stiffness, fPrime};
    const double formOverlap = touching - rf;
    const NormalForce line =
        plasticNormalLane(law, touching - r, formOverlap, e, reproducibleExp(law.a * formOverlap));
    const bool unloads = compressed & (r > rf) & (line.force < force);
    return {unloads ? line.force : force, unloads ? line.stiffness : stiffness, fPrime};
}

/// A bonded pair of touching distance S and bond (R_f, R_r, F_BMax) at centre distance r > 0 along
/// unit normal n (first towards second), relative velocity v of the first at the contact point
/// [m/s], effective mass mEff [kg] and tangential history ξ = (h0, h1, h2) [m]: the bond force of
/// §4 instead of the collision, with B' as for collisions where `paperSwitch` (1 while |r − R_r|
/// grows, B while it shrinks), or else (plastic unloading) B' = 1 and a viscous term −c·ṙ,
/// c = ζ·2·√(m_eff·k_eff), and the pressed branch of bondForceLane's `plasticRepulsion` (the
/// caller's reading of bond.repulsion: a constant in the vector kernel, which sweeps each choice
/// in its own loop). Friction acts while r < S, capped by μ·|F|. A bond that transmits more
/// tension than F_BMax breaks (bondBreaks) and carries nothing this step. Branch-free: every
/// condition is a select.
[[gnu::always_inline]] inline BondedPair bondedPairLane(
    const ContactLaw& law, const BondParams& bond, bool paperSwitch, bool plasticRepulsion,
    double mu, double touching, double rf, double rr, double breakForce, double r, double nx,
    double ny, double nz, double vx, double vy, double vz, double mEff, double h0, double h1,
    double h2, double dt) {
    const BondForce bf = bondForceLane(law, touching, rf, rr, r, plasticRepulsion);
    const double rRate = -((vx * nx + vy * ny) + vz * nz);  // dr/dt
    const bool movingAwayFromRest = (r - rr) * rRate >= 0.0;
    const double applied = !paperSwitch || movingAwayFromRest ? bf.force : bf.force * law.B;
    const bool broke = bondBreaks(applied, breakForce);
    const double normal =
        paperSwitch ? applied
                    : applied - bond.dampingRatio * 2.0 * std::sqrt(mEff * bf.stiffness) * rRate;
    const TangentialForce t =
        tangentialLane(h0, h1, h2, nx, ny, nz, vx + rRate * nx, vy + rRate * ny, vz + rRate * nz,
                       dt, tangentialStiffness(bf.loadingStiffness), mu, applied);
    const bool rubs = r < touching;
    const double g0 = rubs ? t.fx : 0.0, g1 = rubs ? t.fy : 0.0, g2 = rubs ? t.fz : 0.0;
    return {broke ? 0.0 : -normal * nx + g0,
            broke ? 0.0 : -normal * ny + g1,
            broke ? 0.0 : -normal * nz + g2,
            broke ? 0.0 : ny * g2 - nz * g1,
            broke ? 0.0 : nz * g0 - nx * g2,
            broke ? 0.0 : nx * g1 - ny * g0,
            broke ? 0.0 : applied,
            bf.stiffness,
            broke ? h0 : (rubs ? t.xi0 : 0.0),
            broke ? h1 : (rubs ? t.xi1 : 0.0),
            broke ? h2 : (rubs ? t.xi2 : 0.0),
            broke,
            static_cast<bool>(!broke & bondReforms(bond, rf, touching, r))};
}

/// bondForceLane for a bond's shape.
[[gnu::always_inline]] inline BondForce bondForce(const ContactLaw& law, double touching,
                                                  const BondShape& b, double r,
                                                  bool plasticRepulsion = false) {
    return bondForceLane(law, touching, b.formDistance, b.relaxedDistance, r, plasticRepulsion);
}

}  // namespace
}  // namespace tabletsim
