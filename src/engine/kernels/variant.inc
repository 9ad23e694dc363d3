// engine/kernels/variant.inc — one instruction set's kernels and their table, included once by
// each of kernels_generic.cpp, kernels_avx2.cpp and kernels_avx512.cpp, which compile it with their
// own instruction-set flags. Everything here has internal linkage, so no variant's code can be
// called in another's place. TABLETSIM_KERNEL_VECTOR_EXP (the variants with FMA): Eq. 1's
// exponentials in vector lanes through glibcExp. The loops need -fno-trapping-math (selects may
// evaluate both sides) and -ffp-contract=off (src/CMakeLists.txt).
#include <cmath>
#include <cstddef>
#include <limits>

#include "core/exp.h"
#include "core/glibc_exp.h"
#include "engine/contact_geometry.h"
#include "engine/kernels/kernels.h"
#include "model/bond_law.h"
#include "model/collision.h"

namespace tabletsim {
namespace {

#include "engine/kernels/whole_vectors.h"

#include "engine/kernels/bonded_pairs.inc"
#include "engine/kernels/contact_pairs.inc"
#include "engine/kernels/motion.inc"
#include "engine/kernels/near_candidates.inc"
#include "engine/kernels/wall_contacts.inc"

constexpr KernelTable kThisVariant{bondedPairs,  contactPairs,   wallContacts,
                                   nearCandidates, kickAndDrift, kickVelocities};

}  // namespace
}  // namespace tabletsim
