// core/machine.h — facts about the machine a run is checked on.
#pragma once

#include <unistd.h>

namespace tabletsim {

/// The machine's physical memory [bytes] (0 when the system does not say).
inline double physicalMemoryBytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0 ? static_cast<double>(pages) * static_cast<double>(size) : 0.0;
}

}  // namespace tabletsim
