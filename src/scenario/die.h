// scenario/die.h — the die: particle generation, pour and settle (fill), then compaction.
#pragma once

#include <chrono>
#include <csignal>
#include <functional>
#include <string>
#include <vector>

#include "analysis/bed_metrics.h"
#include "analysis/compaction.h"
#include "core/rng.h"
#include "engine/engine.h"
#include "engine/options.h"
#include "scenario/frame.h"
#include "scenario/run_config.h"
#include "scenario/run_control.h"
#include "scenario/run_guard.h"

namespace tabletsim {

/// What the fill reports (summary.json keys in docs/outputs.md).
struct FillReport {
    BedMetrics bed;
    int particles = 0;
    int generated = 0;         ///< particles generated (volume mode: before the scrape)
    int removed = 0;           ///< scraped off above the die table (volume mode)
    double simulatedTime = 0;  ///< [s]
    std::int64_t steps = 0;
    double wallTime = 0;  ///< [s]
    double bedTop = 0;    ///< highest particle top above the lower punch [m]
    bool bedAboveTable = false;
    std::vector<std::string> warnings;
};

/// One row of the compaction time series (series.csv / series.h5; docs/outputs.md).
struct SeriesRow {
    double time = 0.0;            ///< [s] since the start of the run
    double upperPunchZ = 0.0;     ///< upper punch height above the lower punch [m]
    double upperForce = 0.0;      ///< normal force on the upper punch [N]
    double lowerForce = 0.0;      ///< [N]
    double dieRadialForce = 0.0;  ///< Σ radial (normal) force on the die wall [N]
    double dieAxialForce = 0.0;   ///< z component of the force on the die wall (wall friction) [N]
    int bonds = 0;
    std::int64_t bondsFormed = 0, bondsReformed = 0, bondsBroken = 0;
    double strength = 0.0;         ///< S_t = Σ F_BMax / N (Eq. 6) [N]
    double dt = 0.0;               ///< [s]
    double kineticEnergy = 0.0;    ///< translational + rotational [J]
    double relativeDensity = 0.0;  ///< solid volume in the die / (die area × punch separation) [-]
};

/// What the compaction reports (summary.json keys in docs/outputs.md).
struct CompressionReport {
    double startZ = 0.0;             ///< upper punch start height [m]
    double minSeparation = 0.0;      ///< h_min [m]
    double maxUpperForce = 0.0;      ///< [N]
    double maxLowerForce = 0.0;      ///< [N]
    double maxDieRadialForce = 0.0;  ///< [N]
    double timeOfMaxForce = 0.0;     ///< [s]
    double upperZAtMaxForce = 0.0;   ///< [m]
    int bondsAtMax = 0;              ///< live bonds when the punch reaches h_min
    double strengthAtMax = 0.0;      ///< S_t then [N]
    int bondsFinal = 0;
    double strengthFinal = 0.0;  ///< S_t at the end of the cycle [N]
    std::int64_t bondsFormed = 0, bondsReformed = 0, bondsBroken = 0;
    double releaseTime = -1.0;   ///< when the upper punch lost the tablet [s]; −1 if it did not
    double simulatedTime = 0.0;  ///< of the compaction [s]
    std::int64_t steps = 0;
    double wallTime = 0.0;                ///< [s]
    double minStep = 0.0, maxStep = 0.0;  ///< Δt range during the compaction [s]
    std::vector<SeriesRow> series;
    bool interrupted = false;  ///< a stop request ended the cycle early (resumable)
    std::vector<std::string> warnings;
};

/// Where a compaction cycle stands: every loop variable it needs to continue (checkpointed with
/// the State and the partial CompressionReport).
struct CompressionProgress {
    double t0 = 0.0, tTurn = 0.0, tEnd = 0.0;  ///< start, turn (h_min) and end of the cycle [s]
    std::int64_t steps0 = 0;                   ///< State::steps at the start
    double nextRow = 0.0, nextFrame = 0.0;     ///< next series row and periodic frame [s]
    double lastUnrest = 0.0;      ///< last touch of the upper punch or motion after h_min [s]
    bool turned = false;          ///< passed h_min
    double wallTimeBefore = 0.0;  ///< wall time spent before a resume [s]
};

/// Receives each series row as it is recorded (streaming writers).
using SeriesFn = std::function<void(const SeriesRow&)>;

/// Walls of the die scenario, in State::walls order.
enum DieWall : int { kDieWall = 0, kLowerPunch = 1, kUpperPunch = 2 };

/// A die simulation: owns the models, the state and the workspace, runs the phases, hands frames
/// to sinks. The fill and the compaction each have a Model of their own (bonds form in the
/// compaction only), built together once the particles exist.
class DieSimulation {
  public:
    explicit DieSimulation(const RunConfig& config, const EngineOptions& options = {});

