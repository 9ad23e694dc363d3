// app/calibrate_command.cpp — `tabletsim calibrate`: Eq. 1's constants fitted to a press's max
// force against thickness (calibration.json, calibration.csv).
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
#include "io/run_directory.h"
#include "io/state_file.h"
#include "io/tables.h"
#include "scenario/calibration.h"
#include "scenario/die.h"

namespace tabletsim {

namespace {

/// Reads a press table: columns thickness_mm and max_force_kN, one tablet (or mean) per row.
std::vector<PressPoint> readPressTable(const std::string& path) {
    std::vector<PressPoint> points;
    for (const TableRow& row : readNumericTable(path)) {
        if (!row.count("thickness_mm") || !row.count("max_force_kN"))
            throw ConfigError(path +
                              ": needs columns thickness_mm and max_force_kN (e.g. "
                              "examples/paper/table1_measured.csv)");
        points.push_back({1e-3 * row.at("thickness_mm"), 1e3 * row.at("max_force_kN")});
    }
    if (points.size() < 2)
        throw ConfigError(path +
                          ": fewer than 2 measured tablets; the fit needs at least 2 thicknesses");
    return points;
}

}  // namespace

int calibrateCommand(const CalibrateOptions& o, const Ranks& ranks) {
    RunConfig c = loadConfig(o.configPath);
    const std::vector<PressPoint> measured = readPressTable(o.measuredPath);
    CalibrationGrid grid;
    auto takeGrid = [](const char* option, const std::vector<double>& given,
                       std::vector<double>& into) {
        for (double v : given)
            if (!(v > 0.0) || !std::isfinite(v))
                throw ConfigError(std::string("calibrate ") + option + ": " + std::to_string(v) +
                                  " is not a positive number; give positive values separated by "
                                  "commas, e.g. " +
                                  option + " 20000,30000");
        if (!given.empty()) into = given;
    };
    takeGrid("--a", o.gridA, grid.a);
    takeGrid("--share", o.gridShare, grid.expShare);
    const std::string dir = outputDirectory(o.outDir, "runs/" + c.name + "_calibration");
    if (o.jobs < 0)
        throw ConfigError("calibrate --jobs: " + std::to_string(o.jobs) +
                          " is negative; give the number of trials to run at once (0 = one per "
                          "core)");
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
    auto say = [&](const CalibrationCandidate& cand) {
        if (o.quiet) return;
        std::fprintf(stderr,
                     "a = %6.0f /m, share = %5.2f: k = %8.2f N/m, A = %.3e N, log-rms %.3f;",
                     cand.a, cand.expShare, cand.law.k, cand.law.A, cand.logRms);
        for (double f : cand.force) std::fprintf(stderr, " %.2f", f / 1e3);
        std::fprintf(stderr, " kN (%.0f s)\n", cand.wallTime);
    };
    const CalibrationResult r =
        calibrateContactLaw(c, fill, measured, grid, ranks.sharing(parallel, o.threads), say);
    if (ranks.rank() != 0) return kExitOk;
    std::ostringstream csv;
    csv << "a_per_m,exp_share,k_N_per_m,A_N,logrms";
    for (const PressPoint& p : measured) csv << ",F_" << 1e3 * p.thickness << "mm_kN";
    csv << ",wall_time_s\n";
    for (const CalibrationCandidate& cand : r.candidates) {
        csv << cand.a << "," << cand.expShare << "," << cand.law.k << "," << cand.law.A << ","
            << cand.logRms;
        for (double f : cand.force) csv << "," << f / 1e3;
        csv << "," << cand.wallTime << "\n";
    }
    writeFileAtomically(dir + "/calibration.csv", csv.str());
    const CalibrationCandidate& best = r.candidates[r.best];
    nlohmann::json j = {{"measured_thickness_m", nlohmann::json::array()},
                        {"measured_force_N", nlohmann::json::array()},
                        {"k", best.law.k},
                        {"a", best.law.a},
                        {"A", best.law.A},
                        {"B", best.law.B},
                        {"log_rms", best.logRms},
                        {"simulated_force_N", best.force}};
    std::vector<int> perRank(static_cast<std::size_t>(r.ranks), 0);
    for (int rank : r.rankOf) ++perRank[static_cast<std::size_t>(rank)];
    j["ranks"] = r.ranks;
    j["tablets"] = r.candidates.size();
    j["tablets_per_rank"] = perRank;
    j["wall_time_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (const PressPoint& p : measured) {
        j["measured_thickness_m"].push_back(p.thickness);
        j["measured_force_N"].push_back(p.force);
    }
    writeFileAtomically(dir + "/calibration.json", j.dump(2) + "\n");
    std::printf("best fit (log-rms %.3f): [materials.pellet] k = %.6g  a = %.6g  A = %.6g\n",
                best.logRms, best.law.k, best.law.a, best.law.A);
    std::printf("  %s/calibration.csv, calibration.json\n", std::filesystem::absolute(dir).c_str());
    return kExitOk;
}

}  // namespace tabletsim
