// app/main.cpp — tabletsim command line: parse arguments, run a command, map errors to exit codes.
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "app/commands.h"
#include "app/ranks.h"
#include "core/errors.h"
#include "core/heap.h"
#include "core/machine.h"

namespace {

using namespace tabletsim;

/// --threads N: a whole number from 1 to 4 × the cores (a larger team only waits for itself; a
/// huge one would not even start).
CLI::Validator threadCount() {
    const int cores = coreCount();
    const int most = mostThreads();
    return CLI::Validator(
        [cores, most](std::string& given) -> std::string {
            std::size_t used = 0;
            long value = 0;
            try {
                value = std::stol(given, &used);
            } catch (const std::exception&) {
                used = 0;
            }
            if (used == given.size() && value >= 1 && value <= most) return {};
            return "--threads " + given + ": expected a whole number from 1 to " +
                   std::to_string(most) + " (4 × this machine's " + std::to_string(cores) +
                   " cores); results do not depend on it, so e.g. --threads " +
                   std::to_string(cores);
        },
        "1.." + std::to_string(most));
}

/// --out DIR: a path, not an empty string (an empty one would silently mean "the default").
CLI::Validator directoryPath() {
    return CLI::Validator(
        [](std::string& given) -> std::string {
            return given.empty()
                       ? "--out \"\": expected a directory path, e.g. --out runs/my_tablet"
                       : std::string();
        },
        "DIR");
}

/// The options every run-like command shares: --quiet, --threads and the tests' stop step.
void addRunOptions(CLI::App* cmd, RunOptions& o) {
    cmd->add_flag("--quiet", o.quiet, "no progress line");
    cmd->add_option("--threads", o.threads, "OpenMP threads (results do not depend on it)")
        ->check(threadCount());
    cmd->add_option("--stop-after-step", o.stopAfterStep,
                    "testing: stop as on SIGTERM when the step counter reaches N")
        ->group("");
}

CLI::App* addRun(CLI::App& app, RunOptions& run) {
    CLI::App* cmd = app.add_subcommand(
        "run", "fill the die and compress (default: the paper's 3.17 mm tablet)");
    cmd->add_option("config", run.configPath, "TOML config (default: built-in paper tablet)");
    cmd->add_option("--out", run.outDir, "run directory (default: runs/<name>/)")
        ->check(directoryPath());
    cmd->add_flag("--overwrite", run.overwrite,
                  "replace tabletsim's outputs in a non-empty run directory");
    cmd->add_option("--from-fill", run.fromFill,
                    "start from a saved fill (fill_state.h5 of an earlier run)");
    addRunOptions(cmd, run);
    return cmd;
}

CLI::App* addResume(CLI::App& app, RunOptions& resume) {
    CLI::App* cmd = app.add_subcommand(
        "resume", "continue an interrupted run from its checkpoint.h5 (bitwise the same result)");
    cmd->add_option("run_dir", resume.outDir, "the run directory")->required();
    addRunOptions(cmd, resume);
    return cmd;
}

CLI::App* addSeries(CLI::App& app, RunOptions& ser) {
    CLI::App* cmd =
        app.add_subcommand("series", "packings × thicknesses, table like the paper's Table III");
    cmd->add_option("config", ser.configPath, "TOML config with a [series] table");
    cmd->add_option("--resume", ser.resumeDir,
                    "continue the series in DIR: finished tablets kept, the others run or "
                    "continued from their checkpoints");
    cmd->add_option("--out", ser.outDir, "series directory (default: runs/<name>/)")
        ->check(directoryPath());
    cmd->add_flag("--overwrite", ser.overwrite,
                  "replace tabletsim's outputs in a non-empty directory");
    cmd->add_option("--threads", ser.threads,
                    "OpenMP threads per tablet (default 1; results do not depend on it)")
        ->check(threadCount());
    cmd->add_flag("--quiet", ser.quiet, "no progress lines");
    cmd->callback([cmd, &ser] {
        if (ser.configPath.empty() && ser.resumeDir.empty())
            throw CLI::ValidationError("series", "give a CONFIG, or --resume DIR to continue one");
    });
    return cmd;
}

CLI::App* addCalibrate(CLI::App& app, CalibrateOptions& cal) {
    CLI::App* cmd = app.add_subcommand(
        "calibrate", "fit Eq. 1 (k, a, A), B and the wall friction to a press's curves");
    cmd->add_option("config", cal.configPath, "TOML config of the case (die, particles, fill)")
        ->required();
    cmd->add_option("--curve", cal.curvePath,
                    "CSV with columns punch_position_mm, upper_force_kN [, lower_force_kN, "
                    "tablet]");
    cmd->add_option("--measured", cal.measuredPath, "CSV with columns thickness_mm, max_force_kN");
    cmd->add_option("--fit", cal.fit,
                    "constants to fit, of k,a,A,B,wall_friction (default: every one the data "
                    "fixes)")
        ->delimiter(',');
    cmd->add_option("--from-fill", cal.fromFill, "fill_state.h5 to compress (default: fill first)");
    cmd->add_option("--out", cal.outDir, "output directory (default: runs/<name>_calibration/)")
        ->check(directoryPath());
    cmd->add_option("--starts", cal.starts,
                    "optimizations from different start points (default 2)");
    cmd->add_option("--max-trials", cal.maxTrials, "simulations per stage at most (default 40)");
    cmd->add_option("--jobs", cal.jobs,
                    "optimizations run at once (default: one per core; under mpirun one per rank)");
    cmd->add_option("--threads", cal.threads, "OpenMP threads per simulation (default 1)")
        ->check(threadCount());
    cmd->add_flag("--quiet", cal.quiet, "no progress lines");
    return cmd;
}

/// Runs the command, mapping tabletsim's errors to exit codes (docs/cli.md); `report` false keeps
/// the message back (MPI ranks other than 0, whose errors rank 0 prints).
int exitCodeOf(const std::function<int()>& command, bool report) {
    try {
        return command();
    } catch (const std::exception& e) {
        const ExitCode code = exitCodeFor(e);
        if (report) {
            if (code == kExitDiverged)
                std::fprintf(stderr, "\nerror: the run diverged: %s\n", e.what());
            else if (code == kExitInterrupted)
                std::fprintf(stderr, "\ninterrupted: %s\n", e.what());
            else if (code == kExitInternal)
                std::fprintf(stderr, "internal error: %s\n", e.what());
            else
                std::fprintf(stderr, "error: %s\n", e.what());
        }
        return code;
    }
}

}  // namespace

