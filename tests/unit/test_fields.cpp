// tests/unit/test_fields.cpp — coarse-grained fields: conservation, the kernel's closed form, and
// the (r, h) maps.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/fields.h"
#include "core/rng.h"

using namespace tabletsim;

namespace {

/// A random bed of `n` spheres in a cylinder of radius 2 mm, 3 mm high, with `bonds` random bonds
/// between nearby pairs and strengths uniform in [0.5, 1.5] mN.
State randomBed(int n, int bonds, std::uint64_t seed) {
    State s;
    Rng rng(seed);
    for (int i = 0; i < n; ++i) {
        const double r = 2e-3 * std::sqrt(rng.uniform01()), phi = 2.0 * kPi * rng.uniform01();
        s.particles.add(i, Vec3(r * std::cos(phi), r * std::sin(phi), 3e-3 * rng.uniform01()),
                        0.35e-3 + 0.15e-3 * rng.uniform01(), 1530.0, 0);
    }
    for (int b = 0; b < bonds; ++b) {
        const auto a = static_cast<ParticleId>(rng.uniform01() * n) % n;
        const auto c = static_cast<ParticleId>((a + 1 + static_cast<int>(rng.uniform01() * 5)) % n);
        s.bonds.add(a, c, BondShape{0.8e-3, 0.79e-3, 1e-9, 0.5e-3 + 1e-3 * rng.uniform01()}, 0.0);
    }
    return s;
}

double totalSphereVolume(const State& s) {
    double v = 0.0;
    for (double r : s.particles.radius) v += sphereVolume(r);
    return v;
}

}  // namespace

TEST(Fields, KernelSigmaIsTheFullWidthAtHalfMaximumOverTwoPointThreeFive) {
    // exp(−(FWHM/2)²/(2σ²)) = ½ by definition of the full width at half maximum.
    const double sigma = kernelSigma(1e-3);
    EXPECT_NEAR(std::exp(-0.25e-6 / (2.0 * sigma * sigma)), 0.5, 1e-12);
}

TEST(Fields, IntegralsEqualTheSumsTheyCoarseGrain) {
    const State s = randomBed(300, 400, 7);
    const BondFields f = coarseGrain(s, {});
    // Tolerance 1 % (issue 4); the truncated tail at 4σ is 2e-4 and the sampling error far less.
    EXPECT_NEAR(integrate(f.grid, f.bondStrengthDensity) / s.bonds.totalBreakForce(), 1.0, 1e-2);
    EXPECT_NEAR(integrate(f.grid, f.bondDensity) / s.bonds.size(), 1.0, 1e-2);
    EXPECT_NEAR(integrate(f.grid, f.solidFraction) / totalSphereVolume(s), 1.0, 1e-2);
    // And tighter, to catch a lost factor that happens to sit inside 1 %: the 4σ cube tail.
    EXPECT_NEAR(integrate(f.grid, f.bondStrengthDensity) / s.bonds.totalBreakForce(), 1.0, 5e-4);
}

