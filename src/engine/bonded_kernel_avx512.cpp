// engine/bonded_kernel_avx512.cpp — the bonded-pair loop compiled for AVX-512 (8 lanes, gathers);
// chosen at run time by evaluateBondedPairs when the processor has AVX-512F.
#include <cmath>

#include "core/exp.h"
#include "engine/bonded_kernel.h"

namespace tabletsim {

#define BONDED_KERNEL_NAME bondedPairsAvx512Body
#include "engine/bonded_kernel_body.inc"
#undef BONDED_KERNEL_NAME

void evaluateBondedPairsAvx512(const BondedKernelInput& in, BondedKernelOutput& out, int begin,
                               int end) {
    bondedPairsAvx512Body(in, out, begin, end);
}

}  // namespace tabletsim
