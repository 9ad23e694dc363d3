// analysis/fields.cpp — Gaussian coarse-graining of bonds and spheres onto a voxel grid, and the
// axisymmetric (r, h) maps (docs/model.md §8).
#include "analysis/fields.h"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <initializer_list>

namespace tabletsim {

namespace {

constexpr double kTruncation = 4.0;  ///< kernel support: ±4σ along each axis

/// Adds weight·W(x − centre) to every voxel within ±4σ of centre (separable Gaussian). With a
/// mask (each voxel's share of the region), the kernel is weighted by it and renormalized over
/// it, so the deposit integrates to weight; a centre whose kernel reaches no voxel inside
/// deposits nothing.
class KernelSplatter {
  public:
    KernelSplatter(const VoxelGrid& grid, double sigma, const std::vector<double>* mask = nullptr)
        : mGrid(grid),
          mSigma(sigma),
          mNorm(1.0 / (std::pow(2.0 * kPi, 1.5) * sigma * sigma * sigma)),
          mMask(mask) {}

    /// One quantity deposited at a centre: its weight and the field it goes into.
    struct Deposit {
        double weight;
        std::vector<double>* values;
    };

    /// Every deposit at one centre, the kernel's footprint and normalization found once.
    void add(const Vec3& centre, std::initializer_list<Deposit> deposits) {
        int lo[3], hi[3];
        const int n[3] = {mGrid.nx, mGrid.ny, mGrid.nz};
        for (int d = 0; d < 3; ++d) {
            const double u = (centre[d] - mGrid.origin[d]) / mGrid.voxelSize;
            const double reach = kTruncation * mSigma / mGrid.voxelSize;
            lo[d] = std::max(0, static_cast<int>(std::ceil(u - reach)));
            hi[d] = std::min(n[d] - 1, static_cast<int>(std::floor(u + reach)));
            mW[d].clear();
            for (int i = lo[d]; i <= hi[d]; ++i) {
                const double x = (i - u) * mGrid.voxelSize;
                mW[d].push_back(std::exp(-x * x / (2.0 * mSigma * mSigma)));
            }
        }
        double perWeight = mNorm;
        if (mMask) {
            double inside = 0.0;  // Σ W over the voxels inside, as a share of the whole kernel
            forEachVoxel(lo, hi, [&](std::size_t v, double w) { inside += (*mMask)[v] * w; });
            if (inside <= 0.0) return;
            perWeight = 1.0 / (inside * mGrid.voxelVolume());
        }
        for (const Deposit& d : deposits) {
            const double scale = d.weight * perWeight;
            std::vector<double>& values = *d.values;
            forEachVoxel(lo, hi, [&](std::size_t v, double w) {
                values[v] += mMask ? (*mMask)[v] * scale * w : scale * w;
            });
        }
    }

  private:
    /// f(voxel index, separable weight) over the box lo … hi.
    template <class F>
    void forEachVoxel(const int lo[3], const int hi[3], F f) const {
        for (int k = lo[2]; k <= hi[2]; ++k) {
            const double wz = mW[2][k - lo[2]];
            for (int j = lo[1]; j <= hi[1]; ++j) {
                const double wyz = wz * mW[1][j - lo[1]];
                const std::size_t row = mGrid.index(0, j, k);
                for (int i = lo[0]; i <= hi[0]; ++i) f(row + i, wyz * mW[0][i - lo[0]]);
            }
        }
    }

