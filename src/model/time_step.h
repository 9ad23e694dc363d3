// model/time_step.h — the adaptive time-step rule of docs/model.md §6 (a [choice]; the paper gives
// none).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/contact_law.h"

namespace tabletsim {

/// Parameters of Δt = min(Δt_max, C_c·min √(m_eff/k_eff), C_v·R_min/v_max), growth bounded.
struct TimeStepRule {
    double maxStep = 0.0;          ///< Δt_max [s]; 0: resolveModel sets the first-touch bound
    double stiffnessFactor = 0.0;  ///< C_c [-]; 0: resolveModel sets defaultStiffnessFactor
    double velocityFactor = 0.02;  ///< C_v [-]
    double growthLimit = 1.05;  ///< a step may grow by at most this factor [-]; it shrinks at once
};

/// Default stiffness factor C_c of each unloading variant: the restitution within 1e-3 of √B
/// (docs/model.md §6).
inline double defaultStiffnessFactor(Unloading unloading) {
    return unloading == Unloading::kPaper ? 0.02 : 0.10;
}

/// Stiffness-limited step of one contact: C_c·√(m_eff/k_eff) [s].
inline double contactStepLimit(double stiffnessFactor, double effectiveMass, double stiffness) {
    return stiffness > 0.0 ? stiffnessFactor * std::sqrt(effectiveMass / stiffness)
                           : std::numeric_limits<double>::infinity();
}

/// m_eff/k_eff of one contact [s²]: the engine keeps the minimum over contacts (StepLimitMinimum,
/// below) and takes one square root, C_c·√(min m_eff/k_eff), which equals the minimum of
/// contactStepLimit bit for bit (the rounded square root and the product are monotonic).
inline double massPerStiffness(double effectiveMass, double stiffness) {
    return stiffness > 0.0 ? effectiveMass / stiffness : std::numeric_limits<double>::infinity();
}

/// The running minimum of m_eff/k_eff over the contacts of a step [s²], equal bit for bit to the
/// minimum of massPerStiffness, with a division only for a contact that may lower it. A contact
/// is skipped when m·k_min ≥ m_min·k·(1 + 10⁻¹⁴): then m/k > m_min/k_min·(1 + 10⁻¹⁴ − 4ε) in exact
/// arithmetic (each of the two products and the factor rounds by at most ε = 2⁻⁵³, ε ≈ 1.1·10⁻¹⁶),
/// so its rounded quotient cannot be below the rounded minimum. The first contact with k > 0
/// always passes (k_min starts at 0).
struct StepLimitMinimum {
    double massPerStiffness = std::numeric_limits<double>::infinity();  ///< min m_eff/k_eff [s²]
    double mass = 1.0;       ///< m_eff of the contact that set it [kg]
    double stiffness = 0.0;  ///< its k_eff [N/m]

    /// Takes one contact's effective mass [kg] and stiffness [N/m] (no limit when k ≤ 0).
    [[gnu::always_inline]] void add(double effectiveMass, double contactStiffness) {
        if (!(contactStiffness > 0.0) ||
            effectiveMass * stiffness >= mass * contactStiffness * (1.0 + 1e-14))
            return;
        const double q = tabletsim::massPerStiffness(effectiveMass, contactStiffness);
        if (q < massPerStiffness) {
            massPerStiffness = q;
            mass = effectiveMass;
            stiffness = contactStiffness;
        }
    }

    /// Takes the minimum m_eff/k_eff of contacts evaluated elsewhere [s²]. The skip test above
    /// stays exact: it still compares with the contact that set the minimum before, whose ratio
    /// is not below the new minimum, so whatever it skips cannot lower the new one.
    void addMinimum(double minMassPerStiffness) {
        if (minMassPerStiffness < massPerStiffness) massPerStiffness = minMassPerStiffness;
    }
};

/// Effective mass of a pair m_i·m_j/(m_i + m_j) [kg]; a wall has infinite mass (pass m_j ≤ 0).
inline double effectiveMass(double mi, double mj) {
    return mj > 0.0 ? mi * mj / (mi + mj) : mi;
}

/// Next step: the rule's minimum, never more than growthLimit × the previous step.
inline double nextTimeStep(const TimeStepRule& rule, double previous, double contactLimit,
                           double minRadius, double maxSpeed) {
    double dt = std::min(rule.maxStep, contactLimit);
    if (maxSpeed > 0.0) dt = std::min(dt, rule.velocityFactor * minRadius / maxSpeed);
    if (previous > 0.0) dt = std::min(dt, rule.growthLimit * previous);
    return dt;
}

}  // namespace tabletsim
