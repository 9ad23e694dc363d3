// app/series_command.cpp — `tabletsim series`: one fill per packing, every tablet from its
// packing's fill, a run directory each, and the series' table.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <numeric>

#include "app/commands.h"
#include "app/die_run.h"
#include "app/ranks.h"
#include "app/stop_signal.h"
#include "core/errors.h"
#include "io/checkpoint.h"
#include "io/run_directory.h"
#include "io/series_table.h"
#include "io/state_file.h"
#include "scenario/parallel_runner.h"

namespace tabletsim {

namespace {

/// The series' config as it ran, kept in its directory for `series --resume`.
constexpr const char* kSeriesConfigFile = "config.resolved.toml";

/// The first byte of a tablet's result: pressed now, or finished before a resume.
constexpr char kRun = 'R', kKept = 'K';

std::string fillPath(const std::string& dir, std::uint64_t seed) {
    return dir + "/fill_seed" + std::to_string(seed) + ".h5";
}

/// Packing k filled into fill_seed<S>.h5 (kept as it is when a resumed series has it already).
void fillPacking(const RunConfig& base, const std::string& dir, std::size_t k, bool resuming,
                 const std::function<void(const std::string&)>& say) {
    RunConfig c = base;
    c.seed = base.series.seeds[k];
    if (resuming && std::filesystem::exists(fillPath(dir, c.seed))) return;
    c.compression.enabled = false;
    DieSimulation sim(c);
    const FillReport r = sim.fill({});
    writeStateFile(fillPath(dir, c.seed), sim.state(), c.name);
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "fill seed %llu: %d particles, height %.3f mm, packing %.3f, %.0f s",
                  static_cast<unsigned long long>(c.seed), r.particles, 1e3 * r.bed.fillHeight,
                  r.bed.packingFraction, r.wallTime);
    say(buf);
}

/// `work()`, its errors prefixed with the tablet `name` (their type, so the exit code, kept): in a
/// series of many tablets a refused or diverged one must say which it is.
template <class Work>
auto namingTablet(const std::string& name, Work&& work) {
    try {
        return work();
    } catch (const ConfigError& e) {
        throw ConfigError(name + ": " + e.what());
    } catch (const ModelError& e) {
        throw ModelError(name + ": " + e.what());
    } catch (const Diverged& e) {
        throw Diverged(name + ": " + e.what());
    } catch (const IoError& e) {
        throw IoError(name + ": " + e.what());
    }
}

/// One tablet into dir/seed<S>_h<h>mm/ from its packing's fill; its summary.json's text. When
/// resuming, a tablet with a summary.json is finished and kept, and one with a checkpoint short
/// of the end continues from it (bitwise the run that never stopped); any other starts afresh.
std::string pressTablet(const RunConfig& base, const std::string& dir, std::uint64_t seed, double h,
                        bool resuming, const std::function<void(const std::string&)>& say) {
    RunConfig c = base;
    c.seed = seed;
    c.compression.minSeparation = h;
    char sub[64];
    std::snprintf(sub, sizeof sub, "seed%llu_h%.2fmm", static_cast<unsigned long long>(seed),
                  1e3 * h);
    c.name = base.name + "_" + sub;
    const std::string runDir = dir + "/" + sub;
    if (resuming && std::filesystem::exists(runDir + "/summary.json"))
        return kKept + readTextFile(runDir + "/summary.json");
    std::unique_ptr<Checkpoint> resume;
    if (resuming && std::filesystem::exists(runDir + "/checkpoint.h5")) {
        resume = std::make_unique<Checkpoint>(readCheckpoint(runDir + "/checkpoint.h5"));
        if (resume->phase == RunPhase::kDone) resume.reset();
    }
    if (resume) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "%s: continues from its checkpoint at t = %.6f s", sub,
                      resume->state.time);
        say(buf);
    }
    const RunDirectory tabletDir(runDir,
                                 resume ? DirectoryUse::kContinue : DirectoryUse::kOverwrite);
    // (a checkpoint holds the state itself: the fill is read only for a tablet that starts)
    const std::unique_ptr<State> fill =
        resume ? nullptr : std::make_unique<State>(readStateFile(fillPath(dir, seed)));
    ProgressLine quiet(true);
    DieRun run(c, runDir, quiet);
    nlohmann::json summary = {
        {"name", c.name}, {"seed", c.seed}, {"threads", omp_get_max_threads()}};
    summary.update(namingTablet(sub, [&] {
        return run.run({fill.get(), resume.get(), -1, fillPath(dir, seed), sub});
    }));
    summary["warnings"] = run.warnings();
    summary["status"] = "finished";
    writeFileAtomically(runDir + "/config.resolved.toml", resolvedConfigToml(c, run.resolved()));
    writeSummary(runDir, summary);
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s: max force %.2f kN, %d bonds, S_t %.4g N, %.0f s", sub,
                  summary["max_upper_force_press_kN"].get<double>(),
                  summary["bonds_final"].get<int>(), summary["S_t"].get<double>(),
                  summary["compression_wall_time_s"].get<double>());
    say(buf);
    return kRun + summary.dump();
}