    const VoxelGrid& mGrid;
    double mSigma, mNorm;
    const std::vector<double>* mMask;
    std::vector<double> mW[3];
};

/// Sample points of a voxel, at the centres of its 4 × 4 × 8 sub-cells: never on a face of the
/// grid's voxels (the die's floor lies on one), finer along z, across which a thin tablet has few
/// voxels.
constexpr int kSamplesXY = 4, kSamplesZ = 8, kSamplesPerVoxel = kSamplesXY * kSamplesXY * kSamplesZ;

/// f(sample number, position) for every sample point of voxel (i, j, k).
template <class F>
void forEachSample(const VoxelGrid& g, int i, int j, int k, F f) {
    const double h = g.voxelSize;
    const Vec3 corner = g.centre(i, j, k) - Vec3::Constant(0.5 * h);
    for (int s = 0; s < kSamplesPerVoxel; ++s)
        f(s, corner + h * Vec3((s % kSamplesXY + 0.5) / kSamplesXY,
                               ((s / kSamplesXY) % kSamplesXY + 0.5) / kSamplesXY,
                               (s / (kSamplesXY * kSamplesXY) + 0.5) / kSamplesZ));
}

/// χ: the share of each voxel's sample points that lie inside the region and inside at least
/// one sphere, the voxelized union of the spheres (an overlap counts once) within the tablet.
std::vector<double> unionOfSpheres(const ParticleStore& p, const VoxelGrid& g,
                                   const TabletRegion& region) {
    using Bits = std::bitset<kSamplesPerVoxel>;
    std::vector<Bits> covered(g.size());
    const double h = g.voxelSize;
    const int n[3] = {g.nx, g.ny, g.nz};
    for (int q = 0; q < p.size(); ++q) {
        const Vec3 c = p.position.col(q);
        const double r = p.radius[q];
        int lo[3], hi[3];
        for (int d = 0; d < 3; ++d) {
            lo[d] = std::max(0, static_cast<int>(std::floor((c[d] - r - g.origin[d]) / h + 0.5)));
            hi[d] =
                std::min(n[d] - 1, static_cast<int>(std::ceil((c[d] + r - g.origin[d]) / h - 0.5)));
        }
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    Bits bits;
                    forEachSample(g, i, j, k, [&](int s, const Vec3& x) {
                        if ((x - c).squaredNorm() < r * r && region.contains(x)) bits.set(s);
                    });
                    covered[g.index(i, j, k)] |= bits;
                }
    }
    std::vector<double> chi(g.size(), 0.0);
    for (std::size_t v = 0; v < g.size(); ++v)
        chi[v] = static_cast<double>(covered[v].count()) / kSamplesPerVoxel;
    return chi;
}

/// The solid fraction of each voxel from χ and the voxels' shares inside the tablet m: the
/// Gaussian's average of the solid share over the tablet, Σ W·χ / Σ W·m (separable, truncated at
/// 4σ), times the voxel's own share m — within [0, m], as χ ≤ m. The average does not keep the
/// total (by ~2 % at a punch face, where the solid is sparser than inside), so the result is
/// scaled to Σ χ, the solid volume, and then held to m (a bound the scaling would break only for
/// a voxel within that scaling of being full; none did in the runs measured); 0 outside.
std::vector<double> smoothedSolidFraction(const VoxelGrid& g, const std::vector<double>& chi,
                                          const std::vector<double>& mask, double sigma) {
    const int reach = static_cast<int>(std::floor(kTruncation * sigma / g.voxelSize));
    std::vector<double> w(2 * reach + 1);
    for (int o = -reach; o <= reach; ++o) {
        const double x = o * g.voxelSize;
        w[o + reach] = std::exp(-x * x / (2.0 * sigma * sigma));
    }
    auto convolve = [&](std::vector<double> a) {
        const int n[3] = {g.nx, g.ny, g.nz};
        std::vector<double> b(g.size());
        for (int axis = 0; axis < 3; ++axis) {
            for (int k = 0; k < g.nz; ++k)
                for (int j = 0; j < g.ny; ++j)
                    for (int i = 0; i < g.nx; ++i) {
                        const int at[3] = {i, j, k};
                        double sum = 0.0;
                        for (int o = -reach; o <= reach; ++o) {
                            int c[3] = {i, j, k};
                            c[axis] = at[axis] + o;
                            if (c[axis] < 0 || c[axis] >= n[axis]) continue;
                            sum += w[o + reach] * a[g.index(c[0], c[1], c[2])];
                        }
                        b[g.index(i, j, k)] = sum;
                    }
            a.swap(b);
        }
        return a;
    };
    const std::vector<double> num = convolve(chi), den = convolve(mask);
    std::vector<double> out(g.size(), 0.0);
    double solid = 0.0, smoothed = 0.0;
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (mask[v] > 0.0 && den[v] > 0.0) out[v] = mask[v] * num[v] / den[v];
        solid += chi[v];
        smoothed += out[v];
    }
    const double scale = smoothed > 0.0 ? solid / smoothed : 0.0;
    for (std::size_t v = 0; v < g.size(); ++v) out[v] = std::min(mask[v], scale * out[v]);
    return out;
}

double meanDiameter(const ParticleStore& p) {
    double sum = 0.0;
    for (int i = 0; i < p.size(); ++i) sum += 2.0 * p.radius[i];
    return p.size() > 0 ? sum / p.size() : 0.0;
}

}  // namespace

double kernelSigma(double fullWidthHalfMax) {
    return fullWidthHalfMax / (2.0 * std::sqrt(2.0 * std::log(2.0)));
}

