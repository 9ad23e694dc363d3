// app/free_case.cpp — one free-scenario run into its directory: trajectories.csv, frames,
// checkpoints, and its continuation from a checkpoint.
#include "app/free_case.h"

#include <chrono>
#include <memory>

#include "app/stop_signal.h"
#include "core/errors.h"
#include "io/csv.h"
#include "io/vtk_writer.h"
#include "scenario/free_run.h"

namespace tabletsim {

nlohmann::json runFreeCase(const RunConfig& c, const std::string& dir, const Checkpoint* resume,
                           std::int64_t stopAfterStep, ProgressLine& progress,
                           ResolvedValues& resolved) {
    State state = resume ? resume->state : buildFreeState(c);
    FreeRunProgress where;
    const nlohmann::json kept = resume ? resume->outputs : nlohmann::json::object();
    if (resume) {
        where.started = true;
        where.nextOutput = kept.at("next_output").get<double>();
    }
    Workspace ws;
    TrajectoryCsvWriter trajectories(dir + "/trajectories.csv",
                                     resume ? kept.at("trajectories_bytes").get<long long>() : -1);
    std::unique_ptr<VtkFrameWriter> vtk;
    std::unique_ptr<IntervalSink> vtkEvery;
    std::vector<FrameSink*> sinks{&trajectories};
    if (c.output.frames && c.output.interval > 0.0) {
        vtk = std::make_unique<VtkFrameWriter>(dir, FrameFileInfo{c.name, c.output.forceScale});
        vtkEvery = std::make_unique<IntervalSink>(*vtk, c.output.interval);
        if (resume && kept.contains("vtk")) {
            vtk->restore(kept.at("vtk"));
            vtkEvery->setNext(kept.at("vtk_next").get<double>());
        }
        sinks.push_back(vtkEvery.get());
    }
    // Resolved once, from the state the run started from: a checkpoint's config carries the
    // values, so a continued run steps with the same model.
    const Model model = freeRunModel(c, state);
    resolved = {model.timeStep.maxStep, model.timeStep.stiffnessFactor, model.skin};
    // The run's wall time so far, the part before a resumed checkpoint included [s].
    const double wallBefore = resume ? resume->summary.value("wall_time_s", 0.0) : 0.0;
    const auto wallStart = std::chrono::steady_clock::now();
    auto checkpoint = [&](RunPhase phase) {
        Checkpoint cp;
        cp.phase = phase;
        cp.summary = {{"wall_time_s", wallBefore + std::chrono::duration<double>(
                                                       std::chrono::steady_clock::now() - wallStart)
                                                       .count()}};
        cp.configToml = resolvedConfigToml(c, resolved);
        cp.state = state;
        cp.outputs = {{"next_output", where.nextOutput},
                      {"trajectories_bytes", trajectories.flushedSize()}};
        if (vtk) {
            cp.outputs["vtk"] = vtk->save();
            cp.outputs["vtk_next"] = vtkEvery->next();
        }
        writeCheckpoint(dir + "/checkpoint.h5", cp, c.name);
        progress.note("checkpoint written (" + std::string(phaseName(phase)) +
                      ", t = " + std::to_string(state.time) + " s)");
    };
    RunControl control;
    control.stopRequested = &gStopRequested;
    control.checkpointInterval = c.output.checkpointInterval;
    control.checkpoint = [&] { checkpoint(RunPhase::kRunning); };
    control.stopAfterStep = stopAfterStep;
    const FreeRunResult r = runFree(model, c, state, ws, sinks, where, control, std::ref(progress));
    progress.done();
    if (r.interrupted)
        throw Interrupted("stopped at t = " + std::to_string(state.time) + " s (step " +
                          std::to_string(state.steps) + "); checkpoint written to " + dir +
                          "/checkpoint.h5. Continue with: tabletsim resume " + dir);
    checkpoint(RunPhase::kDone);
    return {{"n_particles", state.particles.size()},
            {"steps", r.steps},
            {"simulated_time_s", r.simulatedTime}};
}

}  // namespace tabletsim
