// scenario/parallel_runner.cpp — a fixed pool of worker threads taking jobs in order.
#include "scenario/parallel_runner.h"

#include <omp.h>

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace tabletsim {

void runInParallel(std::size_t count, int workers, const std::function<void(std::size_t)>& job) {
    std::mutex lock;
    std::size_t next = 0;
    std::exception_ptr failure;
    auto work = [&] {
        omp_set_num_threads(1);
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

}  // namespace tabletsim
