// app/ranks.cpp — MPI ranks sharing a study's jobs: rank 0 hands them out from its main thread
// while a worker thread of its own runs jobs too; results gathered and broadcast at the end.
#include "app/ranks.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "core/errors.h"

#ifdef TABLETSIM_WITH_MPI
#include <mpi.h>
#include <omp.h>
#endif

namespace tabletsim {

namespace {

/// The launchers' environment (OpenMPI's mpirun, PMI and PMIx as Slurm's srun sets them): the
/// number of ranks it started, 0 when no launcher started this process.
int launcherRanks() {
    for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
        if (const char* v = std::getenv(name)) return std::max(1, std::atoi(v));
    return std::getenv("PMIX_RANK") ? 1 : 0;
}

}  // namespace

#ifndef TABLETSIM_WITH_MPI

Ranks::Ranks(int&, char**&) {
    const int launched = launcherRanks();
    mLaunched = launched > 0;
    if (launched > 1)
        throw ConfigError("this tabletsim was built without MPI, but an MPI launcher started " +
                          std::to_string(launched) +
                          " copies of it, which would each run the whole study into the same "
                          "directory; run it without mpirun, or install libopenmpi-dev and "
                          "rebuild (scripts/setup)");
}

Ranks::~Ranks() = default;

JobSharing Ranks::sharing(int localWorkers, int threadsPerJob) const {
    return shareAmongThreads(mLaunched ? 1 : localWorkers, threadsPerJob);
}

void Ranks::onRankZero(const std::function<void()>& action) const {
    action();
}

#else

namespace {

constexpr int kTagRequest = 1;  // rank → 0: the last job's result (if any), asking for the next
constexpr int kTagJob = 2;      // 0 → rank: the next job, or −1 for none

/// Sleeps between polls, from 1 ms up to 16 ms while nothing comes: a handed-out job waits a few
/// milliseconds at most, and a waiting rank costs ~0.1 % of a core instead of the whole core
/// that MPI's busy-polling blocking calls would take from the tablets beside it.
class Backoff {
  public:
    void sleep() {
        std::this_thread::sleep_for(std::chrono::milliseconds(mMs));
        mMs = std::min(mMs * 2, 16);
    }
    void reset() { mMs = 1; }

  private:
    int mMs = 1;
};

/// Waits for a request without busy polling.
void waitIdly(MPI_Request& request) {
    Backoff backoff;
    for (int done = 0;;) {
        MPI_Test(&request, &done, MPI_STATUS_IGNORE);
        if (done) return;
        backoff.sleep();
    }
}

/// Broadcasts rank 0's bytes to every rank.
void broadcast(std::string& bytes) {
    std::int64_t size = static_cast<std::int64_t>(bytes.size());
    MPI_Request request;
    MPI_Ibcast(&size, 1, MPI_INT64_T, 0, MPI_COMM_WORLD, &request);
    waitIdly(request);
    bytes.resize(static_cast<std::size_t>(size));
    MPI_Ibcast(bytes.data(), static_cast<int>(size), MPI_BYTE, 0, MPI_COMM_WORLD, &request);
    waitIdly(request);
}

void put(std::string& out, const void* data, std::size_t n) {
    out.append(static_cast<const char*>(data), n);
}

template <class T>
T take(const std::string& in, std::size_t& at) {
    T v;
    std::memcpy(&v, in.data() + at, sizeof v);
    at += sizeof v;
    return v;
}

/// A job's outcome as it travels: job index, exit code (0: done), result or error message.
std::string outcome(std::int64_t job, std::int32_t code, const std::string& payload) {
    std::string out;
    put(out, &job, sizeof job);
    put(out, &code, sizeof code);
    out += payload;
    return out;
}

/// Rank 0's account of the study: which job is next, what came back, the first error.
class Board {
  public:
    Board(std::size_t count, int ranks) : mCount(count) {
        mResults.output.resize(count);
        mResults.rank.assign(count, 0);
        mResults.ranks = ranks;
    }

    std::optional<std::size_t> next() {
        std::lock_guard<std::mutex> guard(mLock);
        if (mNext >= mCount || mFailureCode != 0) return std::nullopt;
        return mNext++;
    }

    void record(std::size_t job, int rank, int code, std::string payload) {
        std::lock_guard<std::mutex> guard(mLock);
        if (code == 0) {
            mResults.output[job] = std::move(payload);
            mResults.rank[job] = rank;
        } else if (mFailureCode == 0) {
            mFailureCode = code;
            mFailure = std::move(payload);
        }
    }

    /// Everything every rank needs: the first error, then each job's rank and result.
    std::string packed() const {
        std::string out;
        const std::int32_t code = mFailureCode;
        put(out, &code, sizeof code);
        const std::int64_t n = static_cast<std::int64_t>(mFailure.size());
        put(out, &n, sizeof n);
        out += mFailure;
        for (std::size_t j = 0; j < mCount; ++j) {
            const std::int32_t rank = mResults.rank[j];
            const std::int64_t size = static_cast<std::int64_t>(mResults.output[j].size());
            put(out, &rank, sizeof rank);
            put(out, &size, sizeof size);
            out += mResults.output[j];
        }
        return out;
    }

