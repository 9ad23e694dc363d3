// engine/contact_network.cpp — every contact's force at an instant, from the scalar contacts.
#include "engine/contact_network.h"

#include <algorithm>
#include <tuple>

#include "engine/contact.h"

namespace tabletsim {

namespace {

/// The result of a contact split into its normal and tangential parts, as applied (the normal
/// part includes any damping).
void splitForce(const Vec3& force, const Vec3& n, ContactForce& c) {
    c.force = force;
    c.normal = n;
    const double along = force.dot(n);
    c.normalForce = -along;
    c.tangentialForce = force - along * n;
}

}  // namespace

ContactNetwork contactNetwork(const Model& model, const State& state) {
    const ParticleStore& p = state.particles;
    const PairList& pl = state.pairs;
    const BondStore& bonds = state.bonds;
    ContactNetwork net;
    for (int c = 0; c < pl.size(); ++c) {
        const int i = pl.first[c], j = pl.second[c];
        const Vec3 d = p.position.col(j) - p.position.col(i);
        const double dist = d.norm();
        if (dist <= 0.0) continue;
        const int b = pl.bond[c];
        const bool bonded = b >= 0 && bonds.alive[b];
        const double overlap = p.radius[i] + p.radius[j] - dist;
        if (!bonded && overlap <= 0.0) continue;
        ContactHistory h = pl.history[c];  // a copy: the frame reads the spring, never moves it
        const ContactResult r =
            bonded ? bondedPairForce(model, p, i, j, bonds.shape(b), d, dist, 0.0, h)
                   : pairContact(model, p, i, j, d, dist, 0.0, h);
        ContactForce f;
        f.idA = p.id[i];
        f.idB = p.id[j];
        f.bonded = bonded;
        f.overlap = overlap;
        const Vec3 n = d / dist;
        f.point = p.position.col(i) + (p.radius[i] - 0.5 * overlap) * n;
        splitForce(r.force, n, f);
        net.contacts.push_back(f);
    }
    const auto pairsEnd = static_cast<std::ptrdiff_t>(net.contacts.size());
    const WallContactList& wl = state.wallContacts;
    for (int i = 0; i < p.size(); ++i)
        for (int k = wl.start[i]; k < wl.start[i + 1]; ++k) {
            const Wall& w = state.walls[wl.wall[k]];
            if (!w.enabled) continue;
            const WallOverlap g =
                wallOverlapLane(w.kind == Wall::Kind::kPlane, w.point.x(), w.point.y(), w.point.z(),
                                w.normal.x(), w.normal.y(), w.normal.z(), w.radius, w.zMin, w.zMax,
                                p.position(0, i), p.position(1, i), p.position(2, i), p.radius[i]);
            if (g.overlap <= 0.0) continue;
            ContactHistory h = wl.history[k];
            const ContactResult r = wallContact(model, w, p, i, 0.0, h);
            ContactForce f;
            f.idA = p.id[i];
            f.wall = wl.wall[k];
            f.overlap = g.overlap;
            const Vec3 n(g.nx, g.ny, g.nz);
            f.point = p.position.col(i) + (p.radius[i] - g.overlap) * n;
            splitForce(r.force, n, f);
            net.contacts.push_back(f);
        }
    auto& all = net.contacts;
    std::sort(all.begin(), all.begin() + pairsEnd,
              [](const ContactForce& x, const ContactForce& y) {
                  return std::tie(x.idA, x.idB) < std::tie(y.idA, y.idB);
              });
    std::sort(all.begin() + pairsEnd, all.end(), [](const ContactForce& x, const ContactForce& y) {
        return std::tie(x.idA, x.wall) < std::tie(y.idA, y.wall);
    });
    return net;
}

}  // namespace tabletsim
