// model/contact_law.cpp — Eq. 1's closed forms away from the force loop: f, f', W, δ_p, the
// zero-force δ_max after a break, mixed materials (docs/model.md §2).
#include "model/contact_law.h"

namespace tabletsim {

double ContactLaw::force(double overlap) const {
    return k * overlap + A * (std::exp(a * overlap) - 1.0);
}

double ContactLaw::stiffness(double overlap) const {
    return k + A * a * std::exp(a * overlap);
}

double ContactLaw::work(double overlap) const {
    return workGivenExp(*this, overlap, std::exp(a * overlap));
}

double ContactLaw::plasticResidual(double maxOverlap) const {
    if (maxOverlap <= 0.0) return 0.0;
    return maxOverlap - 2.0 * B * work(maxOverlap) / force(maxOverlap);
}

double maxOverlapForZeroForce(const ContactLaw& law, double overlap) {
    if (overlap <= 0.0) return 0.0;
    double lo = overlap, hi = overlap;
    while (law.plasticResidual(hi) < overlap) hi *= 2.0;
    for (int it = 0; it < 80 && hi - lo > 1e-15 * hi; ++it) {
        const double mid = 0.5 * (lo + hi);
        (law.plasticResidual(mid) < overlap ? lo : hi) = mid;
    }
    return hi;
}

ContactLaw mixLaws(const ContactLaw& p, const ContactLaw& q) {
    return {0.5 * (p.k + q.k), 0.5 * (p.a + q.a), 0.5 * (p.A + q.A), 0.5 * (p.B + q.B)};
}

}  // namespace tabletsim