    /// Generates particles without overlap in the region above the lower punch (seeded), pours them
    /// under gravity and runs until settled; in volume mode scrapes off what stands above the
    /// table.
    FillReport fill(const std::vector<FrameSink*>& sinks, const ProgressFn& progress = {});

    /// The compaction cycle (docs/model.md §5): the upper punch starts at the die table (just above
    /// a bed that stands higher), moves sinusoidally to h_min at T_c and back; bonds form from its
    /// start.
    CompressionReport compress(const std::vector<FrameSink*>& sinks, const SeriesFn& onRow = {},
                               const ProgressFn& progress = {});

    /// Continues a cycle interrupted at a checkpoint: the state, loop variables and partial report
    /// as they were written. The run then proceeds bitwise as it would have without the stop.
    CompressionReport resumeCompression(State state, const CompressionProgress& progressSoFar,
                                        CompressionReport reportSoFar,
                                        const std::vector<FrameSink*>& sinks,
                                        const SeriesFn& onRow = {},
                                        const ProgressFn& progress = {});

    /// Continues from the end of a cycle (a checkpoint of phase "end of cycle"): the state as it
    /// was, in the compaction's model, for the ejection and tests (scenario/after_cycle.h).
    void adoptCycledState(State state);

    /// Stop requests and checkpoints for the phases that follow.
    void setControl(RunControl control) { mControl = std::move(control); }
    /// The cycle's loop variables and partial report (valid during and after compress()).
    const CompressionProgress& compressionProgress() const { return mProgress; }
    const CompressionReport& compressionReport() const { return mReport; }

    /// Continues from a saved fill instead of fill(): the state must come from a die run of the
    /// same materials (checked: wall count and particle materials).
    FillReport adoptFill(State state);

    /// S_t = Σ F_BMax / N over live bonds (Eq. 6) [N].
    double strength() const;

    /// The first part of fill(): generates the particles and initializes the engine, so a caller
    /// (a test, a benchmark) can step the pour itself. Returns the number generated.
    int startFill();

    Workspace& workspace() { return mWs; }
    /// The generator of particle sizes and positions (checkpointed with the state).
    Rng& rng() { return mRng; }
    const Rng& rng() const { return mRng; }

    /// The model of the phase under way (the fill's until the compaction starts).
    const Model& model() const {
        return mPhase == Phase::kCompaction ? mCompactionModel : mFillModel;
    }
    const State& state() const { return mState; }
    State& state() { return mState; }
    const Workspace& workspace() const { return mWs; }
    const RunConfig& config() const { return mConfig; }

    /// Die table height above the lower punch [m].
    double tableZ() const { return mConfig.die.depth; }
    double dieRadius() const { return 0.5 * mConfig.die.diameter; }

  private:
    enum class Phase { kFill, kCompaction };
    const Model& fillModel() const { return mFillModel; }
    const Model& compactionModel() const { return mCompactionModel; }
    /// Both models for the particles and walls there are now (resolveModel).
    void resolveModels();
    void generate(int count, double regionHeight);
    void settle(const std::string& phase, const std::vector<FrameSink*>& sinks,
                const ProgressFn& progress, double& frameClock);
    void emit(const std::vector<FrameSink*>& sinks, const std::string& phase,
              const std::string& event);
    SeriesRow row() const;
    void record(const SeriesFn& onRow);
    CompressionReport runCompression(const std::vector<FrameSink*>& sinks, const SeriesFn& onRow,
                                     const ProgressFn& progress);

    RunConfig mConfig;
    RunControl mControl;
    CompressionProgress mProgress;
    CompressionReport mReport;
    RunGuard mGuard{mConfig.time};
    Phase mPhase = Phase::kFill;
    Model mFillModel, mCompactionModel;
    State mState;
    Workspace mWs;
    Rng mRng;
};

/// The cycle's record for the compaction analysis (analysis/compaction.h), forces press-equivalent
/// (simulated / forceScale).
CompactionRecord compactionRecord(const CompressionReport& report, double forceScale,
                                  double dieRadius);

/// Diameters drawn for `count` particles from the configured distribution (seeded) [m].
std::vector<double> drawDiameters(const ParticlesConfig& p, int count, Rng& rng);

}  // namespace tabletsim
