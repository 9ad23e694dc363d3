// scenario/calibration.cpp — fit the Eq. 1 constants (k, a, A) to a press's max force vs tablet
// thickness.
#include "scenario/calibration.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string>

#include "scenario/die.h"
#include "scenario/parallel_runner.h"

namespace tabletsim {

double forceAtPosition(const std::vector<double>& z, const std::vector<double>& force, double at) {
    for (size_t k = 1; k < z.size(); ++k) {
        if (z[k] <= at && z[k - 1] >= at) {
            const double span = z[k - 1] - z[k];
            const double w = span > 0 ? (z[k - 1] - at) / span : 1.0;
            return force[k - 1] + w * (force[k] - force[k - 1]);
        }
    }
    return z.empty() ? 0.0 : force.back();
}

namespace {

CalibrationCandidate tryLaw(const RunConfig& base, const State& fill,
                            const std::vector<PressPoint>& measured, double a, double share,
                            double k0) {
    const auto start = std::chrono::steady_clock::now();
    RunConfig c = base;
    double hMin = measured.front().thickness;
    for (const PressPoint& p : measured) hMin = std::min(hMin, p.thickness);
    c.compression.minSeparation = hMin;
    c.compression.unload = false;
    c.output.seriesInterval = 2e-4;
    const double A0 = share * k0 / a;
    for (MaterialConfig& m : c.materials) {
        m.material.law.k = k0;
        m.material.law.a = a;
        m.material.law.A = A0;
    }
    DieSimulation sim(c);
    sim.adoptFill(fill);
    const CompressionReport r = sim.compress({});
    std::vector<double> z, f;
    for (const SeriesRow& row : r.series) {
        z.push_back(row.upperPunchZ);
        f.push_back(row.upperForce / c.output.forceScale);
    }
    CalibrationCandidate cand;
    cand.a = a;
    cand.expShare = share;
    double logSum = 0.0;
    std::vector<double> raw;
    for (const PressPoint& p : measured) {
        const double fi = std::max(forceAtPosition(z, f, p.thickness), 1e-300);
        raw.push_back(fi);
        logSum += std::log(p.force / fi);
    }
    cand.scale = std::exp(logSum / static_cast<double>(measured.size()));
    double sq = 0.0;
    for (size_t i = 0; i < measured.size(); ++i) {
        cand.force.push_back(cand.scale * raw[i]);
        sq += std::pow(std::log(cand.scale * raw[i] / measured[i].force), 2);
    }
    cand.logRms = std::sqrt(sq / static_cast<double>(measured.size()));
    const MaterialConfig* pellet = base.material("pellet");
    cand.law = ContactLaw{cand.scale * k0, a, cand.scale * A0,
                          pellet ? pellet->material.law.B : ContactLaw{}.B};
    cand.wallTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return cand;
}

/// A candidate as bytes and back (every double bit for bit), to cross from the rank that tried it.
std::string encode(const CalibrationCandidate& c) {
    std::vector<double> v{c.a,     c.expShare, c.scale,  c.law.k,   c.law.a,
                          c.law.A, c.law.B,    c.logRms, c.wallTime};
    v.insert(v.end(), c.force.begin(), c.force.end());
    return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double)};
}

CalibrationCandidate decode(const std::string& bytes) {
    std::vector<double> v(bytes.size() / sizeof(double));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(double));
    CalibrationCandidate c;
    c.a = v[0];
    c.expShare = v[1];
    c.scale = v[2];
    c.law = ContactLaw{v[3], v[4], v[5], v[6]};
    c.logRms = v[7];
    c.wallTime = v[8];
    c.force.assign(v.begin() + 9, v.end());
    return c;
}

}  // namespace

CalibrationResult calibrateContactLaw(
    const RunConfig& base, const State& fill, const std::vector<PressPoint>& measured,
    const CalibrationGrid& grid, const JobSharing& share,
    const std::function<void(const CalibrationCandidate&)>& onTried) {
    struct Job {
        double a, share;
    };
    std::vector<Job> jobs;
    for (double a : grid.a)
        for (double s : grid.expShare) jobs.push_back({a, s});
    std::mutex lock;  // (for onTried)
    const JobResults done = share(jobs.size(), [&](std::size_t j) {
        const CalibrationCandidate cand =
            tryLaw(base, fill, measured, jobs[j].a, jobs[j].share, grid.baseStiffness);
        if (onTried) {
            std::lock_guard<std::mutex> guard(lock);
            onTried(cand);
        }
        return encode(cand);
    });
    CalibrationResult result;
    result.ranks = done.ranks;
    result.rankOf = done.rank;
    for (const std::string& bytes : done.output) result.candidates.push_back(decode(bytes));
    for (size_t j = 0; j < result.candidates.size(); ++j)
        if (result.best < 0 || result.candidates[j].logRms < result.candidates[result.best].logRms)
            result.best = static_cast<int>(j);
    return result;
}

}  // namespace tabletsim
