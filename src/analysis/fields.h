// analysis/fields.h — coarse-grained bond-strength and solid-fraction fields on a voxel grid, and
// their axisymmetric (r, h) maps (docs/model.md §8).
#pragma once

#include <string>
#include <vector>

#include "state/state.h"

namespace tabletsim {

/// A dense, axis-aligned voxel grid. Voxel (i, j, k) has its centre at origin + h·(i, j, k).
struct VoxelGrid {
    Vec3 origin = Vec3::Zero();  ///< centre of voxel (0, 0, 0) [m]
    double voxelSize = 0.0;      ///< h [m]
    int nx = 0, ny = 0, nz = 0;

    std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
    std::size_t index(int i, int j, int k) const {
        return (static_cast<std::size_t>(k) * ny + j) * nx + i;
    }
    Vec3 centre(int i, int j, int k) const { return origin + voxelSize * Vec3(i, j, k); }
    double voxelVolume() const { return voxelSize * voxelSize * voxelSize; }
};

/// Where the tablet is: inside a vertical die bore of radius R about (axisX, axisY), between the
/// lower punch (floorZ) and the top (the upper punch, or the bed's top while it is not down) [m].
struct TabletRegion {
    double axisX = 0.0, axisY = 0.0;  ///< [m]
    double radius = 0.0;              ///< [m]
    double floorZ = 0.0, topZ = 0.0;  ///< [m]
    bool contains(const Vec3& x) const {
        const double dx = x.x() - axisX, dy = x.y() - axisY;
        return dx * dx + dy * dy < radius * radius && x.z() > floorZ && x.z() < topZ;
    }
};

/// The fields of docs/model.md §8 on one grid, each value the field at the voxel centre.
struct BondFields {
    VoxelGrid grid;
    double kernelWidth = 0.0;                 ///< full width at half maximum of the Gaussian W [m]
    std::vector<double> bondStrengthDensity;  ///< Σ_b F_BMax,b·W(x − x_b) [N/m³]
    std::vector<double> bondDensity;          ///< Σ_b W(x − x_b) [1/m³]
    std::vector<double> meanBondStrength;     ///< their ratio where bond density is significant [N]
    std::vector<double> solidFraction;        ///< Σ_i V_i·W(x − x_i) [-]
    /// with a region: the share of each voxel inside it (exact along z, 8 × 8 points across), 0
    /// outside [-]
    std::vector<double> tabletMask;
};

/// How to coarse-grain: voxel size and kernel width; ≤ 0 means the default (a quarter and one
/// mean particle diameter).
struct FieldSettings {
    double voxelSize = 0.0;    ///< [m]
    double kernelWidth = 0.0;  ///< FWHM of the Gaussian; σ = FWHM / (2·√(2·ln 2)) [m]
};

/// Gaussian standard deviation of a kernel of the given full width at half maximum [m].
double kernelSigma(double fullWidthHalfMax);

/// Where bond_density counts as significant for mean_bond_strength: one bond per this many cubic
/// kernel sigmas. Below it mean_bond_strength is 0.
constexpr double kSignificantBondsPerSigma3 = 1e-3;

/// Coarse-grains the live bonds (at the midpoint of the two centres) and the spheres (their volume
/// at the centre) with a normalized Gaussian truncated at 4σ (docs/model.md §8).
/// Without a region the grid covers every particle plus the kernel's reach and V_i is the sphere's
/// volume, so each integral over the grid equals its sum (ΣF_BMax, bond count, sphere volume) up
/// to the truncated tail (< 0.2 %) and the sampling error.
/// With a region (the tablet in its die) the grid covers the region alone and nothing lies outside
/// it: each bond's kernel is weighted by each voxel's share inside the region and renormalized
/// (each bond integral equals its sum to rounding), and solid_fraction is the solid volume in a
/// voxel over its volume: the kernel's average over the region of the voxelized union of the
/// spheres (4 × 4 × 8 samples per voxel; an overlap counts once) times the voxel's share inside. It
/// lies in [0, 1] and integrates to the solid volume in the die up to the sampling.
BondFields coarseGrain(const State& state, const FieldSettings& settings,
                       const TabletRegion* region = nullptr);

/// Σ value·voxel volume over the grid: the integral of a field [field unit · m³].
double integrate(const VoxelGrid& grid, const std::vector<double>& values);

/// Trilinear interpolation of a field at x; 0 outside the grid.
double sampleField(const VoxelGrid& grid, const std::vector<double>& values, const Vec3& x);

/// The axisymmetric picture of a tablet: values at ring radii r_i = (i + ½)·Δ and heights
/// h_j = floor + (j + ½)·Δ above the lower punch.
struct RhMap {
    double spacing = 0.0;  ///< Δ [m]
    int nr = 0, nh = 0;
    /// Azimuthal averages of the fields (BondFields order and names) and the paper's average of
    /// the nearest bonds; each nr·nh values, index j·nr + i.
    std::vector<std::string> names;
    std::vector<std::vector<double>> values;
    double r(int i) const { return (i + 0.5) * spacing; }
    double h(int j) const { return (j + 0.5) * spacing; }
};

/// Bonds whose F_BMax the paper's nearest-bonds average takes at each (r, h) point [choice].
constexpr int kNearestBonds = 8;

/// Azimuthal averages of the fields around the vertical axis through (axisX, axisY), for r up to
/// dieRadius and h from floorZ to topZ, sampled on rings of ≥ 8 points spaced ≤ Δ; and the
/// paper's map: at each (r, h) the mean F_BMax of the kNearestBonds bonds nearest in the (r, h)
/// plane (0 where there are no bonds).
RhMap azimuthalMap(const BondFields& fields, const State& state, double axisX, double axisY,
                   double dieRadius, double floorZ, double topZ);

}  // namespace tabletsim
