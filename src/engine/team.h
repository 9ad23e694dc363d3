// engine/team.h — how a loop's work is shared by an OpenMP team: contiguous block ranges sized by
// each thread's measured speed, and the waits of threads that hand each other results.
#pragma once

#include <omp.h>

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "engine/options.h"

namespace tabletsim {

/// Below this many particles the per-particle loops (the drift, the neighbour grid, the wall
/// contact list) run on one thread: a parallel region costs more than it saves. Results are the
/// same either way. (The force pass has its own threshold, EngineOptions::teamMinWork.)
inline constexpr int kMinParticlesForTeam = 2000;

/// One thread's entry of a per-thread array, alone on its cache line: in a plain array the
/// entries of two threads share a line, and each write by one thread (a vector's end pointer as it
/// appends) stalls the other (false sharing).
template <class T>
struct alignas(64) ThreadSlot {
    T value;
};

/// A loop's blocks split among a team's threads as contiguous ranges, sized by each thread's speed
/// at the last step, so a thread on a slower core gets fewer blocks while every thread keeps about
/// the same part of the particles in its cache from step to step (a dynamic schedule would move
/// them around). The split never changes a result: every block's work is independent and the sums
/// are made in a fixed order.
struct BlockSplit {
    std::vector<double> share;    ///< each thread's fraction of the blocks [-]
    std::vector<int> bounds;      ///< thread t takes blocks [bounds[t], bounds[t + 1])
    std::vector<double> seconds;  ///< each thread's time for its range at the last step [s]
    /// Sets the ranges for `blocks` blocks and `threads` threads: equal ranges when the last
    /// split was for another thread count or has no time for some thread, else shares that move
    /// halfway from the last ones towards those each thread would finish in equal time at its
    /// measured speed (the halfway step damps the noise of one step's timing). Shares are
    /// fractions of the blocks, kept unrounded, so they carry over when a rebuild changes the
    /// block count and a share can shrink below one block.
    void rebalance(int blocks, int threads);
};

/// A thread's range of a loop's blocks, and when it started on them [s] (omp_get_wtime).
struct BlockRange {
    int begin, end;
    double start;
};

/// Thread t's blocks of a loop of `blocks` in a team of `team` threads: all of them for one
/// thread, its range of `split` in a team of the split's size, an equal share in a team of another
/// size.
BlockRange rangeOfThisThread(const BlockSplit& split, int blocks, int t, int team);

/// Whether a parallel region opened here runs on `threads` threads, as a team whose threads wait
/// for each other needs: not where the runtime may give fewer (dynamic adjustment, a thread
/// limit, a region nested in an active one, which gets one thread).
bool regionGetsEveryThread(int threads);

/// Publishes `value` in `flag` for the team's other threads (a release store: what this thread
/// wrote before is visible to a thread that reads the flag).
inline void publish(int& flag, int value) {
    std::atomic_ref<int>(flag).store(value, std::memory_order_release);
}

/// The value another thread of the team published in `flag` (an acquire load).
inline int published(int& flag) {
    return std::atomic_ref<int>(flag).load(std::memory_order_acquire);
}

/// Waits until `flag`, which another thread of the team publishes, is above `value` (spinning
/// first: the wait is short where the team has a core per thread).
inline void waitUntilAbove(int& flag, int value) {
    for (int spins = 0; published(flag) <= value; ++spins)
        if (spins > 1000) std::this_thread::yield();
}

/// Chooses, window by window, whether a step runs on the whole team or on one thread. On cores
/// that other processes also use, a team thread that loses its core for a time slice (a few ms,
/// many steps) leaves the others waiting, and one thread is faster than the team. So the governor
/// times windows of steps on the chosen mode and, now and then, a probe window an eighth as long
/// on the other, and runs on whichever was faster: the first probe after the second window (the
/// first warms the team's split up), then every 4,
/// spaced out eightfold (to every 256) each time a probe confirms the choice by 30 % or more, and
/// at once when the chosen mode slows down by a third. Steps that rebuilt the lists are not
/// timed. Results never depend on it: any thread count gives the same bits.
class TeamGovernor {
  public:
    /// The threads for the next step: 1 or `team` (the configured count).
    int threadsForStep(int team, const EngineOptions& options);
    /// How long the step just run took [s], and whether it rebuilt the neighbour lists.
    void stepTook(double seconds, bool rebuilt, const EngineOptions& options);

  private:
    void windowEnded(const EngineOptions& options);

    bool mSolo = false;        ///< this window runs on one thread
    bool mProbe = false;       ///< this window times the mode not chosen
    bool mChosenSolo = false;  ///< the mode chosen from the last comparison
    int mSteps = 0;
    double mSeconds = 0.0;
    double mSecondsPerStep[2] = {0.0, 0.0};  ///< last measured, team [0] and one thread [1] [s]
    double mBaseline = 0.0;  ///< the chosen mode's seconds per step when it was chosen [s]
    int mWindowsSinceProbe = 0;
    int mProbeEvery = 2;  ///< windows until the next probe (the first window warms the team up)
};

}  // namespace tabletsim
