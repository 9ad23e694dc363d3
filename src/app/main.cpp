// app/main.cpp — tabletsim command line: parse arguments, run a command, map errors to exit codes.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "app/commands.h"
#include "core/errors.h"

int main(int argc, char** argv) {
    using namespace tabletsim;
    CLI::App app{"tabletsim — DEM simulation of pharmaceutical tablet compaction"};
    app.require_subcommand(1);

    RunOptions run;
    CLI::App* runCmd = app.add_subcommand("run", "fill the die and compress (default: the paper's 3.17 mm tablet)");
    runCmd->add_option("config", run.configPath, "TOML config (default: built-in paper tablet)");
    runCmd->add_option("--out", run.outDir, "run directory (default: runs/<name>/)");
    runCmd->add_flag("--overwrite", run.overwrite, "replace tabletsim's outputs in a non-empty run directory");
    runCmd->add_flag("--quiet", run.quiet, "no progress line");
    runCmd->add_option("--threads", run.threads, "OpenMP threads (results do not depend on it)");
    runCmd->add_option("--from-fill", run.fromFill, "start from a saved fill (fill_state.h5 of an earlier run)");

    std::string checkPath;
    CLI::App* checkCmd = app.add_subcommand("check", "validate a config and list every problem");
    checkCmd->add_option("config", checkPath, "TOML config")->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? kExitOk : kExitConfig;
    }
    try {
        if (*runCmd) return runCommand(run);
        if (*checkCmd) return checkCommand(checkPath);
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
