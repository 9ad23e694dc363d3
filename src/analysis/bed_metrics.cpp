// analysis/bed_metrics.cpp — fill height, packing fractions and coordination of a bed in the die.
#include "analysis/bed_metrics.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace tabletsim {

double solidFraction(const ParticleStore& p, double radius, double zLo, double zHi, double h) {
    if (zHi <= zLo || radius <= 0.0 || h <= 0.0) return 0.0;
    // Hash the spheres into cells of edge >= the largest diameter.
    double rMax = 0.0;
    for (double r : p.radius) rMax = std::max(rMax, r);
    const double cell = 2.0 * rMax;
    auto key = [](long ix, long iy, long iz) {
        return (static_cast<std::uint64_t>(ix + 100000) << 40) ^
               (static_cast<std::uint64_t>(iy + 100000) << 20) ^
               static_cast<std::uint64_t>(iz + 100000);
    };
    std::unordered_map<std::uint64_t, std::vector<int>> cells;
    for (int i = 0; i < p.size(); ++i) {
        const Vec3 x = p.position.col(i);
        cells[key(std::lround(std::floor(x.x() / cell)), std::lround(std::floor(x.y() / cell)),
                  std::lround(std::floor(x.z() / cell)))]
            .push_back(i);
    }
    long inside = 0, total = 0;
    const int n = static_cast<int>(std::ceil(2.0 * radius / h));
    const int nz = static_cast<int>(std::ceil((zHi - zLo) / h));
    for (int iz = 0; iz < nz; ++iz) {
        const double z = zLo + (iz + 0.5) * (zHi - zLo) / nz;
        for (int iy = 0; iy < n; ++iy) {
            const double y = -radius + (iy + 0.5) * 2.0 * radius / n;
            for (int ix = 0; ix < n; ++ix) {
                const double x = -radius + (ix + 0.5) * 2.0 * radius / n;
                if (x * x + y * y >= radius * radius) continue;
                ++total;
                const long cx = std::lround(std::floor(x / cell)),
                           cy = std::lround(std::floor(y / cell)),
                           cz = std::lround(std::floor(z / cell));
                bool hit = false;
                for (long dz = -1; dz <= 1 && !hit; ++dz)
                    for (long dy = -1; dy <= 1 && !hit; ++dy)
                        for (long dx = -1; dx <= 1 && !hit; ++dx) {
                            auto it = cells.find(key(cx + dx, cy + dy, cz + dz));
                            if (it == cells.end()) continue;
                            for (int i : it->second) {
                                const double r = p.radius[i];
                                if ((p.position.col(i) - Vec3(x, y, z)).squaredNorm() < r * r) {
                                    hit = true;
                                    break;
                                }
                            }
                        }
                inside += hit ? 1 : 0;
            }
        }
    }
    return total > 0 ? static_cast<double>(inside) / static_cast<double>(total) : 0.0;
}

BedMetrics measureBed(const State& s, const std::vector<int>& coordination, double floorZ,
                      double dieRadius, int samplesPerDiameter) {
    BedMetrics m;
    const ParticleStore& p = s.particles;
    const int n = p.size();
    if (n == 0) return m;
    double top = floorZ, dSum = 0.0;
    for (int i = 0; i < n; ++i) {
        top = std::max(top, p.position(2, i) + p.radius[i]);
        m.sphereVolume += sphereVolume(p.radius[i]);
        dSum += 2.0 * p.radius[i];
    }
    const double dMean = dSum / n;
    const double area = kPi * dieRadius * dieRadius;
    m.fillHeight = top - floorZ;
    m.packingFraction = m.sphereVolume / (area * m.fillHeight);
    m.solidHeight = m.sphereVolume / area;
    long contacts = 0;
    for (int c : coordination) contacts += c;
    m.meanCoordination = static_cast<double>(contacts) / n;
    long wallContacts = 0;
    for (const Wall& w : s.walls) wallContacts += w.contacts;
    m.meanWallCoordination = static_cast<double>(wallContacts) / n;
    const double margin = 2.0 * dMean;
    m.corePackingFraction = solidFraction(p, dieRadius - margin, floorZ + margin, top - margin,
                                          dMean / samplesPerDiameter);
    return m;
}

}  // namespace tabletsim