BondFields coarseGrain(const State& state, const FieldSettings& settings,
                       const TabletRegion* region) {
    const ParticleStore& p = state.particles;
    const double d = meanDiameter(p);
    BondFields f;
    f.kernelWidth = settings.kernelWidth > 0.0 ? settings.kernelWidth : d;
    const double h = settings.voxelSize > 0.0 ? settings.voxelSize : 0.25 * d;
    const double sigma = kernelSigma(f.kernelWidth);

    // Grid: every particle's extent plus the kernel's reach, on multiples of h from the world
    // origin (so grids of one run line up from frame to frame).
    Vec3 lo = Vec3::Constant(0.0), hi = Vec3::Constant(0.0);
    if (p.size() > 0) {
        lo = hi = p.position.col(0);
        for (int i = 0; i < p.size(); ++i) {
            lo = lo.cwiseMin(p.position.col(i) - Vec3::Constant(p.radius[i]));
            hi = hi.cwiseMax(p.position.col(i) + Vec3::Constant(p.radius[i]));
        }
    }
    double margin = kTruncation * sigma + h;
    if (region) {  // the region alone: nothing is deposited outside it
        lo = Vec3(region->axisX - region->radius, region->axisY - region->radius, region->floorZ);
        hi = Vec3(region->axisX + region->radius, region->axisY + region->radius, region->topZ);
        margin = 0.0;
    }
    VoxelGrid& g = f.grid;
    g.voxelSize = h;
    int n[3];
    for (int a = 0; a < 3; ++a) {
        const double first = std::floor((lo[a] - margin) / h);
        const double last = std::ceil((hi[a] + margin) / h);
        g.origin[a] = first * h;
        n[a] = static_cast<int>(last - first) + 1;
    }
    g.nx = n[0];
    g.ny = n[1];
    g.nz = n[2];

    f.bondStrengthDensity.assign(g.size(), 0.0);
    f.bondDensity.assign(g.size(), 0.0);
    f.meanBondStrength.assign(g.size(), 0.0);
    f.solidFraction.assign(g.size(), 0.0);
    if (region) {
        // Each voxel's share of the tablet: its z range's overlap with the region exactly, times
        // the share of 8 × 8 points of its cross-section inside the bore.
        f.tabletMask.assign(g.size(), 0.0);
        constexpr int kSide = 8;
        for (int k = 0; k < g.nz; ++k) {
            const double zc = g.centre(0, 0, k).z();
            const double zShare = std::clamp(
                (std::min(zc + 0.5 * h, region->topZ) - std::max(zc - 0.5 * h, region->floorZ)) / h,
                0.0, 1.0);
            if (zShare == 0.0) continue;
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    const Vec3 c = g.centre(i, j, k);
                    int inside = 0;
                    for (int s = 0; s < kSide * kSide; ++s) {
                        const double dx =
                            c.x() + h * ((s % kSide + 0.5) / kSide - 0.5) - region->axisX;
                        const double dy =
                            c.y() + h * ((s / kSide + 0.5) / kSide - 0.5) - region->axisY;
                        inside += dx * dx + dy * dy < region->radius * region->radius;
                    }
                    f.tabletMask[g.index(i, j, k)] = zShare * inside / (kSide * kSide);
                }
        }
    }
    KernelSplatter splat(g, sigma, region ? &f.tabletMask : nullptr);

    const std::vector<int> indexOfId = indexById(p);
    const BondStore& bonds = state.bonds;
    for (int b : bonds.byKey()) {
        const int ia = indexOfId[bonds.idA[b]], ib = indexOfId[bonds.idB[b]];
        const Vec3 mid = 0.5 * (p.position.col(ia) + p.position.col(ib));
        splat.add(mid, {{bonds.breakForce[b], &f.bondStrengthDensity}, {1.0, &f.bondDensity}});
    }
    if (region) {
        f.solidFraction =
            smoothedSolidFraction(g, unionOfSpheres(p, g, *region), f.tabletMask, sigma);
    } else {
        for (int i : indexOfId) {
            if (i < 0) continue;
            splat.add(p.position.col(i), {{sphereVolume(p.radius[i]), &f.solidFraction}});
        }
    }
    const double significant = kSignificantBondsPerSigma3 / (sigma * sigma * sigma);
    for (std::size_t v = 0; v < g.size(); ++v)
        if (f.bondDensity[v] > significant)
            f.meanBondStrength[v] = f.bondStrengthDensity[v] / f.bondDensity[v];
    return f;
}

