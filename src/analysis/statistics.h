// analysis/statistics.h — mean and sample standard deviation, and the paper's "scaled to a mean of
// 10".
#pragma once

#include <cmath>
#include <vector>

namespace tabletsim {

struct MeanSd {
    double mean = 0.0;
    double sd = 0.0;  ///< sample standard deviation (n − 1); 0 for a single value
    int n = 0;
};

inline MeanSd meanSd(const std::vector<double>& v) {
    MeanSd m;
    m.n = static_cast<int>(v.size());
    if (v.empty()) return m;
    for (double x : v) m.mean += x;
    m.mean /= m.n;
    if (m.n > 1) {
        double s = 0.0;
        for (double x : v) s += (x - m.mean) * (x - m.mean);
        m.sd = std::sqrt(s / (m.n - 1));
    }
    return m;
}

/// The paper reports S_t "scaled so that the mean strength of the simulation series is 10".
inline std::vector<double> scaledToMean10(const std::vector<double>& v) {
    const double mean = meanSd(v).mean;
    std::vector<double> out;
    for (double x : v) out.push_back(mean != 0.0 ? 10.0 * x / mean : 0.0);
    return out;
}

}  // namespace tabletsim
