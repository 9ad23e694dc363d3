// app/ranks.h — the MPI ranks of one study (`mpirun -n P tabletsim series|calibrate`): the study's
// tablets handed out to ranks as they become free, rank 0 writing the shared files.
#pragma once

#include <functional>
#include <string>

#include "scenario/parallel_runner.h"

namespace tabletsim {

/// This process's place among the ranks of an MPI launch. MPI is initialized for the object's
/// lifetime only when the build has MPI and an MPI launcher started the process; otherwise the
/// process is the one rank of its study and nothing touches MPI.
class Ranks {
  public:
    Ranks(int& argc, char**& argv);
    /// Waits for every rank, then finalizes MPI.
    ~Ranks();
    Ranks(const Ranks&) = delete;
    Ranks& operator=(const Ranks&) = delete;

    int rank() const { return mRank; }
    int size() const { return mSize; }

    /// Jobs shared by the ranks: rank 0 hands the next one to each rank that asks (and runs jobs
    /// itself between answering), each rank runs one at a time on `threadsPerJob` OpenMP threads;
    /// every rank returns every result. With one rank, `localWorkers` jobs at a time on this
    /// process's threads. A job's error stops the handing out; once every rank has stopped, each
    /// throws it (as the error type of its exit code).
    JobSharing sharing(int localWorkers, int threadsPerJob) const;

    /// Runs `action` on rank 0 only (creating the study's directory, writing its tables); an error
    /// there is thrown on every rank, so no rank waits for one that has stopped.
    void onRankZero(const std::function<void()>& action) const;

  private:
    int mRank = 0;
    int mSize = 1;
    bool mLaunched = false;  ///< started by an MPI launcher (even as its only rank)
    bool mInitialized = false;
};

}  // namespace tabletsim