TEST(Fields, InATabletRegionNothingLiesOutsideAndTheSumsAreKept) {
    // The random bed's spheres reach up to 0.5 mm past its 2 mm × 3 mm cylinder; the region is
    // the cylinder of radius 2.5 mm from z = −0.5 to 3.5 mm, which holds them all.
    const State s = randomBed(300, 400, 7);
    const TabletRegion region{0.0, 0.0, 2.5e-3, -0.5e-3, 3.5e-3};
    const BondFields f = coarseGrain(s, {}, &region);
    const VoxelGrid& g = f.grid;
    // The grid spans the region and no more (its centres within a voxel of it on each side).
    EXPECT_LE((g.nx - 1) * g.voxelSize, 5e-3 + 2 * g.voxelSize);
    EXPECT_LE((g.nz - 1) * g.voxelSize, 4e-3 + 2 * g.voxelSize);
    int outside = 0;
    for (std::size_t v = 0; v < g.size(); ++v) {
        EXPECT_GE(f.tabletMask[v], 0.0);
        EXPECT_LE(f.tabletMask[v], 1.0);
        EXPECT_LE(f.solidFraction[v], f.tabletMask[v]);  // never more solid than tablet
        if (f.tabletMask[v] > 0.0) continue;
        ++outside;
        EXPECT_EQ(f.bondStrengthDensity[v], 0.0);
        EXPECT_EQ(f.bondDensity[v], 0.0);
        EXPECT_EQ(f.meanBondStrength[v], 0.0);
        EXPECT_EQ(f.solidFraction[v], 0.0);
    }
    EXPECT_GT(outside, 0);  // the box's corners
    // The mask's volume is the cylinder's, to the sampling of its edge (4 × 4 × 8 per voxel).
    EXPECT_NEAR(integrate(g, f.tabletMask) / (kPi * 2.5e-3 * 2.5e-3 * 4e-3), 1.0, 2e-3);
    // Each kernel renormalized inside: the bond integrals are the sums, to rounding.
    EXPECT_NEAR(integrate(g, f.bondStrengthDensity) / s.bonds.totalBreakForce(), 1.0, 1e-12);
    EXPECT_NEAR(integrate(g, f.bondDensity) / s.bonds.size(), 1.0, 1e-12);
    // The solid of a bed whose spheres do not overlap is their volume, to the sampling (each
    // sphere's surface crosses ~100 voxels of 128 samples).
    State apart;
    const ParticleStore& p = s.particles;
    for (int i = 0; i < p.size(); ++i) {
        bool clear = true;
        for (int j = 0; j < apart.particles.size(); ++j)
            clear &= (p.position.col(i) - apart.particles.position.col(j)).norm() >=
                     p.radius[i] + apart.particles.radius[j];
        if (clear) apart.particles.add(p.id[i], p.position.col(i), p.radius[i], 1530.0, 0);
    }
    ASSERT_GT(apart.particles.size(), 20);
    const BondFields a = coarseGrain(apart, {}, &region);
    EXPECT_NEAR(integrate(a.grid, a.solidFraction) / totalSphereVolume(apart), 1.0, 5e-3);
    // Two spheres overlapping by half their radius count their lens once: 2V − lens.
    State pair;
    const double r = 0.5e-3, d = 0.75e-3;
    pair.particles.add(0, Vec3(-d / 2, 0, 1e-3), r, 1530.0, 0);
    pair.particles.add(1, Vec3(d / 2, 0, 1e-3), r, 1530.0, 0);
    const double x = 2 * r - d, lens = kPi * x * x * (d * d + 4 * d * r) / (12.0 * d);
    const BondFields u = coarseGrain(pair, {}, &region);
    EXPECT_NEAR(integrate(u.grid, u.solidFraction) / (2 * sphereVolume(r) - lens), 1.0, 5e-3);
}

TEST(Fields, DefaultsAreAQuarterAndOneMeanDiameter) {
    const State s = randomBed(100, 10, 3);
    double d = 0.0;
    for (double r : s.particles.radius) d += 2.0 * r / s.particles.size();
    const BondFields f = coarseGrain(s, {});
    EXPECT_NEAR(f.grid.voxelSize, 0.25 * d, 1e-12 * d);  // summation order differs: round-off
    EXPECT_NEAR(f.kernelWidth, d, 1e-12 * d);
    const BondFields g = coarseGrain(s, {0.1e-3, 0.5e-3});
    EXPECT_DOUBLE_EQ(g.grid.voxelSize, 0.1e-3);
    EXPECT_DOUBLE_EQ(g.kernelWidth, 0.5e-3);
}

TEST(Fields, OneBondIsTheNormalizedGaussian) {
    State s;
    s.particles.add(0, Vec3(-0.4e-3, 0.0, 1e-3), 0.4e-3, 1530.0, 0);
    s.particles.add(1, Vec3(0.4e-3, 0.0, 1e-3), 0.4e-3, 1530.0, 0);
    const double strength = 2e-3;
    s.bonds.add(0, 1, BondShape{0.8e-3, 0.79e-3, 1e-9, strength}, 0.0);
    const double fwhm = 0.8e-3, sigma = kernelSigma(fwhm);
    const BondFields f = coarseGrain(s, {sigma / 4.0, fwhm});
    const double norm = 1.0 / (std::pow(2.0 * kPi, 1.5) * sigma * sigma * sigma);
    for (double dx : {0.0, 0.5 * sigma, sigma, 2.0 * sigma}) {
        const Vec3 x(dx, 0.3 * sigma, 1e-3);
        const double expected =
            strength * norm * std::exp(-(dx * dx + 0.09 * sigma * sigma) / (2.0 * sigma * sigma));
        // Trilinear interpolation between voxel centres σ/4 apart: error ≤ h²/8·|f''| ≈ 1 %.
        EXPECT_NEAR(sampleField(f.grid, f.bondStrengthDensity, x) / expected, 1.0, 1e-2) << dx;
    }
    // Mean bond strength is F_BMax wherever the bond density is significant.
    EXPECT_NEAR(sampleField(f.grid, f.meanBondStrength, Vec3(0, 0, 1e-3)), strength, 1e-9);
}