int main(int argc, char** argv) {
    keepFreedBlocksInTheHeap();
    std::unique_ptr<Ranks> ranks;
    try {
        ranks = std::make_unique<Ranks>(argc, argv);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return exitCodeFor(e);
    }
    CLI::App app{"tabletsim — DEM simulation of pharmaceutical tablet compaction"};
    app.require_subcommand(1);
    RunOptions run, resume, ser;
    CalibrateOptions cal;
    CLI::App* runCmd = addRun(app, run);
    CLI::App* resumeCmd = addResume(app, resume);
    CLI::App* serCmd = addSeries(app, ser);
    CLI::App* calCmd = addCalibrate(app, cal);
    std::string reportDir, measuredCurve;
    CLI::App* reportCmd = app.add_subcommand(
        "report", "report.html and report.md for a run or series directory (viz/report.py)");
    reportCmd->add_option("directory", reportDir, "run or series directory")->required();
    reportCmd->add_option(
        "--measured-curve", measuredCurve,
        "press curve CSV (punch_position_mm, upper_force_kN or force_kN) shown with the run");
    CompareCommandOptions cmp;
    CLI::App* compareCmd = app.add_subcommand(
        "compare",
        "compare two run or series directories quantity by quantity; exit 1 when any "
        "is outside its tolerance");
    compareCmd->add_option("run_a", cmp.dirA, "run or series directory A (the reference)")
        ->required();
    compareCmd->add_option("run_b", cmp.dirB, "run or series directory B")->required();
    compareCmd
        ->add_option("--rtol", cmp.rtol,
                     "default relative tolerance (0: the same bits); over the file's")
        ->check(CLI::NonNegativeNumber);
    compareCmd->add_option("--atol", cmp.atol, "default absolute tolerance (0)")
        ->check(CLI::NonNegativeNumber);
    compareCmd->add_option("--tolerances", cmp.tolerancesPath,
                           "TOML file of per-quantity tolerances ([default], [\"pattern\"] with "
                           "rtol, atol, ignore)");
    compareCmd->add_option(
        "--align", cmp.align,
        "series.csv rows matched at equal time, or at equal upper punch position "
        "on the loading branch: time (default) or position");
    compareCmd->add_option("--rows", cmp.rows, "rows of the table of worst differences (20)")
        ->check(CLI::PositiveNumber);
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
    return exitCodeOf(
        [&] {
            if (ranks->size() > 1 && !*calCmd && !*serCmd)
                throw ConfigError("started on " + std::to_string(ranks->size()) +
                                  " MPI ranks, but only series and calibrate share their work "
                                  "among ranks: every rank would run this same command into the "
                                  "same place; run it without mpirun (or with -n 1)");
            if (*runCmd) return runCommand(run);
            if (*resumeCmd) return resumeCommand(resume);
            if (*reportCmd) return reportCommand(reportDir, measuredCurve);
            if (*checkCmd) return checkCommand(checkPath);
            if (*compareCmd) return compareCommand(cmp);
            if (*referenceCmd) return configReferenceCommand();
            if (*calCmd) return calibrateCommand(cal, *ranks);
            if (*serCmd) return seriesCommand(ser, *ranks);
            return static_cast<int>(kExitInternal);
        },
        ranks->rank() == 0);
}
