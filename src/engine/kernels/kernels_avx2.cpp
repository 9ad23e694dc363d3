// engine/kernels/kernels_avx2.cpp — the kernels compiled for AVX2 with FMA (4 lanes, gathers):
// chosen where the processor has them but not AVX-512F.
#define TABLETSIM_KERNEL_VECTOR_EXP
#include "engine/kernels/variant.inc"

namespace tabletsim {
extern const KernelTable kAvx2Kernels = kThisVariant;
}  // namespace tabletsim
