// app/die_run.h — one die run into its directory: the fill (or a saved fill, or a checkpoint), the
// compaction, the ejection and breaking tests, and every file they leave (frames, fields, series,
// ejection and breaking tables, fill_state.h5, checkpoint.h5).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/progress_line.h"
#include "io/checkpoint.h"
#include "io/config.h"
#include "io/field_writer.h"
#include "io/vtk_writer.h"
#include "scenario/die.h"

namespace tabletsim {

/// What a die run needs besides its config and directory.
struct DieRunInputs {
    const State* fill = nullptr;         ///< a saved fill to compress (null: fill first)
    const Checkpoint* resume = nullptr;  ///< a checkpoint to continue from (null: start)
    std::int64_t stopAfterStep = -1;     ///< tests: stop as on SIGTERM at this step
    std::string fillFrom;                ///< the saved fill's path, for summary.json (or empty)
    std::string tablet;  ///< named before each warning printed (a series' tablets), or empty
};

/// A die run; run() returns its summary keys.
class DieRun {
  public:
    DieRun(const RunConfig& config, std::string dir, ProgressLine& progress);

    /// Fills (or adopts a saved fill, or continues from a checkpoint) and compresses; writes
    /// fill_state.h5, checkpoint.h5 at each phase's end and every checkpoint interval,
    /// series.csv/h5, broken_bonds.csv and frames. Throws Interrupted (after writing a
    /// checkpoint) when a stop request ends the cycle early, and IoError naming the file and the
    /// checkpoint to resume from when a write fails.
    nlohmann::json run(const DieRunInputs& inputs);

    /// Warnings of the fill and the compaction, also printed as they came.
    const std::vector<std::string>& warnings() const { return mWarnings; }
    /// The automatic values the run resolved (for config.resolved.toml).
    ResolvedValues resolved() const;

  private:
    double wallTime() const;  ///< so far, the parts before a resumed checkpoint included [s]
    nlohmann::json runStages(const DieRunInputs& inputs);
    void writeCheckpointNow(RunPhase phase);
    void fillStage(const DieRunInputs& inputs);
    void compressStage(const Checkpoint* resume);
    /// The ejection, relaxation and breaking tests (scenario/after_cycle.h) and their files; they
    /// heed the stop requests of `control` and take no checkpoints of their own.
    void afterCycleStage(const RunControl& control);
    void warn(const std::vector<std::string>& warnings);

    const RunConfig& mConfig;
    std::string mDir;
    ProgressLine& mProgress;
    DieSimulation mSim;
    std::unique_ptr<VtkFrameWriter> mVtk;
    std::unique_ptr<FieldFrameWriter> mFields;
    std::vector<FrameSink*> mSinks;
    nlohmann::json mSummary = nlohmann::json::object();
    std::vector<std::string> mWarnings;
    std::string mTablet;            ///< DieRunInputs::tablet
    double mCheckpointTime = -1.0;  ///< simulated time of the last checkpoint written [s]
    double mWallBefore = 0.0;       ///< wall time of the run before the checkpoint it resumed [s]
    std::chrono::steady_clock::time_point mStart = std::chrono::steady_clock::now();
};

}  // namespace tabletsim
