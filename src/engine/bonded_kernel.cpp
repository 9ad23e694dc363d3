// engine/bonded_kernel.cpp — the bonded-pair loop for any x86-64 (and other) processor, and the
// run-time choice of the AVX2 or AVX-512 variant.
#include "engine/bonded_kernel.h"

#include <cmath>

#include "core/exp.h"

namespace tabletsim {

#define BONDED_KERNEL_NAME evaluateBondedPairsGeneric
#include "engine/bonded_kernel_body.inc"
#undef BONDED_KERNEL_NAME

#if defined(__x86_64__)
// bonded_kernel_avx2.cpp, bonded_kernel_avx512.cpp
void evaluateBondedPairsAvx2(const BondedKernelInput& in, BondedKernelOutput& out, int begin,
                             int end);
void evaluateBondedPairsAvx512(const BondedKernelInput& in, BondedKernelOutput& out, int begin,
                               int end);
#endif

void BondedKernelOutput::resize(int n) {
    for (std::vector<double>* v : {&fx, &fy, &fz, &ax, &ay, &az, &applied, &stiffness, &mEff, &dist,
                                   &xi0, &xi1, &xi2, &broke})
        v->resize(n);
}

bool kernelIsaAvailable(KernelIsa isa) {
    switch (isa) {
        case KernelIsa::kGeneric:
            return true;
#if defined(__x86_64__)
        case KernelIsa::kAvx2:
            return __builtin_cpu_supports("avx2");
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

}  // namespace tabletsim
