// analysis/bed_metrics.h — fill height, packing fractions and coordination of a bed in the die.
#pragma once

#include <vector>

#include "state/state.h"

namespace tabletsim {

/// Bed geometry measures (definitions in docs/model.md §5).
struct BedMetrics {
    double fillHeight = 0.0;       ///< top of the highest particle above the lower punch [m]
    double packingFraction = 0.0;  ///< sphere volume / (die area × fill height) [-]
    double corePackingFraction =
        0.0;  ///< solid fraction of the core (≥ 2 d from wall, punch, top) [-]
    double meanCoordination = 0.0;      ///< particle–particle contacts per particle [-]
    double meanWallCoordination = 0.0;  ///< wall contacts per particle [-]
    double sphereVolume = 0.0;          ///< Σ 4/3·π·R³ [m³]
    double solidHeight = 0.0;           ///< sphere volume / die area: the height at 100 % [m]
};

/// Measures the bed above a lower punch at z = floorZ in a die of radius dieRadius centred on the
/// z axis; coordination: the particle–particle contacts of each particle. The core fraction
/// samples a grid of `samplesPerDiameter` points per mean diameter.
BedMetrics measureBed(const State& state, const std::vector<int>& coordination, double floorZ,
                      double dieRadius, int samplesPerDiameter = 12);

/// Solid fraction (union of spheres) inside the cylinder r < radius, zLo < z < zHi, by sampling
/// a regular grid of spacing h [m].
double solidFraction(const ParticleStore& particles, double radius, double zLo, double zHi,
                     double h);

}  // namespace tabletsim
