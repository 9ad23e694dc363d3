// scenario/calibration.h — fit the contact law (Eq. 1's k, a, A; the unloading's B) and the wall
// friction to a press's records by bounded optimization over full simulations of one packing.
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "engine/engine.h"
#include "scenario/optimizer.h"
#include "scenario/parallel_runner.h"
#include "scenario/run_config.h"

namespace tabletsim {

/// One measured tablet of a max-force table.
struct PressPoint {
    double thickness = 0.0;  ///< [m]
    double force = 0.0;      ///< max upper punch force, press-equivalent [N]
};

enum class Branch { kLoading, kUnloading };

/// One sample of a press's record: punch separation and forces at one instant.
struct CurvePoint {
    int tablet = 0;
    int row = 0;              ///< data row in its file (1 = the first below the header)
    double position = 0.0;    ///< upper punch height above the lower punch [m]
    double upperForce = 0.0;  ///< press force [N]
    double lowerForce = std::numeric_limits<double>::quiet_NaN();  ///< [N]; NaN: not measured
    Branch branch = Branch::kLoading;
};

/// What a calibration fits: a max-force table or a press curve (one of them).
struct CalibrationData {
    std::vector<PressPoint> maxForces;
    std::vector<CurvePoint> curve;
    bool curveHasLower = false;
    bool isCurve() const { return !curve.empty(); }
    bool curveHasUnloading() const;
    /// The smallest thickness the simulations must reach [m].
    double minThickness() const;
};

/// The constants a calibration can fit: Eq. 1's k, a, A and the unloading's B (for every
/// material), and the wall material's friction coefficient.
enum class Constant { kK, kRate, kAmplitude, kB, kWallFriction };
inline constexpr int kConstantCount = 5;
using Constants = std::array<double, kConstantCount>;  ///< indexed by Constant

std::string constantName(Constant c);  ///< "k", "a", "A", "B", "wall_friction"
/// The constant named `name` (as --fit spells it); ConfigError naming the known ones otherwise.
Constant constantNamed(const std::string& name);

/// The pellet's k, a, A, B and the wall's friction.
Constants constantsOf(const RunConfig& config);
/// k, a, A, B into every material (the wall's law follows the pellet's), the friction into the
/// wall's.
void applyConstants(RunConfig& config, const Constants& values);

/// The interval searched for a constant, from its start value: k and A within a factor 30, a
/// within a factor 3 (both on a log scale), B in [0.02, 0.9], the wall friction in [0, 1].
struct SearchRange {
    double lower = 0.0, upper = 1.0;
    bool logarithmic = false;
    double toUnit(double value) const;  ///< into [0, 1]
    double fromUnit(double u) const;
    double derivative(double u) const;  ///< d value / d u
};
SearchRange searchRange(Constant c, double start);

/// Which residuals a stage minimizes.
enum class Evidence {
    kMaxForce,    ///< max force at each thickness of a max-force table
    kLoading,     ///< upper punch force on the loading branch, at equal punch position
    kUnloading,   ///< upper punch force on the unloading branch
    kForceRatio,  ///< lower / upper punch force on the loading branch
    kJoint,       ///< every kind the stages before used, together
};
/// "max_force", "loading", "unloading", "force_ratio", "joint".
std::string evidenceName(Evidence e);

struct Stage {
    Evidence evidence = Evidence::kLoading;
    std::vector<Constant> constants;
};

/// The stages that fit `fit` from `data`, in order: the wall friction from the force ratio, then
/// k, a, A from the loading branch (or the max forces), then B from the unloading branch, then —
/// when there was more than one — every fitted constant together on every kind of evidence (the
/// recovery on unloading depends on the shape of Eq. 1 as much as on B, the force ratio on the
/// law as well as on the friction). ConfigError when the data cannot fix a constant asked for.
std::vector<Stage> planStages(const CalibrationData& data, const std::vector<Constant>& fit);

/// A trial's simulated press record (press-equivalent forces).
struct SimulatedCurve {
    std::vector<double> position;      ///< punch separation [m]
    std::vector<double> upper, lower;  ///< [N]
    std::size_t turn = 0;  ///< index of the smallest separation (loading before, unloading after)
};

/// Residuals ln(simulated / measured) of one kind of evidence (not kJoint), in the data's order:
/// the force at equal punch position on loading (and its lower / upper ratio), the recovery
/// (position − h_min) on unloading at an equal share of each curve's max force (for points up to 80
/// % of it). Curve points below 5 % of their tablet's max upper force are left out (their logarithm
/// is noise); a simulated value at or below zero counts as 0.001 of the measured one.
std::vector<double> residuals(const SimulatedCurve& sim, const CalibrationData& data, Evidence e);
/// The simulated value on `branch` at punch separation `at` (linear between rows; the nearest
/// end outside them).
double simulatedAt(const SimulatedCurve& sim, const std::vector<double>& values, Branch branch,
                   double at);
/// The punch separation at which the simulated upper force first falls to `force` after the turn
/// (linear between rows; the last row's if it never does) [m].
double recoveredPosition(const SimulatedCurve& sim, double force);
/// Force at punch position `at` on a loading curve (positions decreasing): linear between rows,
/// the nearest end outside them [N].
double forceAtPosition(const std::vector<double>& z, const std::vector<double>& force, double at);
/// √(mean r²).
double logRms(const std::vector<double>& r);

/// One simulation of the optimization.
struct Trial {
    int stage = 0;
    int simulations = 1;  ///< 2 when the magnitude was solved for (then the scaled one counts)
    Constants constants{};
    double objective = 0.0;  ///< the stage's log-rms (joint: the RMS of each kind's log-rms)
    double wallTime = 0.0;   ///< [s]
};

struct StageResult {
    Stage stage;
    int evaluations = 0;
    StopReason stop = StopReason::kFailed;
    double objective = 0.0;  ///< the best log-rms of the stage
};

/// One optimization from one start point, every stage in turn.
struct StartResult {
    Constants start{}, fitted{};
    std::vector<StageResult> stages;
    std::vector<Trial> trials;
};

struct CalibrationSettings {
    std::vector<Constant> fit;  ///< the constants to fit
    int starts = 2;   ///< optimizations from different start points, shared by the JobSharing
    StopRules rules;  ///< per stage (maxEvaluations: trials per stage)
};

struct CalibrationResult {
    std::vector<Stage> stages;
    std::vector<Constant> fittedConstants;  ///< in the stages' order
    std::vector<StartResult> starts;
    int best = 0;  ///< the start with the lowest final residual
    Constants fitted{};
    std::vector<Evidence> evidence;      ///< every kind the stages used
    std::vector<double> residual;        ///< every residual at the fitted constants
    std::vector<double> evidenceLogRms;  ///< per kind of `evidence`
    double residualLogRms = 0.0;         ///< over every residual
    SimulatedCurve curve;                ///< the simulation at the fitted constants
    std::vector<double> standardError;   ///< per fitted constant; NaN: not fixed by the data
    std::vector<std::vector<double>> correlation;  ///< between the fitted constants
    int simulations = 0;
    int ranks = 1;
    std::vector<int> simulationsPerRank;
};

/// Optimizes `settings.fit` (each stage with BOBYQA in its constants' search ranges) from
/// `settings.starts` start points — the config's values, then points moved by 0.15 of each range
/// alternately up and down — every trial a simulation of `fill` pressed to the data's smallest
/// thickness (and back, when the unloading branch is fitted). The best start's constants are
/// simulated once more with each fitted constant moved by 0.02 of its range: the Jacobian of the
/// residuals gives the linearized standard errors and correlations. onTrial sees each trial in the
/// process that ran it.
CalibrationResult calibrate(const RunConfig& base, const State& fill, const CalibrationData& data,
                            const CalibrationSettings& settings, const JobSharing& share,
                            const std::function<void(int start, const Trial&)>& onTrial = {});

}  // namespace tabletsim
