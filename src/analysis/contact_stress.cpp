// analysis/contact_stress.cpp — per-particle contact force sums and Love–Weber stresses.
#include "analysis/contact_stress.h"

#include <cmath>

namespace tabletsim {

ParticleStress particleStress(const ParticleStore& p, const ContactNetwork& network) {
    const int n = p.size();
    ParticleStress out;
    out.forceSum.assign(n, 0.0);
    out.stress.assign(n, Matrix3::Zero());
    const std::vector<int> indexOfId = indexById(p);
    auto add = [&](int i, const Vec3& force, const Vec3& point) {
        out.forceSum[i] += force.norm();
        out.stress[i] += force * (point - p.position.col(i)).transpose();  // docs/model.md Eq. 9
    };
    for (const ContactForce& c : network.contacts) {
        add(indexOfId[c.idA], c.force, c.point);
        if (c.idB >= 0) add(indexOfId[c.idB], -c.force, c.point);
    }
    for (int i = 0; i < n; ++i) out.stress[i] /= sphereVolume(p.radius[i]);
    return out;
}

double pressure(const Matrix3& stress) {
    return -stress.trace() / 3.0;
}

double vonMises(const Matrix3& stress) {
    const Matrix3 sym = 0.5 * (stress + stress.transpose());
    const Matrix3 dev = sym - (sym.trace() / 3.0) * Matrix3::Identity();
    return std::sqrt(1.5 * dev.cwiseProduct(dev).sum());
}

}  // namespace tabletsim
