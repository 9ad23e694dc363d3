// io/run_comparison.h — two run or series directories read and compared quantity by quantity:
// summary.json key by key, series.csv curves aligned on time or punch position, bond statistics,
// field integrals and per-voxel norms (docs/cli.md, `tabletsim compare`).
#pragma once

#include <string>
#include <vector>

#include "analysis/comparison.h"

namespace tabletsim {

struct CompareOptions {
    /// series.csv rows are matched at equal time (t), or along the loading branch at equal upper
    /// punch position (upper_punch_z), B's curve interpolated linearly.
    enum class Align { kTime, kPosition } align = Align::kTime;
};

/// Quantities that describe how a run was made, not what it gave (wall times, threads, ranks,
/// names, paths): ignored unless a tolerance file names them.
const std::vector<std::string>& describingQuantities();

/// The tolerances of a TOML file: `[default]` and one table per quantity pattern, each with
/// `rtol`, `atol` (≥ 0) and `ignore` (true/false), over `fallback` and describingQuantities().
/// Throws ConfigError naming the file, the table, the key, what was expected and a fix.
ToleranceTable readToleranceFile(const std::string& path, const Tolerance& fallback);
/// The table of no file: the fallback and describingQuantities().
ToleranceTable defaultTolerances(const Tolerance& fallback);

/// Every quantity of two directories, each a run (summary.json) or a series
/// (series_summary.json, and each tablet both hold). Throws ConfigError for a directory that is
/// neither, or two of different kinds; IoError for a file that cannot be read.
std::vector<Difference> compareResults(const std::string& dirA, const std::string& dirB,
                                       const ToleranceTable& tolerances,
                                       const CompareOptions& options);

}  // namespace tabletsim