TEST(Fields, RhMapOfABondOnTheAxisIsItsRadialProfile) {
    State s;
    s.particles.add(0, Vec3(0.0, 0.0, 0.6e-3), 0.4e-3, 1530.0, 0);
    s.particles.add(1, Vec3(0.0, 0.0, 1.4e-3), 0.4e-3, 1530.0, 0);
    s.bonds.add(0, 1, BondShape{0.8e-3, 0.79e-3, 1e-9, 1e-3}, 0.0);
    const double fwhm = 0.8e-3, sigma = kernelSigma(fwhm);
    const BondFields f = coarseGrain(s, {sigma / 4.0, fwhm});
    const RhMap m = azimuthalMap(f, s, 0.0, 0.0, 1.5e-3, 0.0, 2.0e-3);
    ASSERT_EQ(m.names[0], "bond_strength_density");
    const double norm = 1e-3 / (std::pow(2.0 * kPi, 1.5) * sigma * sigma * sigma);
    for (int j = 0; j < m.nh; j += 3)
        for (int i = 0; i < m.nr; i += 3) {
            const double dz = m.h(j) - 1.0e-3, r = m.r(i);
            const double expected = norm * std::exp(-(r * r + dz * dz) / (2.0 * sigma * sigma));
            if (expected < 0.05 * norm) continue;
            // Trilinear interpolation error ≤ h²/8 · Σ_axes |∂²f/∂x²| / f; for the Gaussian
            // |∂²f/∂x²|/f = |x² − σ²|/σ⁴, and on a ring |x² − σ²| + |y² − σ²| ≤ r² + 2σ².
            const double h = f.grid.voxelSize, s2 = sigma * sigma;
            const double bound =
                h * h / 8.0 * ((r * r + 2.0 * s2) + std::abs(dz * dz - s2)) / (s2 * s2);
            EXPECT_NEAR(m.values[0][j * m.nr + i] / expected, 1.0, bound) << r << " " << m.h(j);
        }
    // The paper's nearest-bonds map: with one bond, its strength everywhere.
    for (double v : m.values[4]) EXPECT_DOUBLE_EQ(v, 1e-3);
}

TEST(Fields, NearestBondsMapAveragesTheClosestEight) {
    // Bonds at heights 0.1, 0.2, … mm on the axis with strength = height: the 8 nearest to a point
    // at the bottom are the lowest eight, mean 0.45 (in mm units).
    State s;
    for (int b = 0; b < 20; ++b) {
        s.particles.add(2 * b, Vec3(-1e-5, 0.0, 1e-4 * (b + 1)), 1e-5, 1530.0, 0);
        s.particles.add(2 * b + 1, Vec3(1e-5, 0.0, 1e-4 * (b + 1)), 1e-5, 1530.0, 0);
        s.bonds.add(2 * b, 2 * b + 1, BondShape{2e-5, 2e-5, 1e-12, 1e-4 * (b + 1)}, 0.0);
    }
    const BondFields f = coarseGrain(s, {5e-5, 2e-4});
    const RhMap m = azimuthalMap(f, s, 0.0, 0.0, 1e-4, 0.0, 2.1e-3);
    // Row j = 0 sits at h = 25 µm: nearest are bonds 1…8 (0.1 … 0.8 mm).
    EXPECT_NEAR(m.values[4][0], 0.45e-3, 1e-12);
    // A row in the middle (h ≈ 1.025 mm): bonds 7…14 are the eight nearest (0.7 … 1.4 mm).
    const int j = static_cast<int>(1.0e-3 / m.spacing);
    EXPECT_NEAR(m.h(j), 1.025e-3, 1e-12);
    EXPECT_NEAR(m.values[4][j * m.nr], 1.05e-3, 1e-12);
}
