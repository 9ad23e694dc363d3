// core/heap.h — the process's heap settings: the engine frees and re-allocates its pair list at
// every neighbour rebuild, and glibc's defaults give those blocks back to the kernel each time.
#pragma once

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace tabletsim {

/// Keeps freed blocks in the heap for reuse: allocations below 32 MB (glibc's largest mmap
/// threshold) come from the heap, and up to 1 GiB of free heap top stays mapped. With glibc's
/// defaults a rebuild's pair arrays were mapped afresh and their pages faulted in, zeroed, at
/// every rebuild (20 000 pellets in the die, 2000 steps: 10 000 minor faults, 23 700 once the
/// neighbour search kept its grid copies, against 4 800 now; the rebuild's allocation and merge
/// took 4.9 M clock ticks against 3.6 M now). What is kept was resident at the peak anyway: peak
/// RSS went 23.2 → 22.1 MB on one thread, 22.8 → 22.9 MB on two. A no-op without glibc.
inline void keepFreedBlocksInTheHeap() {
#ifdef __GLIBC__
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace tabletsim
