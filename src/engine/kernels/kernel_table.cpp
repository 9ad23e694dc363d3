// engine/kernels/kernel_table.cpp — the run-time choice of the kernels' instruction set, the
// kernels' output buffers, and the check that glibcExp gives libm's bits.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include "core/glibc_exp.h"
#include "engine/kernels/kernels.h"

namespace tabletsim {

// kernels_generic.cpp, kernels_avx2.cpp, kernels_avx512.cpp
extern const KernelTable kGenericKernels, kAvx2Kernels, kAvx512Kernels;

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

void DriftMeasure::merge(const DriftMeasure& o) {
    offCentre2 = std::max(offCentre2, o.offCentre2);
    fastest2 = std::max(fastest2, o.fastest2);
    for (int c = 0; c < 3; ++c) {
        low[c] = std::min(low[c], o.low[c]);
        high[c] = std::max(high[c], o.high[c]);
    }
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

const KernelTable& kernelsFor(KernelIsa isa) {
    switch (isa) {
        case KernelIsa::kAvx512:
            return kAvx512Kernels;
        case KernelIsa::kAvx2:
            return kAvx2Kernels;
        default:
            return kGenericKernels;
    }
}

const KernelTable& kernels() {
    static const KernelTable& widest = kernelsFor(widestKernelIsa());
    return widest;
}

}  // namespace tabletsim
