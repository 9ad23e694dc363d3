// io/config.h — reads a TOML config into a validated RunConfig; writes the resolved config back.
#pragma once

#include <string>
#include <vector>

#include "core/errors.h"
#include "scenario/run_config.h"

namespace tabletsim {

/// Every problem of one config file at once (unknown keys, wrong types, out-of-range values).
class ConfigProblems : public ConfigError {
  public:
    ConfigProblems(const std::string& source, std::vector<ConfigProblem> problems);
    const std::vector<ConfigProblem>& problems() const { return mProblems; }

  private:
    std::vector<ConfigProblem> mProblems;
};

/// Parses TOML text; throws ConfigError (or ConfigProblems listing every problem).
RunConfig parseConfig(const std::string& text, const std::string& sourceName);
/// Reads and parses a file; relative paths inside (diameter_file) are relative to it.
RunConfig loadConfig(const std::string& path);

/// Values the engine resolved at run time (automatic Δt_max, C_c and skin).
struct ResolvedValues {
    double maxStep = 0.0;
    double stiffnessFactor = 0.0;
    double skin = 0.0;
};

/// TOML text with every value the run used; loading it reproduces the run.
std::string resolvedConfigToml(const RunConfig& config, const ResolvedValues& resolved);

/// TOML text of every key of the config as it is (automatic values as 0), in the order of
/// docs/config.md: two configs that run the same give the same text. `withSeries` adds the
/// [series] table, which describes a study rather than one run.
std::string configToml(const RunConfig& config, bool withSeries = false);

}  // namespace tabletsim
