// app/free_case.h — one free-scenario run into its directory: trajectories.csv, frames,
// checkpoints, and its continuation from a checkpoint.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "app/progress_line.h"
#include "io/checkpoint.h"
#include "io/config.h"

namespace tabletsim {

/// Runs the free scenario of `config` into dir (fresh, or continuing `resume`), writing
/// checkpoint.h5 every output.checkpoint_interval of wall time, on a stop request and at the end.
/// Returns its summary keys; `resolved` receives the automatic values. Throws Interrupted after
/// the checkpoint when a stop request ends it early, Diverged when the guards stop it.
nlohmann::json runFreeCase(const RunConfig& config, const std::string& dir,
                           const Checkpoint* resume, std::int64_t stopAfterStep,
                           ProgressLine& progress, ResolvedValues& resolved);

}  // namespace tabletsim
