// app/commands.cpp — the CLI's commands: load config, run scenarios, write the run directory.
#include "app/commands.h"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/errors.h"
#include "io/config.h"
#include "io/csv.h"
#include "io/run_directory.h"
#include "io/series_writer.h"
#include "io/state_file.h"
#include "io/vtk_writer.h"
#include "scenario/build.h"
#include "scenario/die.h"
#include "scenario/free_run.h"

namespace tabletsim {

namespace {

/// One progress line on stderr, at most once a second: phase, simulated time, steps/s, ETA.
class ProgressLine {
public:
    explicit ProgressLine(bool quiet) : mQuiet(quiet), mStart(std::chrono::steady_clock::now()) {}
    void operator()(const std::string& phase, double t, double tEnd, std::int64_t steps) {
        if (mQuiet) return;
        const auto now = std::chrono::steady_clock::now();
        if (now - mLast < std::chrono::seconds(1)) return;
        mLast = now;
        const double elapsed = std::chrono::duration<double>(now - mStart).count();
        const double rate = elapsed > 0 ? static_cast<double>(steps) / elapsed : 0.0;
        if (phase == "fill") {
            // The fill ends when the bed settles, which cannot be foreseen: no ETA.
            std::fprintf(stderr, "\r%-9s t = %8.5f s (settling; gives up at %.2f s)  %9.0f steps/s   ",
                         phase.c_str(), t, tEnd, rate);
        } else {
            const double eta = t > 0 ? elapsed * (tEnd - t) / t : 0.0;
            std::fprintf(stderr, "\r%-9s t = %8.5f of %.4f s  %9.0f steps/s  ETA %6.0f s   ", phase.c_str(),
                         t, tEnd, rate, eta);
        }
        std::fflush(stderr);
        mPrinted = true;
    }
    void done() {
        if (mPrinted && !mQuiet) std::fprintf(stderr, "\n");
        mPrinted = false;
    }

private:
    bool mQuiet;
    bool mPrinted = false;
    std::chrono::steady_clock::time_point mStart, mLast{};
};

RunConfig loadOrDefault(const std::string& path) {
    if (path.empty()) {
        RunConfig c;
        auto problems = validate(c);
        if (!problems.empty()) throw ConfigProblems("built-in default", problems);
        return c;
    }
    return loadConfig(path);
}

nlohmann::json fillSummary(const FillReport& r) {
    return {{"n_particles", r.particles},
            {"particles_generated", r.generated},
            {"particles_scraped", r.removed},
            {"fill_height_m", r.bed.fillHeight},
            {"packing_fraction", r.bed.packingFraction},
            {"core_packing_fraction", r.bed.corePackingFraction},
            {"mean_coordination", r.bed.meanCoordination},
            {"mean_wall_coordination", r.bed.meanWallCoordination},
            {"solid_height_m", r.bed.solidHeight},
            {"sphere_volume_m3", r.bed.sphereVolume},
            {"fill_time_s", r.simulatedTime},
            {"fill_steps", r.steps},
            {"fill_wall_time_s", r.wallTime},
            {"bed_above_table", r.bedAboveTable}};
}

nlohmann::json compressionSummary(const CompressionReport& r, double forceScale) {
    const double toKn = 1.0 / forceScale / 1e3;
    return {{"h_min_m", r.minSeparation},
            {"upper_punch_start_m", r.startZ},
            {"max_upper_force_N", r.maxUpperForce},
            {"max_upper_force_press_kN", r.maxUpperForce * toKn},
            {"max_lower_force_N", r.maxLowerForce},
            {"max_lower_force_press_kN", r.maxLowerForce * toKn},
            {"max_die_radial_force_N", r.maxDieRadialForce},
            {"upper_punch_z_at_max_force_m", r.upperZAtMaxForce},
            {"time_of_max_force_s", r.timeOfMaxForce},
            {"bonds_at_max", r.bondsAtMax},
            {"bonds_final", r.bondsFinal},
            {"bonds_formed", r.bondsFormed},
            {"bonds_reformed", r.bondsReformed},
            {"bonds_broken", r.bondsBroken},
            {"S_t", r.strengthFinal},
            {"S_t_at_max", r.strengthAtMax},
            {"release_time_s", r.releaseTime},
            {"compression_time_s", r.simulatedTime},
            {"compression_steps", r.steps},
            {"compression_wall_time_s", r.wallTime},
            {"compression_dt_min_s", r.minStep},
            {"compression_dt_max_s", r.maxStep}};
}

}  // namespace

int checkCommand(const std::string& configPath) {
    const RunConfig c = loadConfig(configPath);
    std::printf("%s: OK (%s scenario, %s unloading)\n", configPath.c_str(),
                c.scenario == Scenario::kDie ? "die" : "free",
                c.unloading == Unloading::kPaper ? "paper" : "plastic");
    return kExitOk;
}

int runCommand(const RunOptions& o) {
    RunConfig c = loadOrDefault(o.configPath);
    if (o.threads >= 0) c.threads = o.threads;
    if (c.threads > 0) omp_set_num_threads(c.threads);
    const std::string dir = o.outDir.empty() ? "runs/" + c.name : o.outDir;
    prepareRunDirectory(dir, o.overwrite);
    const auto wallStart = std::chrono::steady_clock::now();
    ProgressLine progress(o.quiet);
    nlohmann::json summary = {{"name", c.name}, {"seed", c.seed}, {"threads", omp_get_max_threads()},
                              {"scenario", c.scenario == Scenario::kDie ? "die" : "free"},
                              {"unloading", c.unloading == Unloading::kPaper ? "paper" : "plastic"}};
    ResolvedValues resolved;
    std::vector<std::string> warnings;

    if (c.scenario == Scenario::kFree) {
        Model model = buildModel(c);
        State state = buildFreeState(c);
        Workspace ws;
        TrajectoryCsvWriter trajectories(dir + "/trajectories.csv");
        std::unique_ptr<VtkFrameWriter> vtk;
        std::unique_ptr<IntervalSink> vtkEvery;
        std::vector<FrameSink*> sinks{&trajectories};
        if (c.output.frames && c.output.interval > 0.0) {
            vtk = std::make_unique<VtkFrameWriter>(dir, c.name);
            vtkEvery = std::make_unique<IntervalSink>(*vtk, c.output.interval);
            sinks.push_back(vtkEvery.get());
        }
        const FreeRunResult r = runFree(c, model, state, ws, sinks);
        summary["n_particles"] = state.particles.size();
        summary["steps"] = r.steps;
        summary["simulated_time_s"] = r.simulatedTime;
        resolved = {model.timeStep.maxStep, model.timeStep.stiffnessFactor, model.skin};
    } else {
        DieSimulation sim(c);
        std::unique_ptr<VtkFrameWriter> vtk;
        std::vector<FrameSink*> sinks;
        if (c.output.frames) {
            vtk = std::make_unique<VtkFrameWriter>(dir, c.name);
            sinks.push_back(vtk.get());
        }
        const FillReport fill =
            o.fromFill.empty() ? sim.fill(sinks, std::ref(progress)) : sim.adoptFill(readStateFile(o.fromFill));
        progress.done();
        if (o.fromFill.empty()) writeStateFile(dir + "/fill_state.h5", sim.state(), c.name);
        summary["fill_from"] = o.fromFill;
        for (const std::string& w : fill.warnings) {
            warnings.push_back(w);
            std::fprintf(stderr, "warning: %s\n", w.c_str());
        }
        summary.update(fillSummary(fill));
        if (c.compression.enabled) {
            SeriesWriter series(dir, c.output.forceScale, c.name);
            const CompressionReport comp = sim.compress(
                sinks, [&](const SeriesRow& row) { series.add(row); }, std::ref(progress));
            progress.done();
            series.finish();
            summary.update(compressionSummary(comp, c.output.forceScale));
        }
        summary["steps"] = sim.state().steps;
        summary["simulated_time_s"] = sim.state().time;
        resolved = {sim.model().timeStep.maxStep, sim.model().timeStep.stiffnessFactor, sim.model().skin};
    }
    summary["dt_max_s"] = resolved.maxStep;
    summary["stiffness_factor"] = resolved.stiffnessFactor;
    summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    summary["warnings"] = warnings;
    writeFileAtomically(dir + "/config.resolved.toml", resolvedConfigToml(c, resolved));
    writeSummary(dir, summary);
    if (!o.quiet) {
        std::printf("run %s finished: %s\n", c.name.c_str(), std::filesystem::absolute(dir).c_str());
        std::printf("  summary.json, config.resolved.toml%s%s\n",
                    c.scenario == Scenario::kDie && c.compression.enabled ? ", series.csv, series.h5" : "",
                    c.output.frames ? ", particles.pvd and walls.pvd (open in ParaView)" : "");
        if (summary.contains("max_upper_force_N"))
            std::printf("  max upper punch force %.3f N (%.2f kN press-equivalent), %d bonds at the end, S_t = %.4g N\n",
                        summary["max_upper_force_N"].get<double>(), summary["max_upper_force_press_kN"].get<double>(),
                        summary["bonds_final"].get<int>(), summary["S_t"].get<double>());
        if (c.scenario == Scenario::kFree) std::printf("  trajectories.csv\n");
    }
    return kExitOk;
}

}  // namespace tabletsim
