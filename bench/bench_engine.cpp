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

/// Steps the lattice takes to relax into contact before the timed ones begin.
constexpr int kRelaxSteps = 300;
/// The timed steps are steps kRelaxSteps … kRelaxSteps + kWindow − 1 of the bed, whatever N: the
/// pressed lattice keeps expanding and settling for thousands of steps (at 1000 pellets, 2.4
/// pairs per pellet after 33 000 steps against 3.0 after 12 000), so a case that runs more
/// steps because it is faster must not run them on a looser bed. After kWindow steps the bed is
/// built and relaxed again, off the clock.
constexpr int kWindow = 200;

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

/// The bed of n pellets, relaxed by kRelaxSteps steps.
static void relaxedBed(int n, Model& model, State& s, Workspace& ws) {
    s = State{};  // (the old state freed first: peak RSS counts one bed)
    ws = Workspace{};
    model = Model{};
    bench::makeDenseBed(n, model, s, /*seed=*/1, bedIds());
    initialize(model, s, ws);
    for (int k = 0; k < kRelaxSteps; ++k) step(model, s, ws);
}

static void BM_DenseBedStep(benchmark::State& bm) {
    const int n = static_cast<int>(bm.range(0));
    const int threads = static_cast<int>(bm.range(1));
    omp_set_num_threads(threads);
    Model model;
    State s;
    Workspace ws;
    relaxedBed(n, model, s, ws);
    long touching = 0;
    for (std::uint8_t t : ws.pairTouching) touching += t;
    int stepsInWindow = 0;
    for (auto _ : bm) {
        if (stepsInWindow == kWindow) {
            bm.PauseTiming();
            relaxedBed(n, model, s, ws);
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
