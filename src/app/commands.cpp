// app/commands.cpp — the CLI's commands: load config, run scenarios, write the run directory.
#include "app/commands.h"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <numeric>
#include <sstream>
#include <thread>

#include "analysis/compaction.h"
#include "analysis/statistics.h"
#include "core/errors.h"
#include "io/checkpoint.h"
#include "io/config.h"
#include "io/csv.h"
#include "io/field_writer.h"
#include "io/run_directory.h"
#include "io/series_writer.h"
#include "io/state_file.h"
#include "io/vtk_writer.h"
#include "scenario/build.h"
#include "scenario/calibration.h"
#include "scenario/config_keys.h"
#include "scenario/die.h"
#include "scenario/free_run.h"

namespace tabletsim {

namespace {

/// One progress line on stderr, at most once a second: phase, simulated time, steps/s, ETA.
class ProgressLine {
  public:
    explicit ProgressLine(bool quiet) : mQuiet(quiet), mStart(std::chrono::steady_clock::now()) {}
    void operator()(const std::string& phase, double t, double tEnd, std::int64_t steps) {
        if (mQuiet) return;
        const auto now = std::chrono::steady_clock::now();
        if (now - mLast < std::chrono::seconds(1)) return;
        mLast = now;
        const double elapsed = std::chrono::duration<double>(now - mStart).count();
        const double rate = elapsed > 0 ? static_cast<double>(steps) / elapsed : 0.0;
        if (phase == "fill") {
            // The fill ends when the bed settles, which cannot be foreseen: no ETA.
            std::fprintf(stderr,
                         "\r%-9s t = %8.5f s (settling; gives up at %.2f s)  %9.0f steps/s   ",
                         phase.c_str(), t, tEnd, rate);
        } else {
            const double eta = t > 0 ? elapsed * (tEnd - t) / t : 0.0;
            std::fprintf(stderr, "\r%-9s t = %8.5f of %.4f s  %9.0f steps/s  ETA %6.0f s   ",
                         phase.c_str(), t, tEnd, rate, eta);
        }
        std::fflush(stderr);
        mPrinted = true;
    }
    void done() {
        if (mPrinted && !mQuiet) std::fprintf(stderr, "\n");
        mPrinted = false;
    }
    /// A one-line message between progress lines (not when quiet).
    void note(const std::string& text) {
        if (mQuiet) return;
        done();
        std::fprintf(stderr, "%s\n", text.c_str());
    }

