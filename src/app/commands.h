// app/commands.h — the CLI's commands: each returns a process exit code.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tabletsim {

class Ranks;

struct RunOptions {
    std::string configPath;  ///< empty: the built-in default (the paper's tablet)
    std::string outDir;      ///< empty: runs/<name>/
    bool overwrite = false;
    bool quiet = false;
    int threads = -1;      ///< −1: from the config
    std::string fromFill;  ///< fill_state.h5 to start the compaction from (skips the fill)
    std::int64_t stopAfterStep = -1;  ///< tests: act as if SIGTERM arrived at this step
    std::string resumeDir;            ///< series: continue the series in this directory
};

int runCommand(const RunOptions& options);
/// Continues the run in options.outDir from its checkpoint.h5 (or reruns an interrupted fill).
int resumeCommand(const RunOptions& options);

struct CalibrateOptions {
    std::string configPath;
    std::string measuredPath;      ///< CSV with thickness_mm and max_force_kN columns
    std::string curvePath;         ///< CSV with punch_position_mm and upper_force_kN columns
    std::vector<std::string> fit;  ///< constants to fit; empty: every one the data can fix
    std::string fromFill;
    std::string outDir;
    int starts = 2;      ///< optimizations from different start points
    int maxTrials = 40;  ///< simulations per stage at most
    int jobs = 0;        ///< optimizations run at once; 0: one per core (one per rank under MPI)
    int threads = 1;     ///< OpenMP threads per simulation
    bool quiet = false;
};
int calibrateCommand(const CalibrateOptions& options, const Ranks& ranks);

/// packings × thicknesses of the config's [series], shared by the ranks; series_table.csv/md and
/// series_summary.json in the series directory.
int seriesCommand(const RunOptions& options, const Ranks& ranks);
int checkCommand(const std::string& configPath);
/// docs/config.md, made from the key tables (scenario/config_keys.h), on stdout.
int configReferenceCommand();
/// Runs viz/report.py (Debian's python3 with matplotlib) on a run or series directory.
int reportCommand(const std::string& directory, const std::string& measuredCurve);

struct CompareCommandOptions {
    std::string dirA, dirB;
    std::optional<double> rtol, atol;  ///< the default tolerance (over the file's [default])
    std::string tolerancesPath;        ///< TOML of per-quantity tolerances
    std::string align = "time";        ///< series.csv rows: "time" or "position"
    int rows = 20;                     ///< rows of the table printed
};
/// Two run or series directories compared (docs/cli.md); kExitDifferent when any quantity is
/// outside its tolerance.
int compareCommand(const CompareCommandOptions& options);

}  // namespace tabletsim
