// app/die_run.cpp — a die run's phases and the files they leave in the run directory.
#include "app/die_run.h"

#include <chrono>
#include <cstdio>

#include "app/stop_signal.h"
#include "core/errors.h"
#include "io/after_cycle_tables.h"
#include "io/series_writer.h"
#include "io/state_file.h"
#include "io/summary.h"
#include "io/tables.h"
#include "scenario/after_cycle.h"

namespace tabletsim {

namespace {

/// The partial compaction report of a checkpoint, with the warnings its start gave.
CompressionReport resumedReport(const Checkpoint& cp) {
    CompressionReport r = cp.report;
    r.warnings = cp.summary.value("compression_warnings", std::vector<std::string>{});
    return r;
}

}  // namespace

DieRun::DieRun(const RunConfig& config, std::string dir, ProgressLine& progress)
    : mConfig(config), mDir(std::move(dir)), mProgress(progress), mSim(config) {
    const OutputConfig& out = config.output;
    if (out.frames) {
        mVtk = std::make_unique<VtkFrameWriter>(
            mDir, FrameFileInfo{config.name, config.output.forceScale});
        mSinks.push_back(mVtk.get());
    }
    if (out.fields) {
        mFields = std::make_unique<FieldFrameWriter>(
            mDir, FrameFileInfo{config.name, out.forceScale},
            FieldSettings{out.voxelSize, out.kernelWidth}, out.fieldInterval);
        mSinks.push_back(mFields.get());
    }
}

ResolvedValues DieRun::resolved() const {
    const Model& m = mSim.model();
    return {m.timeStep.maxStep, m.timeStep.stiffnessFactor, m.skin};
}

double DieRun::wallTime() const {
    return mWallBefore +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count();
}

void DieRun::writeCheckpointNow(RunPhase phase) {
    const auto start = std::chrono::steady_clock::now();
    Checkpoint cp;
    cp.phase = phase;
    cp.configToml = resolvedConfigToml(mConfig, resolved());
    cp.state = mSim.state();
    cp.progress = mSim.compressionProgress();
    cp.report = mSim.compressionReport();
    cp.rng = mSim.rng().state();
    cp.summary = mSummary;
    cp.summary["compression_warnings"] = mSim.compressionReport().warnings;
    cp.summary["wall_time_s"] = wallTime();
    if (mVtk) cp.outputs["vtk"] = mVtk->save();
    if (mFields) cp.outputs["fields"] = mFields->save();
    writeCheckpoint(mDir + "/checkpoint.h5", cp, mConfig.name);
    mCheckpointTime = mSim.state().time;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    mProgress.note("checkpoint written (" + std::string(phaseName(phase)) +
                   ", t = " + std::to_string(mSim.state().time) + " s, " +
                   std::to_string(static_cast<int>(1e3 * seconds)) + " ms)");
}

void DieRun::warn(const std::vector<std::string>& warnings) {
    for (const std::string& w : warnings) {
        mWarnings.push_back(w);
        if (mTablet.empty())
            std::fprintf(stderr, "warning: %s\n", w.c_str());
        else
            std::fprintf(stderr, "warning: %s: %s\n", mTablet.c_str(), w.c_str());
    }
}

void DieRun::fillStage(const DieRunInputs& in) {
    const FillReport fr = in.resume ? mSim.adoptFill(in.resume->state)
                          : in.fill ? mSim.adoptFill(*in.fill)
                                    : mSim.fill(mSinks, std::ref(mProgress));
    mProgress.done();
    if (!in.fill && !in.resume) writeStateFile(mDir + "/fill_state.h5", mSim.state(), mConfig.name);
    warn(fr.warnings);
    if (in.resume) return;
    mSummary.update(fillSummary(fr));
    mSummary["fill_from"] = in.fillFrom;
    mSummary["fill_warnings"] = fr.warnings;
    writeCheckpointNow(RunPhase::kFilled);
}

void DieRun::compressStage(const Checkpoint* resume) {
    SeriesWriter series(mDir, mConfig.output.forceScale, mConfig.name);
    if (resume)
        for (const SeriesRow& row : resume->report.series) series.add(row);
    const SeriesFn onRow = [&](const SeriesRow& row) { series.add(row); };
    const CompressionReport comp =
        resume ? mSim.resumeCompression(resume->state, resume->progress, resumedReport(*resume),
                                        mSinks, onRow, std::ref(mProgress))
               : mSim.compress(mSinks, onRow, std::ref(mProgress));
    mProgress.done();
    warn(comp.warnings);
    if (comp.interrupted)
        throw Interrupted("stopped at t = " + std::to_string(mSim.state().time) +
                          " s of the compaction (step " + std::to_string(mSim.state().steps) +
                          "); checkpoint written to " + mDir +
                          "/checkpoint.h5. Continue with: tabletsim resume " + mDir);
    series.finish();
    writeBrokenBonds(mDir + "/broken_bonds.csv", mSim.state().bonds.brokenLog);
    mSummary.update(compressionSummary(comp, mConfig.output.forceScale));
    mSummary.update(compactionAnalysisSummary(analyzeCompaction(
        compactionRecord(comp, mConfig.output.forceScale, mSim.dieRadius()), mSim.state())));
}

void DieRun::afterCycleStage(const RunControl& control) {
    // Fields are (r, h) maps of the tablet in the die: the phases after the cycle have frames only.
    std::vector<FrameSink*> sinks;
    if (mVtk) sinks.push_back(mVtk.get());
    AfterCycleReport report;
    try {
        report = ejectAndTest(mSim, sinks, control, std::ref(mProgress));
    } catch (const Interrupted& e) {
        mProgress.done();
        throw Interrupted(std::string(e.what()) + "; checkpoint " + mDir +
                          "/checkpoint.h5 holds the end of the cycle. Continue with: tabletsim "
                          "resume " +
                          mDir);
    }
    mProgress.done();
    warn(report.relaxation.warnings);
    warn(report.testWarnings);
    const double forceScale = mConfig.output.forceScale;
    writeEjectionTable(mDir + "/ejection.csv", report.ejection, forceScale);
    mSummary.update(ejectionSummary(report, mConfig, forceScale));
    if (!report.tests.empty()) {
        writeBreakingTable(mDir + "/breaking.csv", report.tests, forceScale);
        writeTestBrokenBonds(mDir + "/breaking_bonds.csv", report.tests);
        mSummary.update(breakingSummary(report, forceScale));
    }
}

nlohmann::json DieRun::run(const DieRunInputs& in) {
    mTablet = in.tablet;
    try {
        return runStages(in);
    } catch (const IoError& e) {
        // A failed write (a full disk, most often) leaves the last checkpoint as it was.
        if (mCheckpointTime < 0.0)
            throw IoError(std::string(e.what()) +
                          ". No checkpoint yet: once there is space, run the case again with: "
                          "tabletsim resume " +
                          mDir);
        throw IoError(
            std::string(e.what()) + ". The checkpoint at t = " + std::to_string(mCheckpointTime) +
            " s is intact: once there is space, " + "continue with: tabletsim resume " + mDir);
    }
}

nlohmann::json DieRun::runStages(const DieRunInputs& in) {
    const Checkpoint* resume = in.resume;
    if (resume) {
        mCheckpointTime = resume->state.time;
        mSummary = resume->summary;
        mWallBefore = mSummary.value("wall_time_s", 0.0);
        mSummary.erase("wall_time_s");
        if (mVtk && resume->outputs.contains("vtk")) mVtk->restore(resume->outputs.at("vtk"));
        if (mFields && resume->outputs.contains("fields"))
            mFields->restore(resume->outputs.at("fields"));
        mSim.rng().setState(resume->rng);
    }
    RunControl control;
    control.stopRequested = &gStopRequested;
    control.checkpointInterval = mConfig.output.checkpointInterval;
    control.checkpoint = [this] { writeCheckpointNow(RunPhase::kCompressing); };
    control.stopAfterStep = in.stopAfterStep;
    mSim.setControl(control);

    const bool resumeCycle = resume && resume->phase == RunPhase::kCompressing;
    const bool resumeAfterCycle = resume && resume->phase == RunPhase::kCycled;
    if (resumeCycle || resumeAfterCycle)
        for (const auto& w : mSummary.value("fill_warnings", std::vector<std::string>{}))
            mWarnings.push_back(w);
    else
        fillStage(in);
    if (resumeAfterCycle) {
        for (const auto& w : mSummary.value("compression_warnings", std::vector<std::string>{}))
            mWarnings.push_back(w);
        mSim.adoptCycledState(resume->state);
    } else if (mConfig.compression.enabled) {
        compressStage(resumeCycle ? resume : nullptr);
    }
    if (mConfig.ejection.enabled) {
        // The phases after the cycle restart from here when stopped.
        if (!resumeAfterCycle) writeCheckpointNow(RunPhase::kCycled);
        afterCycleStage(control);
    }
    mSummary.erase("fill_warnings");
    mSummary.erase("compression_warnings");
    writeCheckpointNow(RunPhase::kDone);
    mSummary["steps"] = mSim.state().steps;
    mSummary["simulated_time_s"] = mSim.state().time;
    if (mVtk) {
        mSummary["vtk_frames"] = mVtk->framesWritten();
        mSummary["vtk_writer_wall_time_s"] = mVtk->seconds();
    }
    if (mFields) {
        mSummary["field_frames"] = mFields->framesWritten();
        mSummary["field_writer_wall_time_s"] = mFields->seconds();
    }
    return mSummary;
}

}  // namespace tabletsim
