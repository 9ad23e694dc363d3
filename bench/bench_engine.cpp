// bench/bench_engine.cpp — particle-steps per second of the engine on a dense bed (Google
// Benchmark).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <sys/resource.h>

#include "dense_bed.h"

using namespace tabletsim;

static void BM_DenseBedStep(benchmark::State& bm) {
    const int n = static_cast<int>(bm.range(0));
    const int threads = static_cast<int>(bm.range(1));
    omp_set_num_threads(threads);
    Model model;
    State s;
    bench::makeDenseBed(n, model, s);
    Workspace ws;
    initialize(model, s, ws);
    for (int k = 0; k < 300; ++k) step(model, s, ws);  // let the lattice relax into contact
    long touching = 0;
    for (std::uint8_t t : ws.pairTouching) touching += t;
    for (auto _ : bm) step(model, s, ws);
    bm.counters["particle_steps_per_s"] =
        benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
    bm.counters["contacts_per_particle"] = 2.0 * static_cast<double>(touching) / n;
    bm.counters["pairs_per_particle"] = static_cast<double>(s.pairs.size()) / n;
    // Peak resident memory of the whole process per particle: meaningful when one case runs per
    // process (--benchmark_filter), as bench/README.md does it.
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    bm.counters["peak_rss_bytes_per_particle"] = 1024.0 * static_cast<double>(usage.ru_maxrss) / n;
}
BENCHMARK(BM_DenseBedStep)
    ->ArgsProduct({{616, 1000, 10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"N", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->MinTime(2.0);

BENCHMARK_MAIN();
