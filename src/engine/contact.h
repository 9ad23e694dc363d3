// engine/contact.h — one contact at a time, the scalar path: a collision of two particles or of a
// particle and a wall (either unloading variant) and a bonded pair, from the laws of model/ and the
// geometry of contact_geometry.h. The vector kernels give these functions' bits; the tests call
// them as the reference.
#pragma once

#include "core/vec.h"
#include "engine/contact_geometry.h"
#include "model/bond_law.h"
#include "model/collision.h"
#include "model/model.h"
#include "state/contact_store.h"
#include "state/particle_store.h"
#include "state/walls.h"

namespace tabletsim {

/// Result of one body–body or body–wall contact, on the first body.
struct ContactResult {
    Vec3 force = Vec3::Zero();       ///< [N]
    Vec3 torqueAxis = Vec3::Zero();  ///< n × F_t; torque = R·(n × F_t) [N]
    double normalForce = 0.0;        ///< [N]; a bond's applied force, + repulsive
    double effectiveMass = 0.0;      ///< m_eff, for the time-step rule [kg]
    double stiffness = 0.0;          ///< k_eff, for the time-step rule (none when ≤ 0) [N/m]
    double loadingForce = 0.0;       ///< f(δ), for bond formation [N]
    bool bondBroke = false;
    bool bondReforms = false;  ///< Eq. 4: pressed past the limit, the bond re-forms
};

// Internal linkage: one copy per translation unit, as the laws in model/contact_law.h.
namespace {

/// tangentialLane on vectors: advances ξ [m] and returns the tangential force on the first body
/// [N]. n: unit normal; vt: tangential velocity of the first body relative to the second at the
/// contact point [m/s].
[[gnu::always_inline]] inline Vec3 tangentialForce(Vec3& xi, const Vec3& n, const Vec3& vt,
                                                   double dt, double kt, double mu,
                                                   double normalForce) {
    const TangentialForce t = tangentialLane(xi.x(), xi.y(), xi.z(), n.x(), n.y(), n.z(), vt.x(),
                                             vt.y(), vt.z(), dt, kt, mu, normalForce);
    xi = Vec3(t.xi0, t.xi1, t.xi2);
    return Vec3(t.fx, t.fy, t.fz);
}

/// Contact of body 1 with body 2 along unit normal n (from 1 towards 2) at overlap δ > 0: the
/// model's unloading variant of Eq. 1 and Cundall–Strack friction (collisionLane). vRel: velocity
/// of body 1 relative to body 2 at the contact point [m/s]. Updates the contact's history.
[[gnu::always_inline]] inline ContactResult contactForce(Unloading unloading, const ContactLaw& law,
                                                         double mu, double overlap, const Vec3& n,
                                                         const Vec3& vRel, double mEff, double dt,
                                                         ContactHistory& h) {
    const NormalForce normal = unloading == Unloading::kPaper
                                   ? paperNormalForce(law, overlap, vRel.dot(n))
                                   : plasticNormalForce(law, overlap, h.maxOverlap);
    const Collision c = collisionLane(normal, mu, n.x(), n.y(), n.z(), vRel.x(), vRel.y(), vRel.z(),
                                      h.tangential.x(), h.tangential.y(), h.tangential.z(), dt);
    h.tangential = Vec3(c.xi0, c.xi1, c.xi2);
    ContactResult out;
    out.force = Vec3(c.fx, c.fy, c.fz);
    out.torqueAxis = Vec3(c.ax, c.ay, c.az);
    out.normalForce = c.normal;
    out.effectiveMass = mEff;
    out.stiffness = c.stiffness;
    out.loadingForce = c.loadingForce;
    return out;
}

/// Particles i < j of a pair, not bonded, at centre distance 0 < |d| < S: their collision.
[[gnu::always_inline]] inline ContactResult pairContact(const Model& model, const ParticleStore& p,
                                                        int i, int j, const Vec3& d, double dist,
                                                        double dt, ContactHistory& h) {
    const Vec3 n = d / dist;
    const Lane3 v = pairContactVelocity(p.velocity.data(), p.angularVelocity.data(), i, j,
                                        p.radius[i], p.radius[j], n.x(), n.y(), n.z());
    const int mi = p.material[i], mj = p.material[j];
    return contactForce(model.unloading, model.pairLaw(mi, mj), model.pairFriction(mi, mj),
                        p.radius[i] + p.radius[j] - dist, n, Vec3(v.x, v.y, v.z),
                        effectiveMass(p.mass[i], p.mass[j]), dt, h);
}

/// Particles i < j bonded by `shape` at centre distance |d| > 0: the bond force of §4 instead of
/// the collision (bondedPairLane, with the paper variant's B' switch or plastic unloading's
/// damping), friction while r < S, the break test and Eq. 4's re-forming test. A broken bond
/// carries no force in this step and leaves ξ as it was.
[[gnu::always_inline]] inline ContactResult bondedPairForce(const Model& model,
                                                            const ParticleStore& p, int i, int j,
                                                            const BondShape& shape, const Vec3& d,
                                                            double dist, double dt,
                                                            ContactHistory& h) {
    const Vec3 n = d / dist;
    const Lane3 v = pairContactVelocity(p.velocity.data(), p.angularVelocity.data(), i, j,
                                        p.radius[i], p.radius[j], n.x(), n.y(), n.z());
    const int mi = p.material[i], mj = p.material[j];
    const double mEff = effectiveMass(p.mass[i], p.mass[j]);
    const BondedPair b =
        bondedPairLane(model.pairLaw(mi, mj), model.bond, model.unloading == Unloading::kPaper,
                       model.bond.repulsion == BondRepulsion::kPlastic, model.pairFriction(mi, mj),
                       p.radius[i] + p.radius[j], shape.formDistance, shape.relaxedDistance,
                       shape.breakForce, dist, n.x(), n.y(), n.z(), v.x, v.y, v.z, mEff,
                       h.tangential.x(), h.tangential.y(), h.tangential.z(), dt);
    h.tangential = Vec3(b.xi0, b.xi1, b.xi2);
    ContactResult out;
    out.force = Vec3(b.fx, b.fy, b.fz);
    out.torqueAxis = Vec3(b.ax, b.ay, b.az);
    out.normalForce = b.applied;
    out.effectiveMass = mEff;
    out.stiffness = b.stiffness;
    out.bondBroke = b.broke;
    out.bondReforms = b.reforms;
    return out;
}

/// Contact of particle i with wall w, or none (a disabled wall touches nothing and leaves the
/// history as it is; a particle apart from the wall has a fresh history). The normal points from
/// the particle to the wall; the wall is infinitely heavy.
[[gnu::always_inline]] inline ContactResult wallContact(const Model& model, const Wall& w,
                                                        const ParticleStore& p, int i, double dt,
                                                        ContactHistory& h) {
    if (!w.enabled) return {};
    const double r = p.radius[i];
    const WallOverlap g =
        wallOverlapLane(w.kind == Wall::Kind::kPlane, w.point.x(), w.point.y(), w.point.z(),
                        w.normal.x(), w.normal.y(), w.normal.z(), w.radius, w.zMin, w.zMax,
                        p.position(0, i), p.position(1, i), p.position(2, i), r);
    if (g.overlap <= 0.0) {
        h = ContactHistory{};
        return {};
    }
    const Lane3 v =
        wallContactVelocity(p.velocity.data(), p.angularVelocity.data(), i, r, w.velocity.x(),
                            w.velocity.y(), w.velocity.z(), g.nx, g.ny, g.nz);
    const int mp = p.material[i];
    return contactForce(model.unloading, model.pairLaw(w.material, mp),
                        model.pairFriction(w.material, mp), g.overlap, Vec3(g.nx, g.ny, g.nz),
                        Vec3(v.x, v.y, v.z), p.mass[i], dt, h);
}

}  // namespace
}  // namespace tabletsim
