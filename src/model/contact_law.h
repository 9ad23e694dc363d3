// model/contact_law.h — the paper's normal contact law (Eq. 1) and its two unloading variants
// (docs/model.md §2); the plastic variant in one branch-free form that the scalar path and every
// vector kernel evaluate.
#pragma once

#include <algorithm>
#include <cmath>

namespace tabletsim {

/// How a contact unloads (docs/model.md §2 gives the measurements behind the default).
enum class Unloading {
    kPaper,  ///< Eq. 1 as printed: F = B'·f(δ), B' = 1 while δ grows, B while it shrinks
    kPlastic,  ///< [choice] continuous Walton–Braun style unloading with the same energy return B·W
};

/// Eq. 1 of the paper: f(δ) = k·δ + A·(exp(a·δ) − 1), f(0) = 0, and the elasticity B. The defaults
/// are the constants calibrated to the paper's measured forces (docs/calibration.md).
struct ContactLaw {
    double k = 20.7;      ///< linear stiffness [N/m]
    double a = 20000.0;   ///< exponential rate [1/m]
    double A = 0.003105;  ///< exponential magnitude [N]
    double B = 0.1;       ///< elasticity: fraction of the work returned on separation [-]

    /// Loading force f(δ) [N] for overlap δ ≥ 0 [m] (Eq. 1 with B' = 1).
    double force(double overlap) const;
    /// Loading stiffness f'(δ) = k + A·a·exp(a·δ) [N/m]; drives the time step.
    double stiffness(double overlap) const;
    /// Work of loading W(δ) = ∫₀^δ f = k·δ²/2 + A·((exp(a·δ) − 1)/a − δ) [J].
    double work(double overlap) const;
    /// Residual overlap of plastic unloading from δ_max: δ_p = δ_max − 2·B·W(δ_max)/f(δ_max) [m].
    double plasticResidual(double maxOverlap) const;
};

/// Normal force of one contact and what the step needs of it.
struct NormalForce {
    double force = 0.0;             ///< repulsive magnitude along the normal [N]
    double stiffness = 0.0;         ///< k_eff for the time-step rule [N/m]
    double loadingStiffness = 0.0;  ///< f'(δ) at the current overlap, for k_t (§3) [N/m]
    double loadingForce = 0.0;      ///< f(δ) at the current overlap (bond formation, §4) [N]
    double maxOverlap = 0.0;        ///< plastic unloading: δ_max after this step [m]
};

// Internal linkage: every translation unit that includes this, one per vector instruction set
// among them, compiles its own copy of these functions (one inline function shared between them
// could run one instruction set's code on a processor without it).
namespace {

/// W(δ) when e = exp(a·δ) is already known (one exponential per contact and step) [J].
[[gnu::always_inline]] inline double workGivenExp(const ContactLaw& law, double overlap, double e) {
    const double x = law.a * overlap;
    // (exp(x) − 1)/a − δ = δ·x·(1/2 + x/6 + x²/24 + …): the series where the difference cancels.
    const double expPart =
        x < 1e-3 ? overlap * x * (0.5 + x * (1.0 / 6.0 + x / 24.0)) : (e - 1.0) / law.a - overlap;
    return 0.5 * law.k * overlap * overlap + law.A * expPart;
}

/// Plastic unloading [choice] at overlap δ > 0 with δ_max the largest overlap so far, ex =
/// exp(a·δ) and exMax = exp(a·δ_max) (1 for a linear law, A = 0): load along f while δ ≥ δ_max;
/// below it unload and reload along the line from (δ_max, f(δ_max)) to zero force at δ_p, zero
/// below δ_p. The returned work is exactly B·W(δ_max), so the restitution is √B as for the paper
/// variant, and the force is continuous. The stiffness is the steeper of f' and the unloading
/// slope, which the next step may follow. Branch-free: every condition is a select.
[[gnu::always_inline]] inline NormalForce plasticNormalLane(const ContactLaw& law, double overlap,
                                                            double maxOverlap, double ex,
                                                            double exMax) {
    const double k = law.k, a = law.a, A = law.A;
    const bool loading = overlap >= maxOverlap;
    const double peak = loading ? overlap : maxOverlap;  // δ_max after this step
    const double exPeak = loading ? ex : exMax;
    const double f = k * overlap + A * (ex - 1.0);  // Eq. 1
    const double loadingStiffness = k + A * a * ex;
    const double fPeak = k * peak + A * (exPeak - 1.0);
    const double unloadSlope = fPeak * fPeak / (2.0 * law.B * workGivenExp(law, peak, exPeak));
    const double line = fPeak - unloadSlope * (peak - overlap);
    const double peakStiffness = k + A * a * exPeak;
    return {loading ? f : (0.0 < line ? line : 0.0),
            peakStiffness < unloadSlope ? unloadSlope : peakStiffness, loadingStiffness, f, peak};
}

/// exp(a·δ), or 1 for a linear law (A = 0), where it is multiplied by zero anyway: the results are
/// the same bit for bit and a linear law costs no exponential.
[[gnu::always_inline]] inline double exponentialTerm(const ContactLaw& law, double overlap) {
    return law.A != 0.0 ? std::exp(law.a * overlap) : 1.0;
}

/// Paper variant (Eq. 1): F = B'·f(δ) with B' = 1 while the overlap grows (rate ≥ 0), B otherwise.
[[gnu::always_inline]] inline NormalForce paperNormalForce(const ContactLaw& law, double overlap,
                                                           double overlapRate) {
    if (overlap <= 0.0) return {};
    const double e = exponentialTerm(law, overlap);  // the one exponential of this contact and step
    const double f = law.k * overlap + law.A * (e - 1.0);
    const double stiffness = law.k + law.A * law.a * e;
    const double bPrime = overlapRate >= 0.0 ? 1.0 : law.B;
    return {bPrime * f, stiffness, stiffness, f, 0.0};
}

/// Plastic variant (plasticNormalLane) at any overlap: updates maxOverlap (the contact's history),
/// which is reset when the contact opens (δ ≤ 0).
[[gnu::always_inline]] inline NormalForce plasticNormalForce(const ContactLaw& law, double overlap,
                                                             double& maxOverlap) {
    if (overlap <= 0.0) {
        maxOverlap = 0.0;
        return {};
    }
    const double e = exponentialTerm(law, overlap);
    const double eMax = overlap >= maxOverlap ? e : exponentialTerm(law, maxOverlap);
    const NormalForce normal = plasticNormalLane(law, overlap, maxOverlap, e, eMax);
    maxOverlap = normal.maxOverlap;
    return normal;
}

}  // namespace

/// Overlap δ_max at which plastic unloading would have zero force exactly at `overlap` (δ_p(δ_max)
/// = overlap). Used when a bond breaks while the spheres still overlap: the pair then continues as
/// an unbonded contact that carries no force at its current overlap [choice, docs/model.md §4].
double maxOverlapForZeroForce(const ContactLaw& law, double overlap);

/// Arithmetic mean of two laws: the pair law of two different materials [choice, docs/model.md
/// §2].
ContactLaw mixLaws(const ContactLaw& p, const ContactLaw& q);

}  // namespace tabletsim
