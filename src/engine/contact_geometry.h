// engine/contact_geometry.h — where two spheres, or a sphere and a wall, touch: overlap, normal and
// the relative velocity at the contact point, in one branch-free form that the scalar contacts
// (engine/contact.h) and the vector kernels (engine/kernels/) evaluate.
#pragma once

#include <cmath>

namespace tabletsim {

/// A 3-vector as lanes compute it.
struct Lane3 {
    double x, y, z;
};

/// A particle's contact with a wall: overlap δ [m] (≤ 0: apart) and the unit normal from the
/// particle towards the wall.
struct WallOverlap {
    double overlap;
    double nx, ny, nz;
};

/// Fraction of a die's clearance R_die − R within which a particle counts as clearly inside, with
/// no square root taken: a margin far above rounding.
inline constexpr double kClearlyInside = 1.0 - 1e-9;

// Internal linkage: one copy per translation unit, as the laws in model/contact_law.h.
namespace {

/// Velocity of particle i relative to particle j at their contact point, for the unit normal n
/// from i towards j: v_i − v_j + (R_i·ω_i + R_j·ω_j) × n [m/s]. v and w hold 3 doubles per
/// particle (velocities [m/s] and spins [1/s]).
[[gnu::always_inline]] inline Lane3 pairContactVelocity(const double* v, const double* w, int i,
                                                        int j, double ri, double rj, double nx,
                                                        double ny, double nz) {
    const double sx = ri * w[3 * i] + rj * w[3 * j], sy = ri * w[3 * i + 1] + rj * w[3 * j + 1],
                 sz = ri * w[3 * i + 2] + rj * w[3 * j + 2];
    return {(v[3 * i] - v[3 * j]) + (sy * nz - sz * ny),
            (v[3 * i + 1] - v[3 * j + 1]) + (sz * nx - sx * nz),
            (v[3 * i + 2] - v[3 * j + 2]) + (sx * ny - sy * nx)};
}

/// Velocity of particle i (radius r) relative to a wall moving at (wvx, wvy, wvz) at their contact
/// point, for the unit normal n from the particle towards the wall: v − v_wall + R·(ω × n) [m/s].
[[gnu::always_inline]] inline Lane3 wallContactVelocity(const double* v, const double* w, int i,
                                                        double r, double wvx, double wvy,
                                                        double wvz, double nx, double ny,
                                                        double nz) {
    const double w0 = w[3 * i], w1 = w[3 * i + 1], w2 = w[3 * i + 2];
    return {(v[3 * i] - wvx) + r * (w1 * nz - w2 * ny),
            (v[3 * i + 1] - wvy) + r * (w2 * nx - w0 * nz),
            (v[3 * i + 2] - wvz) + r * (w0 * ny - w1 * nx)};
}

/// Overlap of a sphere of radius r at (x0, x1, x2) with a wall: a plane through p with unit normal
/// n towards the particles (δ = R − (x − p)·n, normal −n), or a die cylinder of radius R_die about
/// the vertical axis through p between zMin and zMax, touched from inside (δ = R − (R_die − ρ),
/// normal radial/ρ; a particle beyond the ends, outside the bore, or clearly inside, is apart with
/// δ = −1). Both are
/// computed and one selected.
[[gnu::always_inline]] inline WallOverlap wallOverlapLane(bool plane, double px, double py,
                                                          double pz, double nx, double ny,
                                                          double nz, double dieRadius, double zMin,
                                                          double zMax, double x0, double x1,
                                                          double x2, double r) {
    const double rx = x0 - px, ry = x1 - py, rz = x2 - pz;
    const double planeOverlap = r - ((rx * nx + ry * ny) + rz * nz);
    const double rho2 = (rx * rx + ry * ry) + 0.0 * 0.0;
    const double inside = (dieRadius - r) * kClearlyInside;
    // A centre outside the bore (beyond its end, the tablet spread over the die table) is not in
    // the die: the bore touches only what is inside it.
    const bool clear = (x2 < zMin) | (x2 > zMax) | ((inside > 0.0) & (rho2 < inside * inside)) |
                       (rho2 >= dieRadius * dieRadius);
    const double rho = std::sqrt(rho2);
    const double cylinderOverlap = clear ? -1.0 : r - (dieRadius - rho);
    const bool central = rho > 0.0;
    return {plane ? planeOverlap : cylinderOverlap, plane ? -nx : (central ? rx / rho : 1.0),
            plane ? -ny : (central ? ry / rho : 0.0), plane ? -nz : (central ? 0.0 / rho : 0.0)};
}

}  // namespace
}  // namespace tabletsim
