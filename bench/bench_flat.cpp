// bench/bench_flat.cpp — the cost per particle-step across bed sizes, the sizes' timings
// interleaved in one process so that the machine's drift falls on all of them alike.
//
//   bench_flat [--sizes 1000,10000,100000,1000000] [--rounds 8] [--threads T]
//
// Every size's bed (bench_engine's: dense_bed.h, relaxed by kRelaxSteps steps) is built first and
// held in memory. Each round then steps every bed in turn: a few untimed steps that bring a small
// bed back into the caches the others' steps evicted it from, then timed steps. A round takes a
// fraction of a second per size, while this machine's speed drifts by tens of per cent over
// seconds to minutes, so the sizes' timings in one round see the same machine. All timed and
// untimed steps of a bed stay within its window (steps kRelaxSteps … kRelaxSteps + kWindow − 1),
// as bench_engine's do. Prints one line per round and a summary: per size the cost per
// particle-step (the median of the rounds, and the mean), per pair-step, and over the first
// size's: round by round (median, least, largest) and from the means. A round whose timed steps
// include a rebuild of the pair list runs slower, and the small beds' rounds hold more steps,
// so the medians compare the sizes' steps between rebuilds; the means include the rebuilds that
// fell in the timed steps. The heap keeps freed blocks, as in tabletsim (core/heap.h).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/heap.h"
#include "dense_bed.h"

using namespace tabletsim;

