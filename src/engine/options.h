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
    /// How a team's steps are given threads (TeamGovernor, engine/team.h): kAdaptive runs windows
    /// of steps on the team or on one thread, whichever its timings show faster (other work on the
    /// cores can make one thread faster); kTeam always the team; kAlternate switches every window
    /// (tests: the bits must not change).
    enum class TeamUse { kAdaptive, kTeam, kAlternate };
    TeamUse teamUse = TeamUse::kAdaptive;
    /// A governor window: at least this many steps and teamWindowSeconds of wall time.
    int teamWindowSteps = 64;
    double teamWindowSeconds = 0.05;
};

}  // namespace tabletsim
