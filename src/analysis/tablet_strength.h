// analysis/tablet_strength.h — what a breaking test measures: the tablet's pieces (connected
// components), its thickness and diameter, Fell–Newton's tensile strength, the inertial number,
// and the bond strength across a plane (docs/model.md §12–§13).
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "core/vec.h"
#include "state/state.h"

namespace tabletsim {

/// Connected pieces of a particle set: a label per particle (storage order), pieces numbered by
/// falling mass (ties: the smallest id first), and each piece's share of the total mass.
struct Pieces {
    std::vector<int> label;            ///< piece of each particle, 0 = the heaviest [-]
    std::vector<double> massFraction;  ///< of each piece, falling [-]
};

/// Pieces held together by live bonds (`touching` false) or by live bonds and touching pairs
/// (`touching` true).
Pieces findPieces(const State& state, bool touching);

/// Thickness along a unit axis and diameter across it of the particles: the extent of the spheres
/// along the axis, and twice the largest distance of a sphere's far side from the axis through
/// their mass centre [m].
struct TabletShape {
    double thickness = 0.0;        ///< t [m]
    double diameter = 0.0;         ///< D [m]
    Vec3 centroid = Vec3::Zero();  ///< mass centre [m]
};
TabletShape measureTablet(const ParticleStore& particles, const Vec3& axis);

/// Tensile strength of a cylinder broken diametrally by force F [N]: σ_t = 2F/(π·D·t) [Pa]
/// (Fell & Newton 1970, docs/model.md Eq. 7).
inline double tensileStrength(double force, double diameter, double thickness) {
    return 2.0 * force / (kPi * diameter * thickness);
}

/// Inertial number I = γ̇·d·√(ρ/P) of a shear at rate γ̇ [1/s] of grains of diameter d [m] and
/// density ρ [kg/m³] under pressure P [Pa] (GDR MiDi 2004, Eq. 8): below ~1e-3 quasi-static.
inline double inertialNumber(double strainRate, double diameter, double density, double pressure) {
    return strainRate * diameter * std::sqrt(density / pressure);
}

/// Keys (pairKey) of the live bonds whose particles' centres lie on opposite sides of the plane
/// through `point` with normal `normal`, ascending.
std::vector<std::uint64_t> bondsAcrossPlane(const State& state, const Vec3& point,
                                            const Vec3& normal);

/// Σ F_BMax of the bonds across that plane [N]: the strength a crack along it has to overcome.
double bondStrengthAcrossPlane(const State& state, const Vec3& point, const Vec3& normal);

/// Share of `plane` (ascending bond keys) among the bonds of `log` [-]: how much of a plane's
/// bonds a crack has broken; a pair broken twice counts once.
double shareBroken(const std::vector<std::uint64_t>& plane, std::span<const BrokenBond> log);

}  // namespace tabletsim
