// analysis/punch_pressure.h — how the force on a punch face is distributed: its mean pressure in
// rings about the axis, and a map of the contact patches' pressure over the face (docs/model.md
// §14).
#pragma once

#include <vector>

#include "state/contact_network.h"

namespace tabletsim {

/// The pressure on one flat punch face of radius R about the die axis (x = y = 0).
struct PunchPressure {
    double faceRadius = 0.0;       ///< R [m]
    double force = 0.0;            ///< Σ normal force of the face's contacts [N]
    std::vector<double> ringEdge;  ///< rings' radii r_0 = 0 < … < r_n = R [m]
    /// per ring, Σ normal force of the contacts whose point lies in it / the ring's area [Pa]
    std::vector<double> ringPressure;
    int pixels = 0;           ///< the map is pixels × pixels over [−R, R]²
    double pixelSize = 0.0;   ///< [m]
    std::vector<double> map;  ///< by row (y) then column (x) [Pa]
};

/// The pressure on wall `wall` (a punch plane) from the network's contacts with it: `rings` rings
/// of equal width; a map of `pixels`² pixels in which each contact's normal force is spread
/// evenly over its contact circle, of radius a = √(δ·(2R_p − δ)) for a pellet of radius R_p at
/// overlap δ (sampled at 4 × 4 points per pixel, the shares normalized so that the map integrates
/// to the face's force). radiusById: every particle's radius, indexed by id [m].
PunchPressure punchPressure(const ContactNetwork& network, int wall, double faceRadius,
                            const std::vector<double>& radiusById, int rings, int pixels);

}  // namespace tabletsim
