// bench/bench_engine.cpp — particle-steps per second of the engine on a dense bed (Google
// Benchmark).
#include <benchmark/benchmark.h>
#include <omp.h>
#include <sys/resource.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "dense_bed.h"

using namespace tabletsim;

/// How the beds' pellets are numbered: TABLETSIM_BENCH_IDS=rows (the default) or z-curve.
static bench::BedIds bedIds() {
    const char* value = std::getenv("TABLETSIM_BENCH_IDS");
    if (value == nullptr || std::string(value) == "rows") return bench::BedIds::kLatticeRows;
    if (std::string(value) == "z-curve") return bench::BedIds::kZCurve;
    std::fprintf(stderr,
                 "bench_engine: TABLETSIM_BENCH_IDS=%s is not a numbering; expected rows (the "
                 "lattice's rows, the default) or z-curve (the engine's Z-order curve); unset it "
                 "or pick one of them\n",
                 value);
    std::exit(2);
}

/// Steps of the relaxed bed of N pellets on the given threads, timed in its window (dense_bed.h):
/// after kWindow timed steps the bed is built and relaxed again, off the clock.
static void BM_DenseBedStep(benchmark::State& bm) {
    const int n = static_cast<int>(bm.range(0));
    const int threads = static_cast<int>(bm.range(1));
    omp_set_num_threads(threads);
    Model model;
    State s;
    Workspace ws;
    bench::relaxedBed(n, bedIds(), model, s, ws);
    long touching = 0;
    for (std::uint8_t t : ws.forces.pairTouching) touching += t;
    int stepsInWindow = 0;
    for (auto _ : bm) {
        if (stepsInWindow == bench::kWindow) {
            bm.PauseTiming();
            bench::relaxedBed(n, bedIds(), model, s, ws);
            stepsInWindow = 0;
            bm.ResumeTiming();
        }
        step(model, s, ws);
        ++stepsInWindow;
    }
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