/// The series' config: the one given, or (resuming) the copy the series keeps in its directory.
std::string seriesConfigPath(const RunOptions& o) {
    return o.resumeDir.empty() ? o.configPath : o.resumeDir + "/" + kSeriesConfigFile;
}

RunConfig seriesConfig(const RunOptions& o) {
    if (o.resumeDir.empty()) return loadConfig(o.configPath);
    if (!o.configPath.empty())
        throw ConfigError("series: both a config (" + o.configPath + ") and --resume " +
                          o.resumeDir +
                          " given; a resumed series runs with the config in its directory, so "
                          "give only --resume DIR");
    const std::string kept = seriesConfigPath(o);
    if (!std::filesystem::exists(kept))
        throw ConfigError("series --resume " + o.resumeDir + ": no " + kSeriesConfigFile +
                          " there; is it a directory written by tabletsim series?");
    return loadConfig(kept);
}

}  // namespace

int seriesCommand(const RunOptions& o, const Ranks& ranks) {
    const RunConfig base = seriesConfig(o);
    if (base.series.seeds.empty() || base.series.thicknesses.empty())
        throw ConfigError(seriesConfigPath(o) +
                          ": [series] needs seeds = [...] and thicknesses = [...]; see "
                          "examples/paper/series.toml");
    const bool resuming = !o.resumeDir.empty();
    const std::string dir = resuming ? resolveRunDirectory(o.resumeDir, "--resume")
                                     : outputDirectory(o.outDir, "runs/" + base.name);
    const DirectoryUse use = resuming      ? DirectoryUse::kContinue
                             : o.overwrite ? DirectoryUse::kOverwrite
                                           : DirectoryUse::kNew;
    std::unique_ptr<RunDirectory> seriesDir;
    ranks.onRankZero([&] {
        seriesDir = std::make_unique<RunDirectory>(dir, use);
        if (resuming) return;
        writeFileAtomically(dir + "/" + kSeriesConfigFile,
                            "# The series as it runs; tabletsim series --resume reads it.\n" +
                                configToml(base, true));
    });
    // Rank 0 holds the lock; the other ranks add the fills they write to its manifest.
    if (!seriesDir) seriesDir = std::make_unique<RunDirectory>(dir, DirectoryUse::kJoin);
    const auto start = std::chrono::steady_clock::now();
    const int threadsPerTablet = std::max(1, o.threads);
    const int localWorkers = std::max(1, omp_get_num_procs() / threadsPerTablet);
    const JobSharing share = ranks.sharing(localWorkers, threadsPerTablet);
    std::mutex lock;
    const auto say = [&](const std::string& text) {
        if (o.quiet) return;
        std::lock_guard<std::mutex> guard(lock);
        std::fprintf(stderr, "%s\n", text.c_str());
    };
    StopOnSignal stopOnSignal;
    std::vector<SeriesTablet> tablets;
    for (std::uint64_t seed : base.series.seeds)
        for (double h : base.series.thicknesses) tablets.push_back({seed, h, {}});
    // Thinnest tablets first: they take the most steps, so the tablets left when a core runs out
    // of work are short ones and the other core waits less at the end. Results keep their
    // tablet's place, so the table (and its sums) do not depend on this order.
    std::vector<std::size_t> order(tablets.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return tablets[a].thickness < tablets[b].thickness;
    });
    JobResults done;
    try {
        share(base.series.seeds.size(), [&](std::size_t k) {
            fillPacking(base, dir, k, resuming, say);
            return std::string();
        });
        done = share(tablets.size(), [&](std::size_t j) {
            const SeriesTablet& t = tablets[order[j]];
            return pressTablet(base, dir, t.seed, t.thickness, resuming, say);
        });
    } catch (const Interrupted&) {
        throw Interrupted(
            "the series stopped; each tablet running wrote its checkpoint. Continue "
            "it with: tabletsim series --resume " +
            dir);
    }
    std::vector<int> perRank(static_cast<std::size_t>(done.ranks), 0);
    int kept = 0;
    for (std::size_t j = 0; j < order.size(); ++j) {
        const std::string& result = done.output[j];
        tablets[order[j]].summary = nlohmann::json::parse(result.substr(1));
        if (result.front() == kKept)
            ++kept;
        else
            ++perRank[static_cast<std::size_t>(done.rank[j])];
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ranks.onRankZero([&] {
        const std::string md = writeSeriesTable(dir, base, tablets, wall, done.atOnce);
        writeFileAtomically(dir + "/series_summary.json",
                            nlohmann::json{{"ranks", done.ranks},
                                           {"resumed", resuming},
                                           {"threads_per_tablet", threadsPerTablet},
                                           {"tablets", tablets.size()},
                                           {"tablets_kept", kept},
                                           {"wall_time_s", wall},
                                           {"tablets_per_rank", perRank}}
                                    .dump(2) +
                                "\n");
        if (!o.quiet)
            std::printf("%s\n  %s/series_table.md, series_table.csv, series_summary.json\n",
                        md.c_str(), std::filesystem::absolute(dir).c_str());
    });
    return kExitOk;
}

}  // namespace tabletsim
