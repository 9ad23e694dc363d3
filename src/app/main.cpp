// app/main.cpp — tabletsim command line: parse arguments, run a command, map errors to exit codes.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "app/commands.h"
#include "core/errors.h"
#include "core/heap.h"

int main(int argc, char** argv) {
    using namespace tabletsim;
    keepFreedBlocksInTheHeap();
    CLI::App app{"tabletsim — DEM simulation of pharmaceutical tablet compaction"};
    app.require_subcommand(1);

    RunOptions run;
    CLI::App* runCmd = app.add_subcommand(
        "run", "fill the die and compress (default: the paper's 3.17 mm tablet)");
    runCmd->add_option("config", run.configPath, "TOML config (default: built-in paper tablet)");
    runCmd->add_option("--out", run.outDir, "run directory (default: runs/<name>/)");
    runCmd->add_flag("--overwrite", run.overwrite,
                     "replace tabletsim's outputs in a non-empty run directory");
    runCmd->add_flag("--quiet", run.quiet, "no progress line");
    runCmd->add_option("--threads", run.threads, "OpenMP threads (results do not depend on it)");
    runCmd->add_option("--from-fill", run.fromFill,
                       "start from a saved fill (fill_state.h5 of an earlier run)");
    runCmd
        ->add_option("--stop-after-step", run.stopAfterStep,
                     "testing: stop as on SIGTERM when the step counter reaches N")
        ->group("");

    std::string reportDir, measuredCurve;
    CLI::App* reportCmd = app.add_subcommand(
        "report", "report.html and report.md for a run or series directory (viz/report.py)");
    reportCmd->add_option("directory", reportDir, "run or series directory")->required();
    reportCmd->add_option("--measured-curve", measuredCurve,
                          "press curve CSV (punch_position_mm, force_kN) shown with the run");

    RunOptions resume;
    CLI::App* resumeCmd = app.add_subcommand(
        "resume", "continue an interrupted run from its checkpoint.h5 (bitwise the same result)");
    resumeCmd->add_option("run_dir", resume.outDir, "the run directory")->required();
    resumeCmd->add_flag("--quiet", resume.quiet, "no progress line");
    resumeCmd->add_option("--threads", resume.threads,
                          "OpenMP threads (results do not depend on it)");
    resumeCmd
        ->add_option("--stop-after-step", resume.stopAfterStep,
                     "testing: stop as on SIGTERM when the step counter reaches N")
        ->group("");

    RunOptions ser;
    CLI::App* serCmd =
        app.add_subcommand("series", "packings × thicknesses, table like the paper's Table III");
    serCmd->add_option("config", ser.configPath, "TOML config with a [series] table")->required();
    serCmd->add_option("--out", ser.outDir, "series directory (default: runs/<name>/)");
    serCmd->add_flag("--overwrite", ser.overwrite,
                     "replace tabletsim's outputs in a non-empty directory");
    serCmd->add_flag("--quiet", ser.quiet, "no progress lines");

    CalibrateOptions cal;
    CLI::App* calCmd =
        app.add_subcommand("calibrate", "fit Eq. 1 (k, a, A) to measured max force vs thickness");
    calCmd->add_option("config", cal.configPath, "TOML config of the case (die, particles, fill)")
        ->required();
    calCmd
        ->add_option("--measured", cal.measuredPath, "CSV with columns thickness_mm, max_force_kN")
        ->required();
    calCmd->add_option("--from-fill", cal.fromFill,
                       "fill_state.h5 to compress (default: fill first)");
    calCmd->add_option("--out", cal.outDir, "output directory (default: runs/<name>_calibration/)");
    calCmd
        ->add_option("--a", cal.gridA,
                     "exponential rates a to try, 1/m (default 12000 20000 30000 45000)")
        ->delimiter(',');
    calCmd
        ->add_option("--share", cal.gridShare,
                     "exponential shares A·a/k at first touch to try (default 0.3 3 30)")
        ->delimiter(',');
    calCmd->add_option("--jobs", cal.jobs, "trials run at once (default: one per core)");
    calCmd->add_flag("--quiet", cal.quiet, "no progress lines");

    std::string checkPath;
    CLI::App* checkCmd = app.add_subcommand("check", "validate a config and list every problem");
    checkCmd->add_option("config", checkPath, "TOML config")->required();

    CLI::App* referenceCmd = app.add_subcommand(
        "config-reference", "print every config key (default, unit, range, meaning) as Markdown");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? kExitOk : kExitConfig;
    }
    try {
        if (*runCmd) return runCommand(run);
        if (*resumeCmd) return resumeCommand(resume);
        if (*reportCmd) return reportCommand(reportDir, measuredCurve);
        if (*checkCmd) return checkCommand(checkPath);
        if (*referenceCmd) return configReferenceCommand();
        if (*calCmd) return calibrateCommand(cal);
        if (*serCmd) return seriesCommand(ser);
    } catch (const Diverged& e) {
        std::fprintf(stderr, "\nerror: the run diverged: %s\n", e.what());
        return kExitDiverged;
    } catch (const Interrupted& e) {
        std::fprintf(stderr, "\ninterrupted: %s\n", e.what());
        return kExitInterrupted;
    } catch (const ConfigError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return kExitConfig;
    } catch (const ModelError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return kExitConfig;
    } catch (const IoError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return kExitIo;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "internal error: %s\n", e.what());
        return kExitInternal;
    }
    return kExitInternal;
}
