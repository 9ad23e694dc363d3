// scenario/parallel_runner.cpp — a fixed pool of worker threads taking jobs in order.
#include "scenario/parallel_runner.h"

#include <omp.h>

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>

namespace tabletsim {

void runInParallel(std::size_t count, int workers, const std::function<void(std::size_t)>& job,
                   int threadsPerJob) {
    std::mutex lock;
    std::size_t next = 0;
    std::exception_ptr failure;
    auto work = [&] {
        omp_set_num_threads(std::max(1, threadsPerJob));
        for (;;) {
            std::size_t j;
            {
                std::lock_guard<std::mutex> guard(lock);
                if (next >= count || failure) return;
                j = next++;
            }
            try {
                job(j);
            } catch (...) {
                std::lock_guard<std::mutex> guard(lock);
                if (!failure) failure = std::current_exception();
            }
        }
    };
    std::vector<std::thread> threads;
    for (int w = 0; w < std::max(1, workers); ++w) threads.emplace_back(work);
    for (std::thread& t : threads) t.join();
    if (failure) std::rethrow_exception(failure);
}

JobSharing shareAmongThreads(int workers, int threadsPerJob) {
    return [workers, threadsPerJob](std::size_t count,
                                    const std::function<std::string(std::size_t)>& job) {
        JobResults r;
        r.output.resize(count);
        r.rank.assign(count, 0);
        r.atOnce = std::max(1, workers);
        runInParallel(
            count, workers, [&](std::size_t j) { r.output[j] = job(j); }, threadsPerJob);
        return r;
    };
}

}  // namespace tabletsim
