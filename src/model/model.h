// model/model.h — everything that stays fixed while the engine steps (MuJoCo's mjModel): the
// materials, the unloading variant, the time-step rule, gravity, the skin and the bond law.
#pragma once

#include <vector>

#include "core/vec.h"
#include "model/bond_law.h"
#include "model/contact_law.h"
#include "model/time_step.h"

namespace tabletsim {

/// Standard gravity [m/s²]: every phase of a run feels it (docs/model.md §7).
inline constexpr double kStandardGravity = 9.81;

/// One material: the Eq. 1 constants, friction and density.
struct Material {
    ContactLaw law;
    double friction = 0.3;    ///< μ [-]
    double density = 1530.0;  ///< ρ [kg/m³]
};

/// The physics of a run. Built once (scenario/build.h) and resolved against its particles
/// (engine/resolve_model.h); the engine only reads it. A phase with other physics — bonds forming
/// in the compaction, not in the fill — runs on a Model of its own.
struct Model {
    std::vector<Material> materials;
    Unloading unloading = Unloading::kPlastic;
    TimeStepRule timeStep;
    Vec3 gravity = Vec3(0.0, 0.0, -kStandardGravity);  ///< [m/s²]
    double skin = 0.0;  ///< Verlet skin [m]; 0: resolveModel sets 0.2 × R_max
    BondParams bond;
    bool bondsForm = false;  ///< touching pairs bond (docs/model.md §4); off during the die fill

    /// Pair law of two materials (mixed when they differ) and its friction coefficient.
    const ContactLaw& pairLaw(int mi, int mj) const { return pairLaws[mi * materials.size() + mj]; }
    double pairFriction(int mi, int mj) const { return pairFrictions[mi * materials.size() + mj]; }

    /// (materials x materials) tables filled by resolveModel.
    std::vector<ContactLaw> pairLaws;
    std::vector<double> pairFrictions;
};

}  // namespace tabletsim
