// app/run_command.cpp — `tabletsim run` and `tabletsim resume`: a run directory from a config, or
// continued from its checkpoint.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/commands.h"
#include "app/die_run.h"
#include "app/free_case.h"
#include "app/stop_signal.h"
#include "core/errors.h"
#include "io/run_directory.h"
#include "io/state_file.h"
#include "io/summary.h"

namespace tabletsim {

namespace {

RunConfig loadOrDefault(const std::string& path) {
    if (path.empty()) {
        RunConfig c;
        auto problems = validate(c);
        if (!problems.empty()) throw ConfigProblems("built-in default", problems);
        return c;
    }
    return loadConfig(path);
}

void printFinished(const RunConfig& c, const std::string& dir, const nlohmann::json& summary) {
    std::printf("run %s finished: %s\n", c.name.c_str(), std::filesystem::absolute(dir).c_str());
    std::printf(
        "  summary.json, config.resolved.toml%s%s\n",
        c.scenario == Scenario::kDie && c.compression.enabled ? ", series.csv, series.h5" : "",
        c.output.frames ? ", particles.pvd and walls.pvd (open in ParaView)" : "");
    if (summary.contains("max_upper_force_N"))
        std::printf(
            "  max upper punch force %.3f N (%.2f kN press-equivalent), %d bonds at the end, "
            "S_t = %.4g N\n",
            summary["max_upper_force_N"].get<double>(),
            summary["max_upper_force_press_kN"].get<double>(), summary["bonds_final"].get<int>(),
            summary["S_t"].get<double>());
    if (c.scenario == Scenario::kFree) std::printf("  trajectories.csv\n");
}

/// A run in dir from config c: fresh, or continuing a checkpoint. Returns the exit code.
int executeRun(RunConfig c, const std::string& dir, const RunOptions& o, const Checkpoint* resume) {
    if (o.threads >= 0) c.threads = o.threads;
    if (c.threads > 0) omp_set_num_threads(c.threads);
    const auto wallStart = std::chrono::steady_clock::now();
    ProgressLine progress(o.quiet);
    StopOnSignal stopOnSignal;
    nlohmann::json summary = runSummary(c, omp_get_max_threads());
    ResolvedValues resolved;
    std::vector<std::string> warnings;
    // The wall time before a resumed checkpoint [s]: summary.json's counts every part.
    const double wallBefore = resume ? resume->summary.value("wall_time_s", 0.0) : 0.0;
    const auto wallTime = [&] {
        return wallBefore +
               std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    };
    // The config first, so an interrupted fill can be rerun by `tabletsim resume`.
    if (!resume) writeFileAtomically(dir + "/config.resolved.toml", resolvedConfigToml(c, {}));
    try {
        if (c.scenario == Scenario::kFree) {
            summary.update(runFreeCase(c, dir, resume, o.stopAfterStep, progress, resolved));
        } else {
            const std::unique_ptr<State> fill =
                o.fromFill.empty() ? nullptr : std::make_unique<State>(readStateFile(o.fromFill));
            DieRun run(c, dir, progress);
            summary.update(run.run({fill.get(), resume, o.stopAfterStep, o.fromFill}));
            warnings = run.warnings();
            resolved = run.resolved();
        }
    } catch (const Diverged& e) {
        // The record of a run that diverged says so (a stopped or failed run has none: it is
        // to be resumed).
        summary["status"] = "diverged";
        summary["error"] = e.what();
        summary["wall_time_s"] = wallTime();
        writeSummary(dir, summary);
        throw;
    }
    summary["status"] = "finished";
    summary["dt_max_s"] = resolved.maxStep;
    summary["stiffness_factor"] = resolved.stiffnessFactor;
    summary["wall_time_s"] = wallTime();
    summary["warnings"] = warnings;
    writeFileAtomically(dir + "/config.resolved.toml", resolvedConfigToml(c, resolved));
    writeSummary(dir, summary);
    if (!o.quiet) printFinished(c, dir, summary);
    return kExitOk;
}

}  // namespace

int runCommand(const RunOptions& o) {
    const RunConfig c = loadOrDefault(o.configPath);
    const std::string dir = outputDirectory(o.outDir, "runs/" + c.name);
    const RunDirectory runDir(dir, o.overwrite ? DirectoryUse::kOverwrite : DirectoryUse::kNew);
    return executeRun(c, dir, o, nullptr);
}

int resumeCommand(const RunOptions& o) {
    const std::string dir = resolveRunDirectory(o.outDir, "resume");
    const std::string checkpointPath = dir + "/checkpoint.h5";
    if (!std::filesystem::exists(checkpointPath)) {
        // Stopped during the fill (no checkpoint yet): the fill is deterministic, so rerun it.
        const std::string configPath = dir + "/config.resolved.toml";
        if (!std::filesystem::exists(configPath))
            throw ConfigError(dir +
                              ": neither checkpoint.h5 nor config.resolved.toml; is it a "
                              "run directory written by tabletsim run?");
        std::fprintf(stderr,
                     "resume: %s has no checkpoint (stopped during the fill); "
                     "running the case again from its config\n",
                     dir.c_str());
        const RunConfig c = loadConfig(configPath);
        const RunDirectory runDir(dir, DirectoryUse::kOverwrite);
        return executeRun(c, dir, o, nullptr);
    }
    const RunDirectory runDir(dir, DirectoryUse::kContinue);
    const Checkpoint cp = readCheckpoint(checkpointPath);
    if (cp.phase == RunPhase::kDone) {
        std::printf(
            "resume: %s already finished (checkpoint.h5 is at the end of the cycle); "
            "nothing to do\n",
            dir.c_str());
        return kExitOk;
    }
    const RunConfig c = parseConfig(cp.configToml, checkpointPath + " (config)");
    if (!o.quiet)
        std::fprintf(stderr, "resume: %s from the checkpoint at t = %.6f s (%s)\n", dir.c_str(),
                     cp.state.time, phaseName(cp.phase));
    return executeRun(c, dir, o, &cp);
}

}  // namespace tabletsim