namespace {

struct Options {
    std::vector<int> sizes{1000, 10000, 100000, 1000000};
    int rounds = 8;
    int threads = 1;
};

/// One bed held for the rounds, and what its timed steps took.
struct Bed {
    int n = 0;
    int timedSteps = 0;   // per round
    int warmupSteps = 0;  // per round, before the timed ones
    Model model;
    State state;
    Workspace ws;
    std::vector<double> nsPerParticleStep;  // one per round
    double pairStepsTimed = 0.0;            // pairs listed, summed over the timed steps
    double seconds = 0.0;                   // over all timed steps
    long stepsTimed = 0;
    long rebuildsTimed = 0;
};

[[noreturn]] void badOption(const std::string& key, const std::string& value,
                            const std::string& expected) {
    std::fprintf(stderr,
                 "bench_flat: %s %s is not valid; expected %s. Usage: bench_flat [--sizes "
                 "1000,10000,100000,1000000] [--rounds 8] [--threads 1]\n",
                 key.c_str(), value.c_str(), expected.c_str());
    std::exit(2);
}

/// A whole number from `value` of at least `least`, or the option's error.
int wholeNumber(const std::string& key, const std::string& value, int least,
                const std::string& expected) {
    std::size_t used = 0;
    long v = 0;
    try {
        v = std::stol(value, &used);
    } catch (const std::exception&) {
        badOption(key, value, expected);
    }
    if (used != value.size() || v < least || v > 100000000) badOption(key, value, expected);
    return static_cast<int>(v);
}

Options parse(int argc, char** argv) {
    Options o;
    for (int k = 1; k < argc; k += 2) {
        const std::string key = argv[k];
        if (k + 1 >= argc) badOption(key, "(missing)", "a value after it");
        const std::string value = argv[k + 1];
        if (key == "--sizes") {
            o.sizes.clear();
            std::stringstream list(value);
            for (std::string item; std::getline(list, item, ',');)
                o.sizes.push_back(wholeNumber(
                    key, item, 100, "a comma-separated list of bed sizes, each ≥ 100 pellets"));
            if (o.sizes.empty()) badOption(key, value, "at least one bed size");
        } else if (key == "--rounds") {
            o.rounds = wholeNumber(key, value, 1, "a number of rounds ≥ 1");
        } else if (key == "--threads") {
            o.threads = wholeNumber(key, value, 1, "a number of threads ≥ 1");
        } else {
            badOption(key, value, "one of --sizes, --rounds, --threads");
        }
    }
    return o;
}

/// Timed steps per round: about 2·10⁶ particle-steps, from 1 to 20; untimed ones before them: a
/// quarter as many, at least one. The rounds, and one untimed round before them (the process's
/// first steps on each bed run slower), must fit the window.
void plan(Bed& bed, int timedRounds) {
    const int rounds = timedRounds + 1;
    bed.timedSteps = std::clamp(2000000 / bed.n, 1, 20);
    bed.warmupSteps = std::max(1, bed.timedSteps / 4);
    const int perRound = bed.timedSteps + bed.warmupSteps;
    if (perRound * rounds > bench::kWindow) {
        bed.timedSteps = std::max(1, bench::kWindow / rounds * 4 / 5);
        bed.warmupSteps = std::max(1, bench::kWindow / rounds - bed.timedSteps);
    }
    if ((bed.timedSteps + bed.warmupSteps) * rounds > bench::kWindow)
        badOption("--rounds", std::to_string(timedRounds),
                  "at most " + std::to_string(bench::kWindow / 2 - 1) +
                      " (every round takes at least two steps of each bed's " +
                      std::to_string(bench::kWindow) + "-step window)");
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    keepFreedBlocksInTheHeap();  // (as tabletsim's main does)
    omp_set_num_threads(o.threads);
    std::vector<std::unique_ptr<Bed>> beds;
    for (int n : o.sizes) {
        auto bed = std::make_unique<Bed>();
        bed->n = n;
        plan(*bed, o.rounds);
        const auto t0 = std::chrono::steady_clock::now();
        bench::relaxedBed(n, bench::BedIds::kLatticeRows, bed->model, bed->state, bed->ws);
        const double built =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::printf("bed N=%d built and relaxed in %.1f s; per round %d untimed + %d timed steps\n",
                    n, built, bed->warmupSteps, bed->timedSteps);
        std::fflush(stdout);
        beds.push_back(std::move(bed));
    }
    std::printf("round  ns per particle-step:");
    for (const auto& bed : beds) std::printf("  N=%d", bed->n);
    std::printf("\n");
    for (int round = 0; round <= o.rounds; ++round) {
        const bool timed = round > 0;  // (round 0 warms up, untimed)
        std::printf(timed ? "%5d " : "%5d  (untimed)", round);
        for (auto& bed : beds) {
            if (!timed) {
                for (int k = 0; k < bed->warmupSteps + bed->timedSteps; ++k)
                    step(bed->model, bed->state, bed->ws);
                continue;
            }
            for (int k = 0; k < bed->warmupSteps; ++k) step(bed->model, bed->state, bed->ws);
            const long rebuildsBefore = bed->state.neighborBuilds;
            double pairSteps = 0.0;
            const auto t0 = std::chrono::steady_clock::now();
            for (int k = 0; k < bed->timedSteps; ++k) {
                pairSteps += bed->state.pairs.size();
                step(bed->model, bed->state, bed->ws);
            }
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            bed->seconds += seconds;
            bed->stepsTimed += bed->timedSteps;
            bed->pairStepsTimed += pairSteps;
            bed->rebuildsTimed += bed->state.neighborBuilds - rebuildsBefore;
            bed->nsPerParticleStep.push_back(1e9 * seconds / (double(bed->n) * bed->timedSteps));
            std::printf(" %9.1f", bed->nsPerParticleStep.back());
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    const Bed& first = *beds.front();
    const double firstMean = 1e9 * first.seconds / (double(first.n) * first.stepsTimed);
    std::printf("\nsummary (%d rounds, %d thread%s)\n", o.rounds, o.threads,
                o.threads > 1 ? "s" : "");
    std::printf(
        "N, ns per particle-step (median of rounds, mean), ns per pair-step (mean), pairs "
        "per pellet, rebuilds in the timed steps, cost over N=%d's (median of the rounds' "
        "ratios, least, largest, ratio of the means)\n",
        first.n);
    for (const auto& bed : beds) {
        const double mean = 1e9 * bed->seconds / (double(bed->n) * bed->stepsTimed);
        const double perPair = 1e9 * bed->seconds / bed->pairStepsTimed;
        std::vector<double> ratio(o.rounds);
        for (int r = 0; r < o.rounds; ++r)
            ratio[r] = bed->nsPerParticleStep[r] / first.nsPerParticleStep[r];
        std::printf("%d, %.1f, %.1f, %.2f, %.2f, %ld of %ld, %.3f, %.3f, %.3f, %.3f\n", bed->n,
                    median(bed->nsPerParticleStep), mean, perPair,
                    bed->pairStepsTimed / (double(bed->n) * bed->stepsTimed), bed->rebuildsTimed,
                    bed->stepsTimed, median(ratio), *std::min_element(ratio.begin(), ratio.end()),
                    *std::max_element(ratio.begin(), ratio.end()), mean / firstMean);
    }
    return 0;
}
