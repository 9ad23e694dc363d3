// engine/kernels/kernels_avx512.cpp — the kernels compiled for AVX-512F (8 lanes, gathers): chosen
// where the processor has it.
#define TABLETSIM_KERNEL_VECTOR_EXP
#include "engine/kernels/variant.inc"

namespace tabletsim {
extern const KernelTable kAvx512Kernels = kThisVariant;
}  // namespace tabletsim