double integrate(const VoxelGrid& grid, const std::vector<double>& values) {
    double sum = 0.0;
    for (double v : values) sum += v;
    return sum * grid.voxelVolume();
}

double sampleField(const VoxelGrid& g, const std::vector<double>& values, const Vec3& x) {
    const Vec3 u = (x - g.origin) / g.voxelSize;
    const int i0 = static_cast<int>(std::floor(u.x())), j0 = static_cast<int>(std::floor(u.y())),
              k0 = static_cast<int>(std::floor(u.z()));
    if (i0 < 0 || j0 < 0 || k0 < 0 || i0 + 1 >= g.nx || j0 + 1 >= g.ny || k0 + 1 >= g.nz)
        return 0.0;
    const double fx = u.x() - i0, fy = u.y() - j0, fz = u.z() - k0;
    double sum = 0.0;
    for (int dk = 0; dk < 2; ++dk)
        for (int dj = 0; dj < 2; ++dj)
            for (int di = 0; di < 2; ++di) {
                const double w = (di ? fx : 1.0 - fx) * (dj ? fy : 1.0 - fy) * (dk ? fz : 1.0 - fz);
                sum += w * values[g.index(i0 + di, j0 + dj, k0 + dk)];
            }
    return sum;
}

RhMap azimuthalMap(const BondFields& fields, const State& state, double axisX, double axisY,
                   double dieRadius, double floorZ, double topZ) {
    RhMap m;
    m.spacing = fields.grid.voxelSize;
    m.nr = std::max(1, static_cast<int>(std::ceil(dieRadius / m.spacing)));
    m.nh = std::max(1, static_cast<int>(std::ceil((topZ - floorZ) / m.spacing)));
    m.names = {"bond_strength_density", "bond_density", "mean_bond_strength", "solid_fraction",
               "nearest_bonds_strength"};
    const std::vector<double>* sources[4] = {&fields.bondStrengthDensity, &fields.bondDensity,
                                             &fields.meanBondStrength, &fields.solidFraction};
    m.values.assign(m.names.size(), std::vector<double>(static_cast<std::size_t>(m.nr) * m.nh));
    for (int j = 0; j < m.nh; ++j) {
        const double z = floorZ + m.h(j);
        for (int i = 0; i < m.nr; ++i) {
            const double r = m.r(i);
            const int rays = std::max(8, static_cast<int>(std::ceil(2.0 * kPi * r / m.spacing)));
            for (int s = 0; s < 4; ++s) {
                double sum = 0.0;
                for (int q = 0; q < rays; ++q) {
                    const double phi = 2.0 * kPi * (q + 0.5) / rays;
                    const Vec3 x(axisX + r * std::cos(phi), axisY + r * std::sin(phi), z);
                    sum += sampleField(fields.grid, *sources[s], x);
                }
                m.values[s][j * m.nr + i] = sum / rays;
            }
        }
    }

    // The paper's map: the mean F_BMax of the nearest bonds in the (r, h) plane.
    const ParticleStore& p = state.particles;
    const std::vector<int> indexOfId = indexById(p);
    struct RhBond {
        double r, h, strength;
    };
    std::vector<RhBond> bonds;
    for (int b : state.bonds.byKey()) {
        const Vec3 mid = 0.5 * (p.position.col(indexOfId[state.bonds.idA[b]]) +
                                p.position.col(indexOfId[state.bonds.idB[b]]));
        bonds.push_back({std::hypot(mid.x() - axisX, mid.y() - axisY), mid.z() - floorZ,
                         state.bonds.breakForce[b]});
    }
    std::vector<double>& nearest = m.values[4];
    const int k = std::min<int>(kNearestBonds, static_cast<int>(bonds.size()));
    std::vector<std::pair<double, int>> byDistance(bonds.size());
    for (int j = 0; j < m.nh && k > 0; ++j)
        for (int i = 0; i < m.nr; ++i) {
            for (std::size_t b = 0; b < bonds.size(); ++b) {
                const double dr = bonds[b].r - m.r(i), dh = bonds[b].h - m.h(j);
                byDistance[b] = {dr * dr + dh * dh, static_cast<int>(b)};
            }
            std::nth_element(byDistance.begin(), byDistance.begin() + (k - 1), byDistance.end());
            double sum = 0.0;
            for (int q = 0; q < k; ++q) sum += bonds[byDistance[q].second].strength;
            nearest[j * m.nr + i] = sum / k;
        }
    return m;
}

}  // namespace tabletsim
