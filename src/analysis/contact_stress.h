// analysis/contact_stress.h — what the contact network means per particle: the sum of its contact
// force magnitudes and its Love–Weber stress tensor with the pressure and von Mises invariants
// (docs/model.md §14).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "state/contact_network.h"
#include "state/particle_store.h"

namespace tabletsim {

using Matrix3 = Eigen::Matrix3d;

/// Per particle, in storage order.
struct ParticleStress {
    std::vector<double> forceSum;  ///< Σ |F_c| over the particle's contacts (walls too) [N]
    /// Love–Weber mean stress inside the particle, σ = (1/v)·Σ_c F_c ⊗ l_c, v = 4/3·π·R³, l_c the
    /// vector from its centre to contact c, F_c the force on it; tension positive [Pa]
    std::vector<Matrix3> stress;
};

/// The particles' stresses from their contacts (both sides of each pair), summed in the
/// network's order.
ParticleStress particleStress(const ParticleStore& particles, const ContactNetwork& network);

/// p = −tr(σ)/3, positive in compression [Pa].
double pressure(const Matrix3& stress);
/// √(3/2 · s:s) of the symmetric part's deviator s [Pa].
double vonMises(const Matrix3& stress);

}  // namespace tabletsim
