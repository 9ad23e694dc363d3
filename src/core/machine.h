// core/machine.h — facts about the machine a run is checked on.
#pragma once

#include <sched.h>
#include <unistd.h>

#include <algorithm>

namespace tabletsim {

/// The machine's physical memory [bytes] (0 when the system does not say).
inline double physicalMemoryBytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

/// The cores this process may run on (its affinity mask).
inline int coreCount() {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
    return std::max(1, static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN)));
}

/// The most threads a run takes: more only wait for each other.
inline int mostThreads() {
    return 4 * coreCount();
}

}  // namespace tabletsim
