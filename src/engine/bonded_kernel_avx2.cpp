// engine/bonded_kernel_avx2.cpp — the bonded-pair loop compiled for AVX2 (4 lanes, gathers); chosen
// at run time by evaluateBondedPairs when the processor has AVX2 but not AVX-512F.
#include <cmath>

#include "core/exp.h"
#include "engine/bonded_kernel.h"

namespace tabletsim {

#define BONDED_KERNEL_NAME evaluateBondedPairsAvx2
#include "engine/bonded_kernel_body.inc"
#undef BONDED_KERNEL_NAME

}  // namespace tabletsim
