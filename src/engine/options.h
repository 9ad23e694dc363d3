// engine/options.h — how the engine computes, never what: the results are the same bits for every
// setting (tests/unit/test_determinism.cpp).
#pragma once

#include <cstdint>

namespace tabletsim {

/// The engine's tuning knobs, apart from the physics (Model).
struct EngineOptions {
    /// Pair forces through the vector kernels (engine/kernels/) where they apply (plastic
    /// unloading, one pellet material, AVX2 or AVX-512), and the half-kicks and the drift through
    /// theirs; false: the scalar contacts (engine/contact.h) and Eigen expressions, the reference
    /// the tests hold the kernels to.
    bool vectorKernels = true;
    /// From sortMinParticles particles on, storage is re-sorted along a Z-order curve every
    /// sortEveryBuilds neighbour builds (0 = never) where that brings pair partners nearer in
    /// storage (resortBringsPartnersNearer), so that neighbours in space are neighbours in memory.
    int sortMinParticles = 4096;
    std::int64_t sortEveryBuilds = 16;
    /// From teamMinWork particles + listed pairs on, the force pass runs on a team of threads
    /// (where more than one is set), below it on the calling thread: where two threads start to
    /// win on a two-core machine (docs/performance.md). The paper's 616-pellet tablet steps on one.
    int teamMinWork = 8000;
};

}  // namespace tabletsim