  private:
    std::mutex mLock;
    std::size_t mCount;
    std::size_t mNext = 0;
    JobResults mResults;
    int mFailureCode = 0;
    std::string mFailure;
};

/// Runs one job, turning an error into its exit code and message.
std::pair<int, std::string> attempt(const std::function<std::string(std::size_t)>& job,
                                    std::size_t j) {
    try {
        return {0, job(j)};
    } catch (const std::exception& e) {
        return {exitCodeFor(e), e.what()};
    }
}

/// Rank 0: answers the other ranks' requests on this (the MPI) thread while a worker thread runs
/// jobs from the same board.
std::string handOut(std::size_t count, int ranks, int threadsPerJob,
                    const std::function<std::string(std::size_t)>& job) {
    Board board(count, ranks);
    std::atomic<bool> localDone{false};
    std::thread local([&] {
        omp_set_num_threads(std::max(1, threadsPerJob));
        while (const std::optional<std::size_t> j = board.next()) {
            auto [code, payload] = attempt(job, *j);
            board.record(*j, 0, code, std::move(payload));
        }
        localDone = true;
    });
    Backoff backoff;
    for (int asking = ranks - 1; asking > 0 || !localDone;) {
        int arrived = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &arrived, &status);
        if (!arrived) {
            backoff.sleep();
            continue;
        }
        backoff.reset();
        int size = 0;
        MPI_Get_count(&status, MPI_BYTE, &size);
        std::string message(static_cast<std::size_t>(size), '\0');
        MPI_Recv(message.data(), size, MPI_BYTE, status.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD,
                 MPI_STATUS_IGNORE);
        std::size_t at = 0;
        const auto done = take<std::int64_t>(message, at);
        const auto code = take<std::int32_t>(message, at);
        if (done >= 0)
            board.record(static_cast<std::size_t>(done), status.MPI_SOURCE, code,
                         message.substr(at));
        const std::optional<std::size_t> j = board.next();
        const std::int64_t next = j ? static_cast<std::int64_t>(*j) : -1;
        MPI_Send(&next, 1, MPI_INT64_T, status.MPI_SOURCE, kTagJob, MPI_COMM_WORLD);
        if (next < 0) --asking;
    }
    local.join();
    return board.packed();
}

/// Ranks other than 0: ask for a job, run it, send its result with the next request.
void askForJobs(int threadsPerJob, const std::function<std::string(std::size_t)>& job) {
    omp_set_num_threads(std::max(1, threadsPerJob));
    std::string report = outcome(-1, 0, {});
    for (;;) {
        MPI_Send(report.data(), static_cast<int>(report.size()), MPI_BYTE, 0, kTagRequest,
                 MPI_COMM_WORLD);
        std::int64_t next = -1;
        MPI_Request request;
        MPI_Irecv(&next, 1, MPI_INT64_T, 0, kTagJob, MPI_COMM_WORLD, &request);
        waitIdly(request);
        if (next < 0) return;
        auto [code, payload] = attempt(job, static_cast<std::size_t>(next));
        report = outcome(next, code, payload);
    }
}

}  // namespace

Ranks::Ranks(int& argc, char**& argv) {
    mLaunched = launcherRanks() > 0;
    if (!mLaunched) return;
    int provided = 0;
    MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
    mInitialized = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &mRank);
    MPI_Comm_size(MPI_COMM_WORLD, &mSize);
}

Ranks::~Ranks() {
    if (!mInitialized) return;
    // Every rank leaves together: a launcher ends the whole job as soon as one rank exits with an
    // error code, which would cut off rank 0 before it has printed that error.
    MPI_Request request;
    MPI_Ibarrier(MPI_COMM_WORLD, &request);
    waitIdly(request);
    MPI_Finalize();
}

JobSharing Ranks::sharing(int localWorkers, int threadsPerJob) const {
    if (mSize == 1) return shareAmongThreads(mLaunched ? 1 : localWorkers, threadsPerJob);
    const int rank = mRank, ranks = mSize;
    return [rank, ranks, threadsPerJob](std::size_t count,
                                        const std::function<std::string(std::size_t)>& job) {
        std::string all;
        if (rank == 0)
            all = handOut(count, ranks, threadsPerJob, job);
        else
            askForJobs(threadsPerJob, job);
        broadcast(all);
        std::size_t at = 0;
        const auto code = take<std::int32_t>(all, at);
        const auto failureSize = static_cast<std::size_t>(take<std::int64_t>(all, at));
        if (code != 0) throwWithExitCode(code, all.substr(at, failureSize));
        at += failureSize;
        JobResults results;
        results.ranks = ranks;
        results.atOnce = ranks;  // one job per rank
        for (std::size_t j = 0; j < count; ++j) {
            results.rank.push_back(take<std::int32_t>(all, at));
            const auto size = static_cast<std::size_t>(take<std::int64_t>(all, at));
            results.output.push_back(all.substr(at, size));
            at += size;
        }
        return results;
    };
}

void Ranks::onRankZero(const std::function<void()>& action) const {
    if (mSize == 1) return action();
    std::string outcomeBytes;
    if (mRank == 0) {
        int code = 0;
        std::string message;
        try {
            action();
        } catch (const std::exception& e) {
            code = exitCodeFor(e);
            message = e.what();
        }
        outcomeBytes = outcome(0, code, message);
    }
    broadcast(outcomeBytes);
    std::size_t at = 0;
    take<std::int64_t>(outcomeBytes, at);
    const auto code = take<std::int32_t>(outcomeBytes, at);
    if (code != 0) throwWithExitCode(code, outcomeBytes.substr(at));
}

#endif

}  // namespace tabletsim
