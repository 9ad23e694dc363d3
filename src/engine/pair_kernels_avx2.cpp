// engine/pair_kernels_avx2.cpp — the pair kernels' loops compiled for AVX2 (4 lanes, gathers);
// chosen at run time when the processor has AVX2 but not AVX-512F.
#include <cmath>
#include <limits>

#include "core/exp.h"
#include "core/glibc_exp.h"
#include "engine/contact_lane.h"
#include "engine/pair_kernels.h"

namespace tabletsim {

#define BONDED_KERNEL_NAME evaluateBondedPairsAvx2
#include "engine/bonded_kernel_body.inc"
#undef BONDED_KERNEL_NAME

#define CONTACT_KERNEL_GLIBC_EXP  // Eq. 1's exponentials in lanes (with FMA)
#define CONTACT_KERNEL_NAME evaluateContactPairsAvx2
#include "engine/contact_kernel_body.inc"
#undef CONTACT_KERNEL_NAME
#undef CONTACT_KERNEL_GLIBC_EXP

#define WALL_KERNEL_GLIBC_EXP  // exp(a·δ) in lanes (with FMA)
#define WALL_KERNEL_NAME evaluateWallContactsAvx2
#include "engine/wall_kernel_body.inc"
#undef WALL_KERNEL_NAME
#undef WALL_KERNEL_GLIBC_EXP

#define NEIGHBOR_KERNEL_NAME findNearCandidatesAvx2
#include "engine/neighbor_kernel_body.inc"
#undef NEIGHBOR_KERNEL_NAME

#define DRIFT_KERNEL_NAME kickAndDriftAvx2
#define KICK_KERNEL_NAME kickVelocitiesAvx2
#include "engine/motion_kernel_body.inc"
#undef KICK_KERNEL_NAME
#undef DRIFT_KERNEL_NAME

}  // namespace tabletsim
