// scenario/die.h — the die: particle generation, pour and settle (fill), then compaction.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "analysis/bed_metrics.h"
#include "core/rng.h"
#include "engine/engine.h"
#include "scenario/frame.h"
#include "scenario/run_config.h"

namespace tabletsim {

/// What the fill reports (summary.json keys in docs/outputs.md).
struct FillReport {
    BedMetrics bed;
    int particles = 0;
    int generated = 0;         ///< particles generated (volume mode: before the scrape)
    int removed = 0;           ///< scraped off above the die table (volume mode)
    double simulatedTime = 0;  ///< [s]
    std::int64_t steps = 0;
    double wallTime = 0;       ///< [s]
    double bedTop = 0;         ///< highest particle top above the lower punch [m]
    bool bedAboveTable = false;
    std::vector<std::string> warnings;
};

/// Progress callback: phase, simulated time, end time (for the ETA), steps so far.
using ProgressFn = std::function<void(const std::string& phase, double t, double tEnd, std::int64_t steps)>;

/// Walls of the die scenario, in State::walls order.
enum DieWall : int { kDieWall = 0, kLowerPunch = 1, kUpperPunch = 2 };

/// A die simulation: owns model, state and workspace, runs phases, hands frames to sinks.
class DieSimulation {
public:
    explicit DieSimulation(const RunConfig& config);

    /// Generates particles without overlap in the region above the lower punch (seeded), pours them
    /// under gravity and runs until settled; in volume mode scrapes off what stands above the table.
    FillReport fill(const std::vector<FrameSink*>& sinks, const ProgressFn& progress = {});

    /// The first part of fill(): generates the particles and initializes the engine, so a caller
    /// (a test, a benchmark) can step the pour itself. Returns the number generated.
    int startFill();

    Workspace& workspace() { return mWs; }

    const Model& model() const { return mModel; }
    const State& state() const { return mState; }
    State& state() { return mState; }
    const Workspace& workspace() const { return mWs; }
    const RunConfig& config() const { return mConfig; }

    /// Die table height above the lower punch [m].
    double tableZ() const { return mConfig.die.depth; }
    double dieRadius() const { return 0.5 * mConfig.die.diameter; }

private:
    void generate(int count, double regionHeight);
    void settle(const std::string& phase, const std::vector<FrameSink*>& sinks, const ProgressFn& progress,
                double& frameClock);
    void emit(const std::vector<FrameSink*>& sinks, const std::string& phase, const std::string& event);

    RunConfig mConfig;
    Model mModel;
    State mState;
    Workspace mWs;
    Rng mRng;
};

/// Diameters drawn for `count` particles from the configured distribution (seeded) [m].
std::vector<double> drawDiameters(const ParticlesConfig& p, int count, Rng& rng);

}  // namespace tabletsim
