// app/calibrate_command.cpp — `tabletsim calibrate`: the contact law and the wall friction fitted
// to a press's curves or max forces (calibration.json, calibrated.toml, the curves and trials).
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/commands.h"
#include "app/progress_line.h"
#include "app/ranks.h"
#include "core/errors.h"
#include "io/config.h"
#include "io/output_file.h"
#include "io/press_data.h"
#include "io/run_directory.h"
#include "io/state_file.h"
#include "scenario/calibration.h"
#include "scenario/die.h"

namespace tabletsim {

namespace {

/// --fit as given, or every constant the data can fix: k, a, A; B with an unloading branch; the
/// wall friction with a lower punch force.
std::vector<Constant> constantsToFit(const std::vector<std::string>& given,
                                     const CalibrationData& data) {
    std::vector<Constant> fit;
    for (const std::string& name : given) {
        const Constant c = constantNamed(name);
        if (std::find(fit.begin(), fit.end(), c) != fit.end())
            throw ConfigError("calibrate --fit: " + name + " is named twice; name each once");
        fit.push_back(c);
    }
    if (!given.empty()) return fit;
    fit = {Constant::kK, Constant::kRate, Constant::kAmplitude};
    if (data.curveHasUnloading()) fit.push_back(Constant::kB);
    if (data.curveHasLower) fit.push_back(Constant::kWallFriction);
    return fit;
}

std::string text(double v) {
    char s[64];
    std::snprintf(s, sizeof s, "%.10g", v);
    return s;
}

nlohmann::json constantsJson(const Constants& v, const std::vector<Constant>& which) {
    nlohmann::json j = nlohmann::json::object();
    for (Constant c : which) j[constantName(c)] = v[static_cast<std::size_t>(c)];
    return j;
}

std::vector<Constant> everyConstant() {
    std::vector<Constant> all;
    for (int i = 0; i < kConstantCount; ++i) all.push_back(static_cast<Constant>(i));
    return all;
}

/// The measured rows beside the simulation at the same punch position and branch.
std::string comparisonCsv(const CalibrationResult& r, const CalibrationData& data) {
    std::ostringstream o;
    if (!data.isCurve()) {
        o << "thickness_mm,measured_max_force_kN,simulated_max_force_kN,log_residual\n";
        for (const PressPoint& p : data.maxForces) {
            const double f = simulatedAt(r.curve, r.curve.upper, Branch::kLoading, p.thickness);
            o << text(1e3 * p.thickness) << "," << text(1e-3 * p.force) << "," << text(1e-3 * f)
              << "," << text(std::log(std::max(f, 1e-3 * p.force) / p.force)) << "\n";
        }
        return o.str();
    }
    o << "tablet,line,branch,punch_position_mm,measured_upper_force_kN,simulated_upper_force_kN";
    if (data.curveHasLower) o << ",measured_lower_force_kN,simulated_lower_force_kN";
    o << "\n";
    for (const CurvePoint& p : data.curve) {
        o << p.tablet << "," << p.row << ","
          << (p.branch == Branch::kLoading ? "loading" : "unloading") << ","
          << text(1e3 * p.position) << "," << text(1e-3 * p.upperForce) << ","
          << text(1e-3 * simulatedAt(r.curve, r.curve.upper, p.branch, p.position));
        if (data.curveHasLower)
            o << "," << text(1e-3 * p.lowerForce) << ","
              << text(1e-3 * simulatedAt(r.curve, r.curve.lower, p.branch, p.position));
        o << "\n";
    }
    return o.str();
}

/// The simulation at the fitted constants in the --curve format (a curve tabletsim can read).
std::string simulatedCurveCsv(const SimulatedCurve& c) {
    std::ostringstream o;
    o << "punch_position_mm,upper_force_kN,lower_force_kN\n";
    for (std::size_t i = 0; i < c.position.size(); ++i)
        o << text(1e3 * c.position[i]) << "," << text(1e-3 * c.upper[i]) << ","
          << text(1e-3 * c.lower[i]) << "\n";
    return o.str();
}

std::string trialsCsv(const CalibrationResult& r) {
    std::ostringstream o;
    o << "start,stage,evidence,trial";
    for (Constant c : everyConstant()) o << "," << constantName(c);
    o << ",log_rms,wall_time_s\n";
    for (std::size_t s = 0; s < r.starts.size(); ++s) {
        int n = 0;
        for (const Trial& t : r.starts[s].trials) {
            o << s << "," << t.stage << ","
              << evidenceName(r.stages[static_cast<std::size_t>(t.stage)].evidence) << "," << ++n;
            for (double v : t.constants) o << "," << text(v);
            o << "," << text(t.objective) << "," << text(t.wallTime) << "\n";
        }
    }
    return o.str();
}

}  // namespace

int calibrateCommand(const CalibrateOptions& o, const Ranks& ranks) {
    RunConfig c = loadConfig(o.configPath);
    if (o.measuredPath.empty() == o.curvePath.empty())
        throw ConfigError(
            "calibrate: give either --curve CSV (force against punch position) or "
            "--measured CSV (max force against thickness), not both or neither");
    const CalibrationData data = o.curvePath.empty()
                                     ? readMaxForceTable(o.measuredPath)
                                     : readPressCurve(o.curvePath, c.compression.minSeparation);
    CalibrationSettings settings;
    settings.fit = constantsToFit(o.fit, data);
    if (o.starts < 1)
        throw ConfigError("calibrate --starts " + std::to_string(o.starts) +
                          ": expected at least 1 optimization (default 2)");
    if (o.maxTrials < 4)
        throw ConfigError("calibrate --max-trials " + std::to_string(o.maxTrials) +
                          ": expected at least 4 simulations per stage (default 40)");
    settings.starts = o.starts;
    settings.rules.maxEvaluations = o.maxTrials;
    const std::vector<Stage> stages = planStages(data, settings.fit);  // (refuses before the fill)
    const std::string dir = outputDirectory(o.outDir, "runs/" + c.name + "_calibration");
    if (o.jobs < 0)
        throw ConfigError("calibrate --jobs: " + std::to_string(o.jobs) +
                          " is negative; give the number of optimizations to run at once (0 = "
                          "one per core)");
    const auto start = std::chrono::steady_clock::now();
    ProgressLine progress(o.quiet || ranks.rank() != 0);
    std::unique_ptr<RunDirectory> outDir;
    ranks.onRankZero([&] {
        // (the calibration's directory is always remade: its files are the last calibration's)
        outDir = std::make_unique<RunDirectory>(dir, DirectoryUse::kOverwrite);
        if (!o.fromFill.empty()) return;
        DieSimulation sim(c);
        sim.fill({}, std::ref(progress));
        progress.done();
        writeStateFile(dir + "/fill_state.h5", sim.state(), c.name);
    });
    // Every rank reads the same file, so every trial starts from the same bits.
    const State fill = readStateFile(o.fromFill.empty() ? dir + "/fill_state.h5" : o.fromFill);
    const int parallel = o.jobs > 0 ? o.jobs : std::max(1, omp_get_num_procs() / o.threads);
    auto say = [&](int startIndex, const Trial& t) {
        if (o.quiet) return;
        const Stage& stage = stages[static_cast<std::size_t>(t.stage)];
        std::fprintf(stderr, "start %d, %s:", startIndex, evidenceName(stage.evidence).c_str());
        for (Constant k : stage.constants)
            std::fprintf(stderr, " %s = %.5g", constantName(k).c_str(),
                         t.constants[static_cast<std::size_t>(k)]);
        std::fprintf(stderr, ", log-rms %.4f (%.0f s)\n", t.objective, t.wallTime);
    };
    const CalibrationResult r =
        calibrate(c, fill, data, settings, ranks.sharing(parallel, o.threads), say);
    if (ranks.rank() != 0) return kExitOk;

    nlohmann::json j;
    j["data"] = {{"kind", data.isCurve() ? "curve" : "max_force"},
                 {"file", std::filesystem::absolute(data.isCurve() ? o.curvePath : o.measuredPath)},
                 {"points", data.isCurve() ? data.curve.size() : data.maxForces.size()}};
    j["fitted"] = constantsJson(r.fitted, r.fittedConstants);
    std::vector<Constant> held;
    for (Constant k : everyConstant())
        if (std::find(r.fittedConstants.begin(), r.fittedConstants.end(), k) ==
            r.fittedConstants.end())
            held.push_back(k);
    j["held"] = constantsJson(r.fitted, held);
    const MaterialConfig* pellet = c.material("pellet");
    j["pellet_wall_friction"] = 0.5 * ((pellet ? pellet->material.friction : 0.0) +
                                       r.fitted[static_cast<std::size_t>(Constant::kWallFriction)]);
    j["residual_log_rms"] = r.residualLogRms;
    j["residual_points"] = r.residual.size();
    for (std::size_t e = 0; e < r.evidence.size(); ++e)
        j["residual_log_rms_by_evidence"][evidenceName(r.evidence[e])] = r.evidenceLogRms[e];
    for (std::size_t i = 0; i < r.fittedConstants.size(); ++i) {
        const std::string name = constantName(r.fittedConstants[i]);
        const double value = r.fitted[static_cast<std::size_t>(r.fittedConstants[i])];
        j["uncertainty"][name] = {{"standard_error", r.standardError[i]},
                                  {"relative", r.standardError[i] / std::abs(value)}};
        for (std::size_t k = 0; k < r.fittedConstants.size(); ++k)
            j["correlation"][name][constantName(r.fittedConstants[k])] = r.correlation[i][k];
    }
    j["uncertainty_method"] =
        "linearized least squares: the Jacobian of the residuals at the fit (each constant moved "
        "by 0.02 of its search range), standard errors from sigma^2 (J^T J)^-1; a lower bound, as "
        "the points of one curve are not independent";
    const StartResult& best = r.starts[static_cast<std::size_t>(r.best)];
    for (const StageResult& s : best.stages) {
        nlohmann::json names = nlohmann::json::array();
        for (Constant k : s.stage.constants) names.push_back(constantName(k));
        j["stages"].push_back({{"evidence", evidenceName(s.stage.evidence)},
                               {"constants", names},
                               {"trials", s.evaluations},
                               {"stop", stopReasonName(s.stop)},
                               {"log_rms", s.objective}});
    }
    for (const StartResult& s : r.starts)
        j["starts"].push_back({{"start", constantsJson(s.start, r.fittedConstants)},
                               {"fitted", constantsJson(s.fitted, r.fittedConstants)},
                               {"final_stage_log_rms", s.stages.back().objective},
                               {"trials", s.trials.size()}});
    j["best_start"] = r.best;
    j["stop_rules"] = {{"max_trials_per_stage", settings.rules.maxEvaluations},
                       {"x_tolerance", settings.rules.xTolerance},
                       {"f_tolerance", settings.rules.fTolerance},
                       {"initial_step", settings.rules.initialStep}};
    j["trials"] = r.simulations;
    if (!data.isCurve()) {
        for (const PressPoint& p : data.maxForces) {
            j["measured_thickness_m"].push_back(p.thickness);
            j["measured_force_N"].push_back(p.force);
            j["simulated_force_N"].push_back(
                simulatedAt(r.curve, r.curve.upper, Branch::kLoading, p.thickness));
        }
    }
    j["ranks"] = r.ranks;
    j["tablets"] = r.simulations;
    j["tablets_per_rank"] = r.simulationsPerRank;
    j["wall_time_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    RunConfig calibrated = c;
    applyConstants(calibrated, r.fitted);
    calibrated.name = c.name + "_calibrated";
    writeFileAtomically(dir + "/calibration_trials.csv", trialsCsv(r));
    writeFileAtomically(dir + "/fitted_curve.csv", comparisonCsv(r, data));
    writeFileAtomically(dir + "/simulated_curve.csv", simulatedCurveCsv(r.curve));
    writeFileAtomically(dir + "/calibrated.toml",
                        "# " + c.name + " with the constants `tabletsim calibrate` fitted (" +
                            "calibration.json)\n" + configToml(calibrated));
    writeFileAtomically(dir + "/calibration.json", j.dump(2) + "\n");
    std::printf("fit (log-rms %.4f over %zu points):", r.residualLogRms, r.residual.size());
    for (std::size_t i = 0; i < r.fittedConstants.size(); ++i)
        std::printf(" %s = %.6g ± %.2g", constantName(r.fittedConstants[i]).c_str(),
                    r.fitted[static_cast<std::size_t>(r.fittedConstants[i])], r.standardError[i]);
    std::printf("\n  %s/calibration.json, calibrated.toml, fitted_curve.csv\n",
                std::filesystem::absolute(dir).c_str());
    return kExitOk;
}

}  // namespace tabletsim
