// model/contact_law.h — the paper's normal contact law (Eq. 1) and its two unloading variants
// (MODEL.md §2).
#pragma once

#include <algorithm>
#include <cmath>

namespace tabletsim {

/// How a contact unloads; see docs/model.md for the measurements behind the default.
enum class Unloading {
    kPaper,  ///< Eq. 1 as printed: F = B'·f(δ), B' = 1 while δ grows, B while it shrinks
    kPlastic,  ///< [choice] continuous Walton–Braun style unloading with the same energy return B·W
};

/// Eq. 1 of the paper: f(δ) = k·δ + A·(exp(a·δ) − 1), f(0) = 0. Parameters only, no state.
struct ContactLaw {
    double k = 900.0;    ///< linear stiffness [N/m]
    double a = 60000.0;  ///< exponential rate [1/m]
    double A = 0.00032;  ///< exponential magnitude [N]
    double B = 0.1;      ///< elasticity: fraction of the work returned on separation [-]

    /// Loading force f(δ) [N] for overlap δ ≥ 0 [m] (Eq. 1 with B' = 1).
    double force(double overlap) const { return k * overlap + A * (std::exp(a * overlap) - 1.0); }
    /// Loading stiffness f'(δ) = k + A·a·exp(a·δ) [N/m]; drives the time step.
    double stiffness(double overlap) const { return k + A * a * std::exp(a * overlap); }
    /// Work of loading W(δ) = ∫₀^δ f = k·δ²/2 + A·((exp(a·δ) − 1)/a − δ) [J].
    double work(double overlap) const { return workGivenExp(overlap, std::exp(a * overlap)); }
    /// W(δ) when e = exp(a·δ) is already known (one exponential per contact and step).
    double workGivenExp(double overlap, double e) const {
        const double x = a * overlap;
        // (exp(x) − 1)/a − δ = δ·x·(1/2 + x/6 + x²/24 + …): the series where the difference
        // cancels.
        const double expPart =
            x < 1e-3 ? overlap * x * (0.5 + x * (1.0 / 6.0 + x / 24.0)) : (e - 1.0) / a - overlap;
        return 0.5 * k * overlap * overlap + A * expPart;
    }
    /// Residual overlap of plastic unloading from δ_max: δ_p = δ_max − 2·B·W(δ_max)/f(δ_max) [m].
    double plasticResidual(double maxOverlap) const {
        if (maxOverlap <= 0.0) return 0.0;
        return maxOverlap - 2.0 * B * work(maxOverlap) / force(maxOverlap);
    }
};

/// exp(a·δ), or 1 for a linear law (A = 0), where it is multiplied by zero anyway: the results are
/// the same bit for bit and a linear law costs no exponential.
[[gnu::always_inline]] inline double exponentialTerm(const ContactLaw& law, double overlap) {
    return law.A != 0.0 ? std::exp(law.a * overlap) : 1.0;
}

/// Normal force of one contact and the stiffness that bounds the time step.
struct NormalForce {
    double force = 0.0;             ///< repulsive magnitude along the normal [N]
    double stiffness = 0.0;         ///< k_eff for the time-step rule [N/m]
    double loadingStiffness = 0.0;  ///< f'(δ) at the current overlap, for k_t (§3) [N/m]
    double loadingForce = 0.0;      ///< f(δ) at the current overlap (bond formation, §4) [N]
};

/// Paper variant (Eq. 1): F = B'·f(δ) with B' = 1 while the overlap grows (rate ≥ 0), B otherwise.
[[gnu::always_inline]] inline NormalForce paperNormalForce(const ContactLaw& law, double overlap,
                                                           double overlapRate) {
    if (overlap <= 0.0) return {};
    const double e = exponentialTerm(law, overlap);  // the one exponential of this contact and step
    const double f = law.k * overlap + law.A * (e - 1.0);
    const double stiffness = law.k + law.A * law.a * e;
    const double bPrime = overlapRate >= 0.0 ? 1.0 : law.B;
    return {bPrime * f, stiffness, stiffness, f};
}

/// Plastic variant [choice]: load along f while δ ≥ δ_max; below it unload and reload along the
/// line from (δ_max, f(δ_max)) to zero force at δ_p, zero force below δ_p. The returned work is
/// exactly B·W(δ_max), so the restitution is √B as for the paper variant, and the force is
/// continuous. Updates maxOverlap (the contact's history); it is reset when the contact opens (δ ≤
/// 0). The stiffness is the steeper of f'(δ) and the unloading slope, which the next step may
/// follow.
[[gnu::always_inline]] inline NormalForce plasticNormalForce(const ContactLaw& law, double overlap,
                                                             double& maxOverlap) {
    if (overlap <= 0.0) {
        maxOverlap = 0.0;
        return {};
    }
    const double e = exponentialTerm(law, overlap);
    const double loadingStiffness = law.k + law.A * law.a * e;
    if (overlap >= maxOverlap) {  // loading along f; the next step may unload along the line
        maxOverlap = overlap;
        const double f = law.k * overlap + law.A * (e - 1.0);
        const double unloadSlope = f * f / (2.0 * law.B * law.workGivenExp(overlap, e));
        return {f, std::max(loadingStiffness, unloadSlope), loadingStiffness, f};
    }
    const double eMax = exponentialTerm(law, maxOverlap);
    const double fMax = law.k * maxOverlap + law.A * (eMax - 1.0);
    const double unloadSlope = fMax * fMax / (2.0 * law.B * law.workGivenExp(maxOverlap, eMax));
    const double force = std::max(0.0, fMax - unloadSlope * (maxOverlap - overlap));
    return {force, std::max(law.k + law.A * law.a * eMax, unloadSlope), loadingStiffness,
            law.k * overlap + law.A * (e - 1.0)};
}

/// Overlap δ_max at which plastic unloading would have zero force exactly at `overlap` (δ_p(δ_max)
/// = overlap). Used when a bond breaks while the spheres still overlap: the pair then continues as
/// an unbonded contact that carries no force at its current overlap [choice, docs/model.md].
inline double maxOverlapForZeroForce(const ContactLaw& law, double overlap) {
    if (overlap <= 0.0) return 0.0;
    double lo = overlap, hi = overlap;
    while (law.plasticResidual(hi) < overlap) hi *= 2.0;
    for (int it = 0; it < 80 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (law.plasticResidual(mid) < overlap ? lo : hi) = mid;
    }
    return hi;
}

/// Arithmetic mean of two laws: the pair law of two different materials [choice, docs/model.md].
inline ContactLaw mixLaws(const ContactLaw& p, const ContactLaw& q) {
    return {0.5 * (p.k + q.k), 0.5 * (p.a + q.a), 0.5 * (p.A + q.A), 0.5 * (p.B + q.B)};
}

}  // namespace tabletsim
