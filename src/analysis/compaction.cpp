// analysis/compaction.cpp — relative density with the overlap correction, Heckel, Kawakita, work
// of compaction.
#include "analysis/compaction.h"

#include <algorithm>
#include <cmath>

#include "analysis/statistics.h"

namespace tabletsim {

double lensVolume(double r1, double r2, double d) {
    if (d >= r1 + r2) return 0.0;
    if (d <= std::abs(r1 - r2)) return sphereVolume(std::min(r1, r2));
    const double s = r1 + r2 - d;
    return kPi * s * s *
           (d * d + 2.0 * d * r2 - 3.0 * r2 * r2 + 2.0 * d * r1 + 6.0 * r1 * r2 - 3.0 * r1 * r1) /
           (12.0 * d);
}

double capVolume(double r, double h) {
    h = std::clamp(h, 0.0, 2.0 * r);
    return kPi * h * h * (3.0 * r - h) / 3.0;
}

double solidVolumeInDie(const State& s, double dieRadius, double floorZ, double topZ) {
    const ParticleStore& p = s.particles;
    double volume = 0.0;
    for (int i = 0; i < p.size(); ++i) {
        const double r = p.radius[i];
        const Vec3 x = p.position.col(i);
        volume += sphereVolume(r);
        volume -= capVolume(r, floorZ - (x.z() - r));
        volume -= capVolume(r, x.z() + r - topZ);
        volume -= capVolume(r, std::hypot(x.x(), x.y()) + r - dieRadius);
    }
    const PairList& pl = s.pairs;
    for (int c = 0; c < pl.size(); ++c) {
        const int i = pl.first[c], j = pl.second[c];
        if (i >= p.size() || j >= p.size()) continue;
        volume -=
            lensVolume(p.radius[i], p.radius[j], (p.position.col(i) - p.position.col(j)).norm());
    }
    return volume;
}

LineFit fitLine(const std::vector<double>& x, const std::vector<double>& y) {
    LineFit f;
    const std::size_t n = std::min(x.size(), y.size());
    f.points = static_cast<int>(n);
    if (n < 2) return f;
    double mx = 0.0, my = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        mx += x[k];
        my += y[k];
    }
    mx /= static_cast<double>(n);
    my /= static_cast<double>(n);
    double sxx = 0.0, sxy = 0.0, syy = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
        sxx += (x[k] - mx) * (x[k] - mx);
        sxy += (x[k] - mx) * (y[k] - my);
        syy += (y[k] - my) * (y[k] - my);
    }
    if (sxx == 0.0) return f;
    f.slope = sxy / sxx;
    f.intercept = my - f.slope * mx;
    f.r2 = syy > 0.0 ? sxy * sxy / (sxx * syy) : 1.0;
    return f;
}

namespace {

/// The points of the loading branch inside the fit window.
std::vector<CompactionPoint> windowed(const std::vector<CompactionPoint>& loading,
                                      const FitWindow& w) {
    double pMax = 0.0;
    for (const CompactionPoint& c : loading) pMax = std::max(pMax, c.pressure);
    std::vector<CompactionPoint> out;
    for (const CompactionPoint& c : loading)
        if (c.pressure >= w.lowFraction * pMax && c.pressure <= w.highFraction * pMax)
            out.push_back(c);
    return out;
}

}  // namespace

HeckelResult heckel(const std::vector<CompactionPoint>& loading, const FitWindow& window) {
    std::vector<double> x, y;
    for (const CompactionPoint& c : windowed(loading, window)) {
        if (!(c.relativeDensity < 1.0)) continue;  // ln(1/(1 − D)) needs D < 1
        x.push_back(c.pressure);
        y.push_back(std::log(1.0 / (1.0 - c.relativeDensity)));
    }
    HeckelResult h;
    h.line = fitLine(x, y);
    h.yieldPressure = h.line.slope > 0.0 ? 1.0 / h.line.slope : 0.0;
    return h;
}