  private:
    bool mQuiet;
    bool mPrinted = false;
    std::chrono::steady_clock::time_point mStart, mLast{};
};

RunConfig loadOrDefault(const std::string& path) {
    if (path.empty()) {
        RunConfig c;
        auto problems = validate(c);
        if (!problems.empty()) throw ConfigProblems("built-in default", problems);
        return c;
    }
    return loadConfig(path);
}

nlohmann::json fillSummary(const FillReport& r) {
    return {{"n_particles", r.particles},
            {"particles_generated", r.generated},
            {"particles_scraped", r.removed},
            {"fill_height_m", r.bed.fillHeight},
            {"packing_fraction", r.bed.packingFraction},
            {"core_packing_fraction", r.bed.corePackingFraction},
            {"mean_coordination", r.bed.meanCoordination},
            {"mean_wall_coordination", r.bed.meanWallCoordination},
            {"solid_height_m", r.bed.solidHeight},
            {"sphere_volume_m3", r.bed.sphereVolume},
            {"fill_time_s", r.simulatedTime},
            {"fill_steps", r.steps},
            {"fill_wall_time_s", r.wallTime},
            {"bed_above_table", r.bedAboveTable}};
}

nlohmann::json compressionSummary(const CompressionReport& r, double forceScale) {
    const double toKn = 1.0 / forceScale / 1e3;
    return {{"h_min_m", r.minSeparation},
            {"upper_punch_start_m", r.startZ},
            {"max_upper_force_N", r.maxUpperForce},
            {"max_upper_force_press_kN", r.maxUpperForce * toKn},
            {"max_lower_force_N", r.maxLowerForce},
            {"max_lower_force_press_kN", r.maxLowerForce * toKn},
            {"max_die_radial_force_N", r.maxDieRadialForce},
            {"upper_punch_z_at_max_force_m", r.upperZAtMaxForce},
            {"time_of_max_force_s", r.timeOfMaxForce},
            {"bonds_at_max", r.bondsAtMax},
            {"bonds_final", r.bondsFinal},
            {"bonds_formed", r.bondsFormed},
            {"bonds_reformed", r.bondsReformed},
            {"bonds_broken", r.bondsBroken},
            {"S_t", r.strengthFinal},
            {"S_t_at_max", r.strengthAtMax},
            {"release_time_s", r.releaseTime},
            {"compression_time_s", r.simulatedTime},
            {"compression_steps", r.steps},
            {"compression_wall_time_s", r.wallTime},
            {"compression_dt_min_s", r.minStep},
            {"compression_dt_max_s", r.maxStep}};
}

/// broken_bonds.csv: one row per bond that broke (time, ids, midpoint, F_BMax).
void writeBrokenBonds(const std::string& path, const std::vector<BrokenBond>& log) {
    std::ostringstream o;
    o << "t,id_a,id_b,x,y,z,F_BMax_N\n";
    char line[256];
    for (const BrokenBond& b : log) {
        std::snprintf(line, sizeof line, "%.10g,%d,%d,%.10g,%.10g,%.10g,%.10g\n", b.time, b.idA,
                      b.idB, b.position.x(), b.position.y(), b.position.z(), b.breakForce);
        o << line;
    }
    writeFileAtomically(path, o.str());
}

/// Set by SIGINT/SIGTERM; the step loops finish their step, checkpoint and stop.
volatile std::sig_atomic_t gStopRequested = 0;

extern "C" void requestStop(int) {
    gStopRequested = 1;
}

/// Installs the SIGINT/SIGTERM handlers for the lifetime of a run.
struct StopOnSignal {
    StopOnSignal() {
        gStopRequested = 0;
        std::signal(SIGINT, requestStop);
        std::signal(SIGTERM, requestStop);
    }
    ~StopOnSignal() {
        std::signal(SIGINT, SIG_DFL);
        std::signal(SIGTERM, SIG_DFL);
    }
};

/// The compaction analyses of docs/model.md ("Compaction analysis") as summary keys, in
/// press-equivalent units: Heckel, Kawakita, works, elastic recovery, transmission, bond
/// statistics.
nlohmann::json compactionAnalysisSummary(const CompressionReport& r, const State& s,
                                         double forceScale, double dieRadius) {
    nlohmann::json j;
    const double area = kPi * dieRadius * dieRadius;
    std::vector<CompactionPoint> loading;
    std::vector<double> z, f;
    double maxDensity = 0.0;
    for (const SeriesRow& row : r.series) {
        z.push_back(row.upperPunchZ);
        f.push_back(row.upperForce / forceScale);
        maxDensity = std::max(maxDensity, row.relativeDensity);
        if (row.time <= r.timeOfMaxForce)
            loading.push_back(
                {row.upperPunchZ, row.upperForce / forceScale / area, row.relativeDensity});
    }
    const HeckelResult h = heckel(loading);
    const KawakitaResult k = kawakita(loading);
    const CompactionWork w = compactionWork(z, f);
    j["relative_density_max"] = maxDensity;
    j["heckel_yield_pressure_MPa"] = h.yieldPressure / 1e6;
    j["heckel_intercept"] = h.line.intercept;
    j["heckel_r2"] = h.line.r2;
    j["heckel_points"] = h.line.points;
    j["kawakita_a"] = k.a;
    j["kawakita_1_over_b_MPa"] = k.oneOverB / 1e6;
    j["kawakita_r2"] = k.line.r2;
    j["work_loading_J"] = w.loading;
    j["work_unloading_J"] = w.unloading;
    j["work_net_J"] = w.net;
    j["plasticity"] = w.plasticity;
    j["transmission_lower_over_upper"] =
        r.maxUpperForce > 0 ? r.maxLowerForce / r.maxUpperForce : 0;
    // Elastic recovery in the die: how far the tablet pushed the punch back before letting go.
    if (r.releaseTime >= 0.0) {
        double zRelease = r.minSeparation;
        for (const SeriesRow& row : r.series)
            if (row.time <= r.releaseTime) zRelease = row.upperPunchZ;
        j["elastic_recovery_in_die"] = (zRelease - r.minSeparation) / r.minSeparation;
    }
    // Bonds at the end: strength distribution, bonds per particle, where bonding began (the
    // first-formed 10 %, at their current midpoints).
    const BondStore& b = s.bonds;
    std::vector<int> live = b.byKey();
    std::vector<double> strengths;
    for (int q : live) strengths.push_back(b.breakForce[q]);
    const MeanSd st = meanSd(strengths);
    j["bond_strength_mean_N"] = st.mean;
    j["bond_strength_sd_N"] = st.sd;
    j["bonds_per_particle"] =
        s.particles.size() > 0 ? 2.0 * static_cast<double>(live.size()) / s.particles.size() : 0.0;
    j["reformings_per_bond_formed"] =
        b.formed > 0 ? static_cast<double>(b.reformed) / static_cast<double>(b.formed) : 0.0;
    std::stable_sort(live.begin(), live.end(),
                     [&](int x, int y) { return b.formTime[x] < b.formTime[y]; });
    const std::size_t first = std::max<std::size_t>(1, live.size() / 10);
    if (!live.empty()) {
        const std::vector<int> byId = indexById(s.particles);
        double rSum = 0.0, hSum = 0.0;
        for (std::size_t q = 0; q < first && q < live.size(); ++q) {
            const Vec3 mid = 0.5 * (s.particles.position.col(byId[b.idA[live[q]]]) +
                                    s.particles.position.col(byId[b.idB[live[q]]]));
            rSum += std::hypot(mid.x(), mid.y());
            hSum += mid.z();
        }
        j["first_bonds_mean_r_m"] = rSum / static_cast<double>(first);
        j["first_bonds_mean_h_m"] = hSum / static_cast<double>(first);
    }
    return j;
}

/// The partial compaction report of a checkpoint, with the warnings its start gave.
CompressionReport resumedReport(const Checkpoint& cp) {
    CompressionReport r = cp.report;
    r.warnings = cp.summary.value("compression_warnings", std::vector<std::string>{});
    return r;
}

/// Fill (or adopt a saved fill, or continue from a checkpoint), compress, write fill_state.h5,
/// checkpoint.h5, series.csv/h5 and frames into dir. Returns the summary keys of the die case;
/// throws Interrupted (after writing a checkpoint) when a stop request ends the cycle early.
nlohmann::json runDieCase(const RunConfig& c, const std::string& dir, const State* fill,
                          const Checkpoint* resume, std::int64_t stopAfterStep,
                          ProgressLine& progress, ResolvedValues& resolved,
                          std::vector<std::string>& warnings) {
    nlohmann::json summary = resume ? resume->summary : nlohmann::json::object();
    DieSimulation sim(c);
    std::unique_ptr<VtkFrameWriter> vtk;
    std::vector<FrameSink*> sinks;
    if (c.output.frames) {
        vtk = std::make_unique<VtkFrameWriter>(dir, c.name);
        sinks.push_back(vtk.get());
    }
    std::unique_ptr<FieldFrameWriter> fields;
    if (c.output.fields) {
        fields = std::make_unique<FieldFrameWriter>(
            dir, c.name, FieldSettings{c.output.voxelSize, c.output.kernelWidth},
            c.output.fieldInterval);
        sinks.push_back(fields.get());
    }
    if (resume) {
        if (vtk && resume->outputs.contains("vtk")) vtk->restore(resume->outputs.at("vtk"));
        if (fields && resume->outputs.contains("fields"))
            fields->restore(resume->outputs.at("fields"));
    }
    const std::string checkpointPath = dir + "/checkpoint.h5";
    auto writeCheckpointNow = [&](RunPhase phase) {
        const auto start = std::chrono::steady_clock::now();
        Checkpoint cp;
        cp.phase = phase;
        cp.configToml = resolvedConfigToml(
            c,
            {sim.model().timeStep.maxStep, sim.model().timeStep.stiffnessFactor, sim.model().skin});
        cp.state = sim.state();
        cp.progress = sim.compressionProgress();
        cp.report = sim.compressionReport();
        cp.rng = sim.rng().state();
        cp.summary = summary;
        cp.summary["compression_warnings"] = sim.compressionReport().warnings;
        if (vtk) cp.outputs["vtk"] = vtk->save();
        if (fields) cp.outputs["fields"] = fields->save();
        writeCheckpoint(checkpointPath, cp, c.name);
        const double seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        progress.note("checkpoint written (" + std::string(phaseName(phase)) +
                      ", t = " + std::to_string(sim.state().time) + " s, " +
                      std::to_string(static_cast<int>(1e3 * seconds)) + " ms)");
    };
    RunControl control;
    control.stopRequested = &gStopRequested;
    control.checkpointInterval = c.output.checkpointInterval;
    control.checkpoint = [&] { writeCheckpointNow(RunPhase::kCompressing); };
    control.stopAfterStep = stopAfterStep;
    sim.setControl(control);

    const bool resumeCycle = resume && resume->phase == RunPhase::kCompressing;
    if (resume) sim.rng().setState(resume->rng);
    if (!resumeCycle) {
        const FillReport fr =
            resume ? sim.adoptFill(resume->state)
                   : (fill ? sim.adoptFill(*fill) : sim.fill(sinks, std::ref(progress)));
        progress.done();
        if (!fill && !resume) writeStateFile(dir + "/fill_state.h5", sim.state(), c.name);
        for (const std::string& w : fr.warnings) {
            warnings.push_back(w);
            std::fprintf(stderr, "warning: %s\n", w.c_str());
        }
        if (!resume) {
            summary.update(fillSummary(fr));
            summary["fill_warnings"] = fr.warnings;
            writeCheckpointNow(RunPhase::kFilled);
        }
    } else {
        for (const auto& w : summary.value("fill_warnings", std::vector<std::string>{}))
            warnings.push_back(w);
    }
    if (c.compression.enabled) {
        SeriesWriter series(dir, c.output.forceScale, c.name);
        if (resumeCycle)
            for (const SeriesRow& row : resume->report.series) series.add(row);
        const SeriesFn onRow = [&](const SeriesRow& row) { series.add(row); };
        const CompressionReport comp =
            resumeCycle
                ? sim.resumeCompression(resume->state, resume->progress, resumedReport(*resume),
                                        sinks, onRow, std::ref(progress))
                : sim.compress(sinks, onRow, std::ref(progress));
        progress.done();
        for (const std::string& w : comp.warnings) {
            warnings.push_back(w);
            std::fprintf(stderr, "warning: %s\n", w.c_str());
        }
        if (comp.interrupted)
            throw Interrupted("stopped at t = " + std::to_string(sim.state().time) +
                              " s of the compaction (step " + std::to_string(sim.state().steps) +
                              "); checkpoint written to " + checkpointPath +
                              ". Continue with: tabletsim resume " + dir);
        series.finish();
        writeBrokenBonds(dir + "/broken_bonds.csv", sim.state().bonds.brokenLog);
        summary.update(compressionSummary(comp, c.output.forceScale));
        summary.update(
            compactionAnalysisSummary(comp, sim.state(), c.output.forceScale, sim.dieRadius()));
    }
    summary.erase("fill_warnings");
    summary.erase("compression_warnings");
    writeCheckpointNow(RunPhase::kDone);
    summary["steps"] = sim.state().steps;
    summary["simulated_time_s"] = sim.state().time;
    if (vtk) {
        summary["vtk_frames"] = vtk->framesWritten();
        summary["vtk_writer_wall_time_s"] = vtk->seconds();
    }
    if (fields) {
        summary["field_frames"] = fields->framesWritten();
        summary["field_writer_wall_time_s"] = fields->seconds();
    }
    resolved = {sim.model().timeStep.maxStep, sim.model().timeStep.stiffnessFactor,
                sim.model().skin};
    return summary;
}

}  // namespace

int reportCommand(const std::string& directory, const std::string& measuredCurve) {
    const std::string python = "/usr/bin/python3";
    const std::string script = std::string(TABLETSIM_SOURCE_DIR) + "/viz/report.py";
    if (!std::filesystem::exists(python) || !std::filesystem::exists(script))
        throw ConfigError("report: needs " + python + " (Debian's, with python3-matplotlib) and " +
                          script + "; run scripts/setup");
    std::vector<std::string> args{python, script, directory};
    if (!measuredCurve.empty()) args.insert(args.end(), {"--measured-curve", measuredCurve});
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    execv(python.c_str(), argv.data());
    throw IoError("report: cannot start " + python + " (" + std::strerror(errno) + ")");
}

int checkCommand(const std::string& configPath) {
    const RunConfig c = loadConfig(configPath);
    std::printf("%s: OK (%s scenario, %s unloading)\n", configPath.c_str(),
                c.scenario == Scenario::kDie ? "die" : "free",
                c.unloading == Unloading::kPaper ? "paper" : "plastic");
    return kExitOk;
}

int configReferenceCommand() {
    std::fputs(configReference().c_str(), stdout);
    return kExitOk;
}

namespace {

/// A run in dir from config c: fresh, or continuing a checkpoint. Returns the exit code.
int executeRun(RunConfig c, const std::string& dir, const RunOptions& o, const Checkpoint* resume) {
    if (o.threads >= 0) c.threads = o.threads;
    if (c.threads > 0) omp_set_num_threads(c.threads);
    const auto wallStart = std::chrono::steady_clock::now();
    ProgressLine progress(o.quiet);
    StopOnSignal stopOnSignal;
    nlohmann::json summary = {
        {"name", c.name},
        {"seed", c.seed},
        {"threads", omp_get_max_threads()},
        {"scenario", c.scenario == Scenario::kDie ? "die" : "free"},
        {"unloading", c.unloading == Unloading::kPaper ? "paper" : "plastic"}};
    ResolvedValues resolved;
    std::vector<std::string> warnings;
    // The config first, so an interrupted fill can be rerun by `tabletsim resume`.
    if (!resume) writeFileAtomically(dir + "/config.resolved.toml", resolvedConfigToml(c, {}));

    if (c.scenario == Scenario::kFree) {
        State state = buildFreeState(c);
        Workspace ws;
        TrajectoryCsvWriter trajectories(dir + "/trajectories.csv");
        std::unique_ptr<VtkFrameWriter> vtk;
        std::unique_ptr<IntervalSink> vtkEvery;
        std::vector<FrameSink*> sinks{&trajectories};
        if (c.output.frames && c.output.interval > 0.0) {
            vtk = std::make_unique<VtkFrameWriter>(dir, c.name);
            vtkEvery = std::make_unique<IntervalSink>(*vtk, c.output.interval);
            sinks.push_back(vtkEvery.get());
        }
        const FreeRunResult r = runFree(c, state, ws, sinks);
        summary["n_particles"] = state.particles.size();
        summary["steps"] = r.steps;
        summary["simulated_time_s"] = r.simulatedTime;
        resolved = {r.model.timeStep.maxStep, r.model.timeStep.stiffnessFactor, r.model.skin};
    } else {
        const std::unique_ptr<State> fill =
            o.fromFill.empty() ? nullptr : std::make_unique<State>(readStateFile(o.fromFill));
        summary.update(
            runDieCase(c, dir, fill.get(), resume, o.stopAfterStep, progress, resolved, warnings));
        if (!resume) summary["fill_from"] = o.fromFill;
    }
    summary["dt_max_s"] = resolved.maxStep;
    summary["stiffness_factor"] = resolved.stiffnessFactor;
    summary["wall_time_s"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    summary["warnings"] = warnings;
    writeFileAtomically(dir + "/config.resolved.toml", resolvedConfigToml(c, resolved));
    writeSummary(dir, summary);
    if (!o.quiet) {
        std::printf("run %s finished: %s\n", c.name.c_str(),
                    std::filesystem::absolute(dir).c_str());
        std::printf(
            "  summary.json, config.resolved.toml%s%s\n",
            c.scenario == Scenario::kDie && c.compression.enabled ? ", series.csv, series.h5" : "",
            c.output.frames ? ", particles.pvd and walls.pvd (open in ParaView)" : "");
        if (summary.contains("max_upper_force_N"))
            std::printf(
                "  max upper punch force %.3f N (%.2f kN press-equivalent), %d bonds at the end, "
                "S_t = %.4g N\n",
                summary["max_upper_force_N"].get<double>(),
                summary["max_upper_force_press_kN"].get<double>(),
                summary["bonds_final"].get<int>(), summary["S_t"].get<double>());
        if (c.scenario == Scenario::kFree) std::printf("  trajectories.csv\n");
    }
    return kExitOk;
}

}  // namespace

int runCommand(const RunOptions& o) {
    const RunConfig c = loadOrDefault(o.configPath);
    const std::string dir = o.outDir.empty() ? "runs/" + c.name : o.outDir;
    prepareRunDirectory(dir, o.overwrite);
    return executeRun(c, dir, o, nullptr);
}

int resumeCommand(const RunOptions& o) {
    const std::string& dir = o.outDir;
    const std::string checkpointPath = dir + "/checkpoint.h5";
    if (!std::filesystem::exists(checkpointPath)) {
        // Stopped during the fill (no checkpoint yet): the fill is deterministic, so rerun it.
        const std::string configPath = dir + "/config.resolved.toml";
        if (!std::filesystem::exists(configPath))
            throw ConfigError(dir +
                              ": neither checkpoint.h5 nor config.resolved.toml; is it a "
                              "run directory written by tabletsim run?");
        std::fprintf(stderr,
                     "resume: %s has no checkpoint (stopped during the fill); "
                     "running the case again from its config\n",
                     dir.c_str());
        const RunConfig c = loadConfig(configPath);
        prepareRunDirectory(dir, true);
        return executeRun(c, dir, o, nullptr);
    }
    const Checkpoint cp = readCheckpoint(checkpointPath);
    if (cp.phase == RunPhase::kDone) {
        std::printf(
            "resume: %s already finished (checkpoint.h5 is at the end of the cycle); "
            "nothing to do\n",
            dir.c_str());
        return kExitOk;
    }
    const RunConfig c = parseConfig(cp.configToml, checkpointPath + " (config)");
    if (!o.quiet)
        std::fprintf(stderr, "resume: %s from the checkpoint at t = %.6f s (%s)\n", dir.c_str(),
                     cp.state.time, phaseName(cp.phase));
    return executeRun(c, dir, o, &cp);
}

namespace {

/// A CSV as rows of named columns (reference tables of the paper).
std::vector<std::map<std::string, double>> readTable(const std::string& path) {
    std::vector<std::map<std::string, double>> rows;
    if (path.empty()) return rows;
    std::ifstream in(path);
    if (!in) throw ConfigError(path + ": cannot open the table; check the path");
    std::string line;
    std::getline(in, line);
    std::vector<std::string> header;
    std::stringstream hs(line);
    for (std::string cell; std::getline(hs, cell, ',');) header.push_back(cell);
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::map<std::string, double> row;
        size_t k = 0;
        for (std::string cell; std::getline(ss, cell, ',') && k < header.size(); ++k) {
            try {
                row[header[k]] = std::stod(cell);
            } catch (const std::exception&) {
                throw ConfigError(path + ": \"" + cell + "\" in column " + header[k] +
                                  " is not a number");
            }
        }
        if (!row.empty()) rows.push_back(row);
    }
    return rows;
}

const std::map<std::string, double>* rowAt(const std::vector<std::map<std::string, double>>& rows,
                                           double thicknessMm) {
    for (const auto& r : rows)
        if (r.count("thickness_mm") && std::abs(r.at("thickness_mm") - thicknessMm) < 1e-6)
            return &r;
    return nullptr;
}

/// Reads a press table: columns thickness_mm and max_force_kN, one tablet (or mean) per row.
std::vector<PressPoint> readPressTable(const std::string& path) {
    std::vector<PressPoint> points;
    for (const auto& row : readTable(path)) {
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

int calibrateCommand(const CalibrateOptions& o) {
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
    const std::string dir = o.outDir.empty() ? "runs/" + c.name + "_calibration" : o.outDir;
    prepareRunDirectory(dir, true);
    ProgressLine progress(o.quiet);
    State fill;
    if (o.fromFill.empty()) {
        DieSimulation sim(c);
        sim.fill({}, std::ref(progress));
        progress.done();
        fill = sim.state();
        writeStateFile(dir + "/fill_state.h5", fill, c.name);
    } else {
        fill = readStateFile(o.fromFill);
    }
    if (o.jobs < 0)
        throw ConfigError("calibrate --jobs: " + std::to_string(o.jobs) +
                          " is negative; give the number of trials to run at once (0 = one per "
                          "core)");
    const int parallel = o.jobs > 0 ? o.jobs : std::max(1, omp_get_num_procs());
    std::ofstream csv(dir + "/calibration.csv");
    csv << "a_per_m,exp_share,k_N_per_m,A_N,logrms";
    for (const PressPoint& p : measured) csv << ",F_" << 1e3 * p.thickness << "mm_kN";
    csv << ",wall_time_s\n";
    auto report = [&](const CalibrationCandidate& cand) {
        csv << cand.a << "," << cand.expShare << "," << cand.law.k << "," << cand.law.A << ","
            << cand.logRms;
        for (double f : cand.force) csv << "," << f / 1e3;
        csv << "," << cand.wallTime << "\n";
        csv.flush();
        if (!o.quiet) {
            std::fprintf(stderr,
                         "a = %6.0f /m, share = %5.2f: k = %8.2f N/m, A = %.3e N, log-rms %.3f;",
                         cand.a, cand.expShare, cand.law.k, cand.law.A, cand.logRms);
            for (double f : cand.force) std::fprintf(stderr, " %.2f", f / 1e3);
            std::fprintf(stderr, " kN (%.0f s)\n", cand.wallTime);
        }
    };
    const CalibrationResult r = calibrateContactLaw(c, fill, measured, grid, parallel, report);
    const CalibrationCandidate& best = r.candidates[r.best];
    nlohmann::json j = {{"measured_thickness_m", nlohmann::json::array()},
                        {"measured_force_N", nlohmann::json::array()},
                        {"k", best.law.k},
                        {"a", best.law.a},
                        {"A", best.law.A},
                        {"B", best.law.B},
                        {"log_rms", best.logRms},
                        {"simulated_force_N", best.force}};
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

namespace {

std::string pm(double mean, double sd, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f ± %.*f", digits, mean, digits, sd);
    return buf;
}

}  // namespace

int seriesCommand(const RunOptions& o) {
    const RunConfig base = loadConfig(o.configPath);
    if (base.series.seeds.empty() || base.series.thicknesses.empty())
        throw ConfigError(o.configPath +
                          ": [series] needs seeds = [...] and thicknesses = [...]; see "
                          "examples/paper/series.toml");
    const std::string dir = o.outDir.empty() ? "runs/" + base.name : o.outDir;
    prepareRunDirectory(dir, o.overwrite);
    const auto start = std::chrono::steady_clock::now();
    const int workers = std::max(1, omp_get_num_procs());
    std::mutex lock;
    auto runParallel = [&](size_t count, const std::function<void(size_t)>& job) {
        size_t next = 0;
        std::vector<std::thread> threads;
        std::exception_ptr failure;
        for (int w = 0; w < workers; ++w)
            threads.emplace_back([&] {
                omp_set_num_threads(1);  // one run per core; results do not depend on threads
                for (;;) {
                    size_t j;
                    {
                        std::lock_guard<std::mutex> g(lock);
                        if (next >= count || failure) return;
                        j = next++;
                    }
                    try {
                        job(j);
                    } catch (...) {
                        std::lock_guard<std::mutex> g(lock);
                        if (!failure) failure = std::current_exception();
                    }
                }
            });
        for (auto& t : threads) t.join();
        if (failure) std::rethrow_exception(failure);
    };
    auto say = [&](const std::string& text) {
        if (o.quiet) return;
        std::lock_guard<std::mutex> g(lock);
        std::fprintf(stderr, "%s\n", text.c_str());
    };
    // 1. One fill per packing.
    std::vector<State> fills(base.series.seeds.size());
    runParallel(fills.size(), [&](size_t k) {
        RunConfig c = base;
        c.seed = base.series.seeds[k];
        c.compression.enabled = false;
        DieSimulation sim(c);
        const FillReport r = sim.fill({});
        fills[k] = sim.state();
        writeStateFile(dir + "/fill_seed" + std::to_string(c.seed) + ".h5", fills[k], c.name);
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "fill seed %llu: %d particles, height %.3f mm, packing %.3f, %.0f s",
                      static_cast<unsigned long long>(c.seed), r.particles, 1e3 * r.bed.fillHeight,
                      r.bed.packingFraction, r.wallTime);
        say(buf);
    });
    // 2. Every tablet from its packing's fill.
    struct Job {
        size_t seed;
        double h;
    };
    std::vector<Job> jobs;
    for (size_t k = 0; k < fills.size(); ++k)
        for (double h : base.series.thicknesses) jobs.push_back({k, h});
    std::vector<nlohmann::json> results(jobs.size());
    // Thinnest tablets first: they take the most steps, so the tablets left when a core runs out
    // of work are short ones and the other core waits less at the end. Results keep their job's
    // place, so the table (and its sums) do not depend on this order.
    std::vector<size_t> order(jobs.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return jobs[a].h < jobs[b].h; });
    runParallel(jobs.size(), [&](size_t next) {
        const size_t j = order[next];
        RunConfig c = base;
        c.seed = base.series.seeds[jobs[j].seed];
        c.compression.minSeparation = jobs[j].h;
        char sub[64];
        std::snprintf(sub, sizeof sub, "seed%llu_h%.2fmm", static_cast<unsigned long long>(c.seed),
                      1e3 * jobs[j].h);
        c.name = base.name + "_" + sub;
        const std::string runDir = dir + "/" + sub;
        prepareRunDirectory(runDir, true);
        ProgressLine quiet(true);
        ResolvedValues resolved;
        std::vector<std::string> warnings;
        nlohmann::json summary = {{"name", c.name}, {"seed", c.seed}, {"threads", 1}};
        summary.update(
            runDieCase(c, runDir, &fills[jobs[j].seed], nullptr, -1, quiet, resolved, warnings));
        summary["warnings"] = warnings;
        writeFileAtomically(runDir + "/config.resolved.toml", resolvedConfigToml(c, resolved));
        writeSummary(runDir, summary);
        results[j] = summary;
        char buf[200];
        std::snprintf(buf, sizeof buf, "%s: max force %.2f kN, %d bonds, S_t %.4g N, %.0f s", sub,
                      summary["max_upper_force_press_kN"].get<double>(),
                      summary["bonds_final"].get<int>(), summary["S_t"].get<double>(),
                      summary["compression_wall_time_s"].get<double>());
        say(buf);
    });
    // 3. The table: per thickness, mean ± sd over packings; S_t scaled so the series mean is 10.
    std::vector<double> allStrength;
    for (const auto& r : results) allStrength.push_back(r["S_t"].get<double>());
    const std::vector<double> scaled = scaledToMean10(allStrength);
    const auto paper = readTable(base.series.paperTable);
    const auto measured = readTable(base.series.measuredTable);
    std::ofstream csv(dir + "/series_table.csv");
    csv << "thickness_mm,n,max_force_kN,max_force_sd_kN,bonds,bonds_sd,S_t_N,S_t_sd_N,S_t_rel,S_t_"
           "rel_sd,heckel_yield_pressure_MPa,heckel_yield_pressure_sd_MPa,plasticity,"
           "plasticity_sd\n";
    std::ostringstream md;
    md << "# " << base.name << ": " << base.series.seeds.size() << " packings × "
       << base.series.thicknesses.size()
       << " thicknesses\n\nMean ± sd over packings. Force: max upper punch force, press-equivalent "
       << "(simulated / force_scale = " << base.output.forceScale
       << "). S_t (rel.): scaled so the series mean is 10.\n\n"
       << "| thickness mm | max F kN | bonds | S_t N | S_t (rel.) | paper max F | paper bonds | "
          "paper S_t (rel.) | measured max F kN | measured strength (rel.) |\n"
       << "|---|---|---|---|---|---|---|---|---|---|\n";
    std::vector<double> thicknesses = base.series.thicknesses;
    std::sort(thicknesses.rbegin(), thicknesses.rend());
    std::ostringstream analysis;  // compaction analysis per thickness (docs/model.md)
    analysis << "\n| thickness mm | Heckel P_y MPa | plasticity |\n|---|---|---|\n";
    for (double h : thicknesses) {
        std::vector<double> force, bonds, strength, rel, yield, plasticity;
        for (size_t j = 0; j < jobs.size(); ++j) {
            if (jobs[j].h != h) continue;
            yield.push_back(results[j].value("heckel_yield_pressure_MPa", 0.0));
            plasticity.push_back(results[j].value("plasticity", 0.0));
            force.push_back(results[j]["max_upper_force_press_kN"].get<double>());
            bonds.push_back(results[j]["bonds_final"].get<double>());
            strength.push_back(results[j]["S_t"].get<double>());
            rel.push_back(scaled[j]);
        }
        const MeanSd f = meanSd(force), b = meanSd(bonds), st = meanSd(strength), sr = meanSd(rel);
        const MeanSd py = meanSd(yield), pl = meanSd(plasticity);
        csv << 1e3 * h << "," << f.n << "," << f.mean << "," << f.sd << "," << b.mean << "," << b.sd
            << "," << st.mean << "," << st.sd << "," << sr.mean << "," << sr.sd << "," << py.mean
            << "," << py.sd << "," << pl.mean << "," << pl.sd << "\n";
        char hRow[16];
        std::snprintf(hRow, sizeof hRow, "%.2f", 1e3 * h);
        analysis << "| " << hRow << " | " << pm(py.mean, py.sd, 0) << " | " << pm(pl.mean, pl.sd, 3)
                 << " |\n";
        char hText[16];
        std::snprintf(hText, sizeof hText, "%.2f", 1e3 * h);
        md << "| " << hText << " | " << pm(f.mean, f.sd, 2) << " | " << pm(b.mean, b.sd, 0) << " | "
           << pm(st.mean, st.sd, 4) << " | " << pm(sr.mean, sr.sd, 1) << " | ";
        if (const auto* p = rowAt(paper, 1e3 * h))
            md << pm(p->at("max_force_rel"), p->at("max_force_rel_sd"), 2) << " | "
               << pm(p->at("bonds"), p->at("bonds_sd"), 0) << " | "
               << pm(p->at("strength_rel"), p->at("strength_rel_sd"), 1) << " | ";
        else
            md << " | | | ";
        if (const auto* m = rowAt(measured, 1e3 * h))
            md << pm(m->at("max_force_kN"), m->at("max_force_sd_kN"), 2) << " | "
               << pm(m->at("strength_rel"), m->at("strength_rel_sd"), 1) << " |\n";
        else
            md << " | |\n";
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    md << analysis.str();
    md << "\nWall time of the series: " << std::lround(wall) << " s with " << workers
       << " runs at a time.\n";
    writeFileAtomically(dir + "/series_table.md", md.str());
    if (!o.quiet)
        std::printf("%s\n  %s/series_table.md, series_table.csv\n", md.str().c_str(),
                    std::filesystem::absolute(dir).c_str());
    return kExitOk;
}

}  // namespace tabletsim
