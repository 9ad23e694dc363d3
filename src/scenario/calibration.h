// scenario/calibration.h — fit the Eq. 1 constants (k, a, A) to a press's max force vs tablet
// thickness.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine/engine.h"
#include "scenario/parallel_runner.h"
#include "scenario/run_config.h"

namespace tabletsim {

/// One measured tablet: thickness (minimum punch separation) and max upper punch force.
struct PressPoint {
    double thickness = 0.0;  ///< [m]
    double force = 0.0;      ///< press force [N] (compare: simulated / force_scale)
};

/// One law tried by the calibration and how well its curve fits.
struct CalibrationCandidate {
    double a = 0.0;         ///< [1/m]
    double expShare = 0.0;  ///< A·a/k: share of the exponential term in the stiffness at δ = 0
    double scale = 1.0;     ///< λ fitted: k = λ·k0, A = λ·A0
    ContactLaw law;         ///< the fitted law (k, a, A, B)
    std::vector<double> force;  ///< simulated press force at each thickness, after the fit [N]
    double logRms = 0.0;        ///< RMS of ln(simulated / measured) after the fit [-]
    double wallTime = 0.0;      ///< [s]
};

struct CalibrationResult {
    std::vector<CalibrationCandidate> candidates;  ///< in grid order (a outer, share inner)
    int best = -1;
    int ranks = 1;            ///< MPI ranks that shared the trials
    std::vector<int> rankOf;  ///< the rank that ran each candidate
};

/// Grid of the two shape parameters; the magnitude is fitted in closed form.
struct CalibrationGrid {
    std::vector<double> a = {12000.0, 20000.0, 30000.0, 45000.0};
    std::vector<double> expShare = {0.3, 3.0, 30.0};
    double baseStiffness =
        150.0;  ///< k0 of the trial runs [N/m]; results scale, only speed depends on it
};

/// For each (a, share) of the grid: compress the given fill to the smallest measured thickness
/// (loading only) with k0, A0 = share·k0/a; read the upper punch force as the punch passes each
/// thickness; fit λ minimising Σ ln²(λ·F_i / M_i) (quasi-static forces scale with λ when k and A
/// scale together; gravity is < 0.05 % of them). The trials are shared by `share`; onTried sees
/// each candidate as it is tried, in the process that tried it.
CalibrationResult calibrateContactLaw(
    const RunConfig& base, const State& fill, const std::vector<PressPoint>& measured,
    const CalibrationGrid& grid, const JobSharing& share,
    const std::function<void(const CalibrationCandidate&)>& onTried = {});

/// Force at punch position z from a loading curve (positions decreasing), linearly interpolated
/// [N].
double forceAtPosition(const std::vector<double>& z, const std::vector<double>& force, double at);

}  // namespace tabletsim
