// engine/contact_lane.h — one vector lane of a collision with plastic unloading and friction, the
// part the pair and wall kernels share (contact_kernel_body.inc, wall_kernel_body.inc), the
// whole-vector loop ranges all three kernels run their lanes over, and the wall kernel's exp memo.
// The lane is branch-free (every condition a select), the same IEEE operations in the same order as
// plasticNormalForce (contact_law.h) and tangentialForce (friction.h) as contactForce in engine.cpp
// calls them.
#pragma once

#include <cmath>

#include "engine/pair_kernels.h"

namespace tabletsim {
// Internal linkage: each kernel translation unit compiles its own copy for its instruction set.
namespace {

/// Entries per iteration of the kernels' vector loops: GCC runs them 16 entries at a time with
/// AVX-512 (sixteen 32-bit indices per register, the doubles in two) and 8 with AVX2.
constexpr int kVectorEntries = 16;

/// A range [from, to) of a kernel's entries.
struct EntryRange {
    int from, to;
};

/// The loop ranges covering entries [begin, end) in whole vectors only: [begin, whole) and, for
/// a remainder, the last kVectorEntries entries again. Every kernel loop writes each entry's
/// outputs from inputs the loop does not write, so an entry evaluated twice gets the same bits,
/// and the compiler's scalar remainder loop (a fifth of the bonded kernel's time with ~100 bonds
/// per block) does not run. Fewer than kVectorEntries entries: [begin, end) as it is.
struct WholeVectors {
    EntryRange range[2];
    int count;
    const EntryRange* begin() const { return range; }
    const EntryRange* end() const { return range + count; }
};

inline WholeVectors wholeVectors(int begin, int end) {
    const int n = end - begin;
    if (n < kVectorEntries) return {{{begin, end}, {end, end}}, 1};
    const int whole = begin + n / kVectorEntries * kVectorEntries;
    if (whole == end) return {{{begin, end}, {end, end}}, 1};
    return {{{begin, whole}, {end - kVectorEntries, end}}, 2};
}

/// exp(x) through entry k of the memo: libm's exp when the entry holds another argument (the entry
/// then takes x and exp(x)), the stored value when it holds x; exp's own bits either way.
[[gnu::always_inline]] inline double memoizedExp(double x, const ExpMemo& memo, int k) {
    if (memo.argument == nullptr) return std::exp(x);
    if (!(memo.argument[k] == x)) {
        memo.value[k] = std::exp(x);
        memo.argument[k] = x;
    }
    return memo.value[k];
}

/// A contact's results: force on the first body, n × F_t, the normal force, the stiffness for
/// the time step, f(δ), and the new history ξ, δ_max.
struct ContactLane {
    double fx, fy, fz, ax, ay, az;  ///< [N]
    double normal;                  ///< [N]
    double stiffness;               ///< [N/m]
    double loadingForce;            ///< [N]
    double xi0, xi1, xi2;           ///< [m]
    double maxOverlap;              ///< [m]
};

/// Eq. 1 constants and friction of a contact.
struct LaneLaw {
    double k, a, A, B;  ///< [N/m], [1/m], [N], [-]
    double mu;          ///< [-]
};

/// The contact at overlap δ > 0 along unit normal n (first body towards second) with relative
/// velocity v of the first body at the contact point, history ξ = h0..h2, δ_max = h3, and
/// ex = exp(a·δ), exMax = exp(a·δ_max) (or 1 for A = 0, as exponentialTerm gives them).
[[gnu::always_inline]] inline ContactLane plasticContactLane(
    const LaneLaw& law, double overlap, double nx, double ny, double nz, double vx, double vy,
    double vz, double h0, double h1, double h2, double h3, double ex, double exMax, double dt) {
    const double k = law.k, a = law.a, A = law.A, B = law.B;
    const double overlapRate = (vx * nx + vy * ny) + vz * nz;  // > 0 while approaching
    // plasticNormalForce: load along f while δ ≥ δ_max, else the line from (δ_max, f(δ_max)).
    const bool loading = overlap >= h3;
    const double peak = loading ? overlap : h3;  // δ_max after this step
    const double exPeak = loading ? ex : exMax;
    const double f = k * overlap + A * (ex - 1.0);
    const double loadingStiffness = k + A * a * ex;
    const double fPeak = k * peak + A * (exPeak - 1.0);
    // workGivenExp(δ_max, e_max): W = k·δ²/2 + A·((e − 1)/a − δ), by its series for small a·δ.
    const double xPeak = a * peak;
    const double expPart = xPeak < 1e-3 ? peak * xPeak * (0.5 + xPeak * (1.0 / 6.0 + xPeak / 24.0))
                                        : (exPeak - 1.0) / a - peak;
    const double work = 0.5 * k * peak * peak + A * expPart;
    const double unloadSlope = fPeak * fPeak / (2.0 * B * work);
    const double line = fPeak - unloadSlope * (peak - overlap);
    const double normal = loading ? f : (0.0 < line ? line : 0.0);
    const double peakStiffness = k + A * a * exPeak;
    const double stiffness = peakStiffness < unloadSlope ? unloadSlope : peakStiffness;
    // tangentialForce (friction.h) with v_t = v − (v·n)·n and k_t = (2/7)·f'(δ).
    const double oldLength2 = (h0 * h0 + h1 * h1) + h2 * h2;
    const double hn = (h0 * nx + h1 * ny) + h2 * nz;
    double t0 = h0 - hn * nx, t1 = h1 - hn * ny, t2 = h2 - hn * nz;
    const double newLength2 = (t0 * t0 + t1 * t1) + t2 * t2;
    const double keepLength = std::sqrt(oldLength2 / newLength2);
    const bool rotated = oldLength2 > 0.0;
    const bool rescaled = rotated & (newLength2 > 0.0);
    t0 = rescaled ? t0 * keepLength : (rotated ? t0 : h0);
    t1 = rescaled ? t1 * keepLength : (rotated ? t1 : h1);
    t2 = rescaled ? t2 * keepLength : (rotated ? t2 : h2);
    t0 = t0 + (vx - overlapRate * nx) * dt;
    t1 = t1 + (vy - overlapRate * ny) * dt;
    t2 = t2 + (vz - overlapRate * nz) * dt;
    const double kt = 2.0 / 7.0 * loadingStiffness;
    double g0 = -kt * t0, g1 = -kt * t1, g2 = -kt * t2;
    const double cap = law.mu * std::abs(normal);
    const double ftLength2 = (g0 * g0 + g1 * g1) + g2 * g2;
    const bool slips = ftLength2 > cap * cap;
    const double toCap = cap / std::sqrt(ftLength2);
    g0 = slips ? g0 * toCap : g0;
    g1 = slips ? g1 * toCap : g1;
    g2 = slips ? g2 * toCap : g2;
    const bool springy = kt > 0.0;
    t0 = slips ? (springy ? -g0 / kt : 0.0) : t0;
    t1 = slips ? (springy ? -g1 / kt : 0.0) : t1;
    t2 = slips ? (springy ? -g2 / kt : 0.0) : t2;
    return {-normal * nx + g0,
            -normal * ny + g1,
            -normal * nz + g2,
            ny * g2 - nz * g1,
            nz * g0 - nx * g2,
            nx * g1 - ny * g0,
            normal,
            stiffness,
            f,
            t0,
            t1,
            t2,
            peak};
}

}  // namespace
}  // namespace tabletsim
