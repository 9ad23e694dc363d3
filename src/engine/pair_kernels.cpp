// engine/pair_kernels.cpp — the pair kernels' loops for any x86-64 (and other) processor, and the
// run-time choice of the AVX2 or AVX-512 variant.
#include "engine/pair_kernels.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/exp.h"
#include "core/glibc_exp.h"
#include "engine/contact_lane.h"

namespace tabletsim {

#define BONDED_KERNEL_NAME evaluateBondedPairsGeneric
#include "engine/bonded_kernel_body.inc"
#undef BONDED_KERNEL_NAME

#define CONTACT_KERNEL_NAME evaluateContactPairsGeneric
#include "engine/contact_kernel_body.inc"
#undef CONTACT_KERNEL_NAME

#define WALL_KERNEL_NAME evaluateWallContactsGeneric
#include "engine/wall_kernel_body.inc"
#undef WALL_KERNEL_NAME

#define NEIGHBOR_KERNEL_NAME findNearCandidatesGeneric
#include "engine/neighbor_kernel_body.inc"
#undef NEIGHBOR_KERNEL_NAME

#define DRIFT_KERNEL_NAME kickAndDriftGeneric
#define KICK_KERNEL_NAME kickVelocitiesGeneric
#include "engine/motion_kernel_body.inc"
#undef KICK_KERNEL_NAME
#undef DRIFT_KERNEL_NAME

#if defined(__x86_64__)
// pair_kernels_avx2.cpp, pair_kernels_avx512.cpp
void evaluateBondedPairsAvx2(const BondedKernelInput& in, BondedKernelOutput& out, int begin,
                             int end);
void evaluateBondedPairsAvx512(const BondedKernelInput& in, BondedKernelOutput& out, int begin,
                               int end);
int evaluateContactPairsAvx2(const ContactKernelInput& in, ContactKernelOutput& out, int count);
int evaluateContactPairsAvx512(const ContactKernelInput& in, ContactKernelOutput& out, int count);
int evaluateWallContactsAvx2(const WallKernelInput& in, WallKernelOutput& out, int begin, int end);
DriftMeasure kickAndDriftAvx2(const MotionArrays& a, const double* centre, double half, double dt,
                              int begin, int end);
DriftMeasure kickAndDriftAvx512(const MotionArrays& a, const double* centre, double half, double dt,
                                int begin, int end);
double kickVelocitiesAvx2(const MotionArrays& a, double kick, int begin, int end);
int findNearCandidatesAvx2(const NeighborCandidates& c, const NeighborQuery& q, const int* runBegin,
                           const int* runEnd, int runs, int* hit);
int findNearCandidatesAvx512(const NeighborCandidates& c, const NeighborQuery& q,
                             const int* runBegin, const int* runEnd, int runs, int* hit);
double kickVelocitiesAvx512(const MotionArrays& a, double kick, int begin, int end);
int evaluateWallContactsAvx512(const WallKernelInput& in, WallKernelOutput& out, int begin,
                               int end);
#endif

void BondedKernelOutput::resize(int n) {
    for (std::vector<double>* v : {&fx, &fy, &fz, &ax, &ay, &az, &applied, &stiffness, &mEff, &dist,
                                   &xi0, &xi1, &xi2, &broke, &reforms})
        v->resize(n);
}

void ContactKernelOutput::resize(int n) {
    for (std::vector<int>* v : {&touchingPair, &firstOf, &secondOf}) v->resize(n);
    for (std::vector<double>* v :
         {&touching, &fx,           &fy,    &fz,     &ax,     &ay,     &az,         &stiffness,
          &mEff,     &loadingForce, &dist,  &xi0,    &xi1,    &xi2,    &maxOverlap, &sepX,
          &sepY,     &sepZ,         &expAt, &expMax, &oldXi0, &oldXi1, &oldXi2,     &oldMaxOverlap})
        v->resize(n);
}

void WallKernelOutput::resize(int n) {
    touchingEntry.resize(n);
    for (std::vector<double>* v :
         {&status, &fx, &fy, &fz, &ax, &ay, &az, &normal, &stiffness, &xi0, &xi1, &xi2, &maxOverlap,
          &nx, &ny, &nz, &overlap, &expAt, &expMax})
        v->resize(n);
}

bool vectorExpMatchesLibm() {
    static const bool matches = [] {
        // Eq. 1's range (a·δ up to ~10), both signs up to the main path's end, and the small-x
        // seam; a different exp differs from glibc's in about a quarter of its results.
        std::uint64_t bits = 0x9e3779b97f4a7c15ULL;
        for (int k = 0; k < 20000; ++k) {
            bits = bits * 6364136223846793005ULL + 1442695040888963407ULL;
            const double unit = static_cast<double>(bits >> 11) * 0x1p-53;  // [0, 1)
            const double x = k % 4 == 0   ? 12.0 * unit
                             : k % 4 == 1 ? 1022.0 * unit - 511.0
                             : k % 4 == 2 ? std::ldexp(unit, -40 - k % 20)
                                          : -12.0 * unit;
            if (!glibcExpCovers(x)) continue;
            if (std::bit_cast<std::uint64_t>(glibcExp(x)) !=
                std::bit_cast<std::uint64_t>(std::exp(x)))
                return false;
        }
        return true;
    }();
    return matches;
}

bool kernelIsaAvailable(KernelIsa isa) {
    switch (isa) {
        case KernelIsa::kGeneric:
            return true;
#if defined(__x86_64__)
        case KernelIsa::kAvx2:  // (compiled with FMA for glibcExp)
            return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
        case KernelIsa::kAvx512:
            return __builtin_cpu_supports("avx512f");
#endif
        default:
            return false;
    }
}

KernelIsa widestKernelIsa() {
    static const KernelIsa widest = kernelIsaAvailable(KernelIsa::kAvx512) ? KernelIsa::kAvx512
                                    : kernelIsaAvailable(KernelIsa::kAvx2) ? KernelIsa::kAvx2
                                                                           : KernelIsa::kGeneric;
    return widest;
}

void evaluateBondedPairs(KernelIsa isa, const BondedKernelInput& in, BondedKernelOutput& out,
                         int begin, int end) {
    switch (isa) {
#if defined(__x86_64__)
        case KernelIsa::kAvx512:
            return evaluateBondedPairsAvx512(in, out, begin, end);
        case KernelIsa::kAvx2:
            return evaluateBondedPairsAvx2(in, out, begin, end);
#endif
        default:
            return evaluateBondedPairsGeneric(in, out, begin, end);
    }
}

void evaluateBondedPairs(const BondedKernelInput& in, BondedKernelOutput& out, int begin, int end) {
    evaluateBondedPairs(widestKernelIsa(), in, out, begin, end);
}

int evaluateContactPairs(KernelIsa isa, const ContactKernelInput& in, ContactKernelOutput& out,
                         int count) {
    switch (isa) {
#if defined(__x86_64__)
        case KernelIsa::kAvx512:
            return evaluateContactPairsAvx512(in, out, count);
        case KernelIsa::kAvx2:
            return evaluateContactPairsAvx2(in, out, count);
#endif
        default:
            return evaluateContactPairsGeneric(in, out, count);
    }
}

int evaluateContactPairs(const ContactKernelInput& in, ContactKernelOutput& out, int count) {
    return evaluateContactPairs(widestKernelIsa(), in, out, count);
}

int evaluateWallContacts(KernelIsa isa, const WallKernelInput& in, WallKernelOutput& out, int begin,
                         int end) {
    switch (isa) {
#if defined(__x86_64__)
        case KernelIsa::kAvx512:
            return evaluateWallContactsAvx512(in, out, begin, end);
        case KernelIsa::kAvx2:
            return evaluateWallContactsAvx2(in, out, begin, end);
#endif
        default:
            return evaluateWallContactsGeneric(in, out, begin, end);
    }
}

int evaluateWallContacts(const WallKernelInput& in, WallKernelOutput& out, int begin, int end) {
    return evaluateWallContacts(widestKernelIsa(), in, out, begin, end);
}

DriftMeasure kickAndDrift(KernelIsa isa, const MotionArrays& a, const double* centre, double half,
                          double dt, int begin, int end) {
    switch (isa) {
#if defined(__x86_64__)
        case KernelIsa::kAvx512:
            return kickAndDriftAvx512(a, centre, half, dt, begin, end);
        case KernelIsa::kAvx2:
            return kickAndDriftAvx2(a, centre, half, dt, begin, end);
#endif
        default:
            return kickAndDriftGeneric(a, centre, half, dt, begin, end);
    }
}

DriftMeasure kickAndDrift(const MotionArrays& a, const double* centre, double half, double dt,
                          int begin, int end) {
    return kickAndDrift(widestKernelIsa(), a, centre, half, dt, begin, end);
}

void DriftMeasure::merge(const DriftMeasure& o) {
    offCentre2 = std::max(offCentre2, o.offCentre2);
    fastest2 = std::max(fastest2, o.fastest2);
    for (int c = 0; c < 3; ++c) {
        low[c] = std::min(low[c], o.low[c]);
        high[c] = std::max(high[c], o.high[c]);
    }
}

double kickVelocities(KernelIsa isa, const MotionArrays& a, double kick, int begin, int end) {
    switch (isa) {
#if defined(__x86_64__)
        case KernelIsa::kAvx512:
            return kickVelocitiesAvx512(a, kick, begin, end);
        case KernelIsa::kAvx2:
            return kickVelocitiesAvx2(a, kick, begin, end);
#endif
        default:
            return kickVelocitiesGeneric(a, kick, begin, end);
    }
}

double kickVelocities(const MotionArrays& a, double kick, int begin, int end) {
    return kickVelocities(widestKernelIsa(), a, kick, begin, end);
}

int findNearCandidates(KernelIsa isa, const NeighborCandidates& c, const NeighborQuery& q,
                       const int* runBegin, const int* runEnd, int runs, int* hit) {
    switch (isa) {
#if defined(__x86_64__)
        case KernelIsa::kAvx512:
            return findNearCandidatesAvx512(c, q, runBegin, runEnd, runs, hit);
        case KernelIsa::kAvx2:
            return findNearCandidatesAvx2(c, q, runBegin, runEnd, runs, hit);
#endif
        default:
            return findNearCandidatesGeneric(c, q, runBegin, runEnd, runs, hit);
    }
}

int findNearCandidates(const NeighborCandidates& c, const NeighborQuery& q, const int* runBegin,
                       const int* runEnd, int runs, int* hit) {
    return findNearCandidates(widestKernelIsa(), c, q, runBegin, runEnd, runs, hit);
}

}  // namespace tabletsim