KawakitaResult kawakita(const std::vector<CompactionPoint>& loading, const FitWindow& window) {
    KawakitaResult k;
    if (loading.empty()) return k;
    const double h0 = loading.front().punchPosition;
    std::vector<double> x, y;
    for (const CompactionPoint& c : windowed(loading, window)) {
        const double volumeReduction = (h0 - c.punchPosition) / h0;
        if (volumeReduction <= 0.0) continue;
        x.push_back(c.pressure);
        y.push_back(c.pressure / volumeReduction);
    }
    k.line = fitLine(x, y);
    if (k.line.slope > 0.0) {
        k.a = 1.0 / k.line.slope;
        k.oneOverB = k.line.intercept / k.line.slope;
    }
    return k;
}

CompactionWork compactionWork(const std::vector<double>& z, const std::vector<double>& f) {
    CompactionWork w;
    for (std::size_t k = 0; k + 1 < std::min(z.size(), f.size()); ++k) {
        const double dz = z[k + 1] - z[k], mean = 0.5 * (f[k] + f[k + 1]);
        if (dz < 0.0)
            w.loading += -dz * mean;
        else
            w.unloading += dz * mean;
    }
    w.net = w.loading - w.unloading;
    w.plasticity = w.loading > 0.0 ? w.net / w.loading : 0.0;
    return w;
}

namespace {

/// The tablet's bonds: strength distribution, bonds per particle, re-formings, where bonding
/// began (the first-formed 10 %, at their current midpoints).
void analyzeBonds(const State& s, CompactionAnalysis& a) {
    const BondStore& b = s.bonds;
    std::vector<int> live = b.byKey();
    std::vector<double> strengths;
    for (int q : live) strengths.push_back(b.breakForce[q]);
    const MeanSd st = meanSd(strengths);
    a.bondStrengthMean = st.mean;
    a.bondStrengthSd = st.sd;
    a.bondsPerParticle =
        s.particles.size() > 0 ? 2.0 * static_cast<double>(live.size()) / s.particles.size() : 0.0;
    a.reformingsPerBondFormed =
        b.formed > 0 ? static_cast<double>(b.reformed) / static_cast<double>(b.formed) : 0.0;
    a.hasBonds = !live.empty();
    if (live.empty()) return;
    std::stable_sort(live.begin(), live.end(),
                     [&](int x, int y) { return b.formTime[x] < b.formTime[y]; });
    const std::size_t first = std::max<std::size_t>(1, live.size() / 10);
    const std::vector<int> byId = indexById(s.particles);
    double rSum = 0.0, hSum = 0.0;
    for (std::size_t q = 0; q < first && q < live.size(); ++q) {
        const Vec3 mid = 0.5 * (s.particles.position.col(byId[b.idA[live[q]]]) +
                                s.particles.position.col(byId[b.idB[live[q]]]));
        rSum += std::hypot(mid.x(), mid.y());
        hSum += mid.z();
    }
    a.firstBondsMeanR = rSum / static_cast<double>(first);
    a.firstBondsMeanH = hSum / static_cast<double>(first);
}

}  // namespace

CompactionAnalysis analyzeCompaction(const CompactionRecord& r, const State& tablet) {
    CompactionAnalysis a;
    const double area = kPi * r.dieRadius * r.dieRadius;
    std::vector<CompactionPoint> loading;
    for (size_t k = 0; k < r.time.size(); ++k) {
        a.relativeDensityMax = std::max(a.relativeDensityMax, r.relativeDensity[k]);
        if (r.time[k] <= r.timeOfMaxForce)
            loading.push_back({r.punchPosition[k], r.force[k] / area, r.relativeDensity[k]});
    }
    a.heckel = heckel(loading);
    a.kawakita = kawakita(loading);
    a.work = compactionWork(r.punchPosition, r.force);
    a.transmission = r.maxUpperForce > 0 ? r.maxLowerForce / r.maxUpperForce : 0;
    // Elastic recovery in the die: how far the tablet pushed the punch back before letting go.
    a.released = r.releaseTime >= 0.0;
    if (a.released) {
        double zRelease = r.minSeparation;
        for (size_t k = 0; k < r.time.size(); ++k)
            if (r.time[k] <= r.releaseTime) zRelease = r.punchPosition[k];
        a.elasticRecovery = (zRelease - r.minSeparation) / r.minSeparation;
    }
    analyzeBonds(tablet, a);
    return a;
}

}  // namespace tabletsim
