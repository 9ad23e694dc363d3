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
#include "core/errors.h"
#include "io/run_directory.h"
#include "io/series_table.h"
#include "io/state_file.h"
#include "scenario/parallel_runner.h"

namespace tabletsim {

namespace {

/// The series' packings, each filled once and saved as fill_seed<S>.h5.
std::vector<State> fillPackings(const RunConfig& base, const std::string& dir, int workers,
                                const std::function<void(const std::string&)>& say) {
    std::vector<State> fills(base.series.seeds.size());
    runInParallel(fills.size(), workers, [&](std::size_t k) {
        RunConfig c = base;
        c.seed = base.series.seeds[k];
        c.compression.enabled = false;
        DieSimulation sim(c);
        const FillReport r = sim.fill({});
        fills[k] = sim.state();
        writeStateFile(dir + "/fill_seed" + std::to_string(c.seed) + ".h5", fills[k], c.name);
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "fill seed %llu: %d particles, height %.3f mm, packing %.3f, %.0f s",
                      static_cast<unsigned long long>(c.seed), r.particles, 1e3 * r.bed.fillHeight,
                      r.bed.packingFraction, r.wallTime);
        say(buf);
    });
    return fills;
}

/// One tablet into dir/seed<S>_h<h>mm/ from its packing's fill; its summary.
nlohmann::json pressTablet(const RunConfig& base, const std::string& dir, std::uint64_t seed,
                           double h, const State& fill,
                           const std::function<void(const std::string&)>& say) {
    RunConfig c = base;
    c.seed = seed;
    c.compression.minSeparation = h;
    char sub[64];
    std::snprintf(sub, sizeof sub, "seed%llu_h%.2fmm", static_cast<unsigned long long>(seed),
                  1e3 * h);
    c.name = base.name + "_" + sub;
    const std::string runDir = dir + "/" + sub;
    prepareRunDirectory(runDir, true);
    ProgressLine quiet(true);
    DieRun run(c, runDir, quiet);
    nlohmann::json summary = {{"name", c.name}, {"seed", c.seed}, {"threads", 1}};
    summary.update(run.run({&fill, nullptr, -1}));
    summary["warnings"] = run.warnings();
    writeFileAtomically(runDir + "/config.resolved.toml", resolvedConfigToml(c, run.resolved()));
    writeSummary(runDir, summary);
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s: max force %.2f kN, %d bonds, S_t %.4g N, %.0f s", sub,
                  summary["max_upper_force_press_kN"].get<double>(),
                  summary["bonds_final"].get<int>(), summary["S_t"].get<double>(),
                  summary["compression_wall_time_s"].get<double>());
    say(buf);
    return summary;
}

}  // namespace

int seriesCommand(const RunOptions& o) {
    const RunConfig base = loadConfig(o.configPath);
    if (base.series.seeds.empty() || base.series.thicknesses.empty())
        throw ConfigError(o.configPath +
                          ": [series] needs seeds = [...] and thicknesses = [...]; see "
                          "examples/paper/series.toml");
    const std::string dir = o.outDir.empty() ? "runs/" + base.name : o.outDir;
    prepareRunDirectory(dir, o.overwrite);
    const auto start = std::chrono::steady_clock::now();
    const int workers = std::max(1, omp_get_num_procs());
    std::mutex lock;
    const auto say = [&](const std::string& text) {
        if (o.quiet) return;
        std::lock_guard<std::mutex> guard(lock);
        std::fprintf(stderr, "%s\n", text.c_str());
    };
    const std::vector<State> fills = fillPackings(base, dir, workers, say);
    std::vector<SeriesTablet> tablets;
    std::vector<std::size_t> fillOf;
    for (std::size_t k = 0; k < fills.size(); ++k)
        for (double h : base.series.thicknesses) {
            tablets.push_back({base.series.seeds[k], h, {}});
            fillOf.push_back(k);
        }
    // Thinnest tablets first: they take the most steps, so the tablets left when a core runs out
    // of work are short ones and the other core waits less at the end. Results keep their
    // tablet's place, so the table (and its sums) do not depend on this order.
    std::vector<std::size_t> order(tablets.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return tablets[a].thickness < tablets[b].thickness;
    });
    runInParallel(tablets.size(), workers, [&](std::size_t next) {
        SeriesTablet& t = tablets[order[next]];
        t.summary = pressTablet(base, dir, t.seed, t.thickness, fills[fillOf[order[next]]], say);
    });
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string md = writeSeriesTable(dir, base, tablets, wall, workers);
    if (!o.quiet)
        std::printf("%s\n  %s/series_table.md, series_table.csv\n", md.c_str(),
                    std::filesystem::absolute(dir).c_str());
    return kExitOk;
}

}  // namespace tabletsim
