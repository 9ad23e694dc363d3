// engine/kernels/kernels_generic.cpp — the kernels for any processor (the compiler's baseline
// vectors): chosen where neither AVX2 with FMA nor AVX-512F is there.
#include "engine/kernels/variant.inc"

namespace tabletsim {
extern const KernelTable kGenericKernels = kThisVariant;
}  // namespace tabletsim
