// core/heap.h — the process's heap settings: the engine frees and re-allocates its pair list at
// every neighbour rebuild, and glibc's defaults give those blocks back to the kernel each time.
#pragma once

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace tabletsim {

/// Keeps freed blocks in the heap for reuse: allocations below 32 MB (glibc's largest mmap
/// threshold) come from the heap, and up to 1 GiB of free heap top stays mapped. With glibc's
/// defaults a rebuild's pair arrays are mapped afresh and their pages faulted in, zeroed, at every
/// rebuild; what is kept was resident at the rebuild's peak anyway, so the peak does not grow.
/// A no-op without glibc.
inline void keepFreedBlocksInTheHeap() {
#ifdef __GLIBC__
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace tabletsim
