// engine/bonded_kernel_avx512.cpp — the bonded-pair loop compiled for AVX-512 (8 lanes, gathers);
// chosen at run time by evaluateBondedPairs when the processor has AVX-512F.
#include <cmath>

#include "core/exp.h"
#include "engine/bonded_kernel.h"

namespace tabletsim {

#define BONDED_KERNEL_NAME evaluateBondedPairsAvx512
#include "engine/bonded_kernel_body.inc"
#undef BONDED_KERNEL_NAME

}  // namespace tabletsim
