// engine/resolve_model.cpp — the pair-law tables and the automatic Δt_max, C_c and skin.
#include "engine/resolve_model.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tabletsim {

Model resolveModel(Model model, const ParticleStore& particles, const std::vector<Wall>& walls) {
    const size_t nm = model.materials.size();
    model.pairLaws.resize(nm * nm);
    model.pairFrictions.resize(nm * nm);
    for (size_t p = 0; p < nm; ++p)
        for (size_t q = 0; q < nm; ++q) {
            const Material& a = model.materials[p];
            const Material& b = model.materials[q];
            model.pairLaws[p * nm + q] = p == q ? a.law : mixLaws(a.law, b.law);
            model.pairFrictions[p * nm + q] = 0.5 * (a.friction + b.friction);
        }
    if (model.timeStep.stiffnessFactor <= 0.0)
        model.timeStep.stiffnessFactor = defaultStiffnessFactor(model.unloading);
    double rMax = 0.0;
    for (double r : particles.radius) rMax = std::max(rMax, r);
    if (model.skin <= 0.0) model.skin = 0.2 * rMax;
    if (model.timeStep.maxStep > 0.0 || particles.size() == 0) return model;
    // Stiffness at first touch: f'(0) = k + A·a, or the plastic unloading slope f'(0)/B.
    auto firstTouchStiffness = [&](const ContactLaw& law) {
        const double s0 = law.k + law.A * law.a;
        return model.unloading == Unloading::kPlastic && law.B > 0.0 ? s0 / law.B : s0;
    };
    double limit = std::numeric_limits<double>::infinity();
    const int nMat = static_cast<int>(nm);
    // The lightest particle of each material bounds its pairs and wall contacts.
    std::vector<double> lightest(nMat, std::numeric_limits<double>::infinity());
    for (int i = 0; i < particles.size(); ++i)
        lightest[particles.material[i]] =
            std::min(lightest[particles.material[i]], particles.mass[i]);
    for (int p = 0; p < nMat; ++p) {
        if (!std::isfinite(lightest[p])) continue;
        for (int q = 0; q < nMat; ++q) {
            if (!std::isfinite(lightest[q])) continue;
            const double m = effectiveMass(lightest[p], lightest[q]);
            limit = std::min(limit, contactStepLimit(model.timeStep.stiffnessFactor, m,
                                                     firstTouchStiffness(model.pairLaw(p, q))));
        }
        for (const Wall& w : walls)
            limit = std::min(limit,
                             contactStepLimit(model.timeStep.stiffnessFactor, lightest[p],
                                              firstTouchStiffness(model.pairLaw(w.material, p))));
    }
    model.timeStep.maxStep = limit;
    return model;
}

}  // namespace tabletsim
