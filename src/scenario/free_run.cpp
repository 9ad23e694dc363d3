// scenario/free_run.cpp — the free scenario: explicit particles and planes, for drop and impact
// tests.
#include "scenario/free_run.h"

#include <chrono>
#include <cmath>

#include "engine/contact_network.h"
#include "scenario/run_guard.h"

namespace tabletsim {

namespace {

/// The first output time after t: counted up in steps of interval from next, or, where that
/// would take more than a thousand steps (an interval tiny against the time step), computed on
/// the grid k · interval.
double nextOutputAfter(double t, double next, double interval) {
    if ((t - next) / interval < 1e3) {
        while (next <= t) next += interval;
        return next;
    }
    next = interval * (std::floor(t / interval) + 1.0);
    return next > t ? next : std::nextafter(t, INFINITY);
}

}  // namespace

FreeRunResult runFree(const Model& model, const RunConfig& c, State& s, Workspace& ws,
                      const std::vector<FrameSink*>& sinks, FreeRunProgress& g,
                      const RunControl& control, const ProgressFn& onProgress) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    auto lastCheckpoint = start;
    FreeRunResult r;
    RunGuard guard(c.time);
    if (g.started) refuseBrokenSavedState(s, c.time, "checkpoint");
    // (continuing is not a step of the run: its neighbour build is not counted)
    const std::int64_t builds = s.neighborBuilds;
    initialize(model, s, ws);
    if (g.started) s.neighborBuilds = builds;
    const std::string phase = "free";
    auto emit = [&](const std::string& event) {
        const Frame frame{
            s,       ws.forces.coordination,
            phase,   event,
            nullptr, anyWantsContacts(sinks) ? contactNetwork(model, s) : ContactNetwork{}};
        for (FrameSink* sink : sinks) sink->write(frame);
    };
    const double interval = c.free.trajectoryInterval;
    if (!g.started) {
        emit("start");
        g.started = true;
        g.nextOutput = interval;
    }
    const double tEnd = c.free.duration;
    while (s.time < tEnd) {
        if ((control.stopRequested && *control.stopRequested) || s.steps == control.stopAfterStep) {
            if (control.checkpoint) control.checkpoint();
            r.interrupted = true;
            break;
        }
        if (control.checkpoint && control.checkpointInterval > 0.0 &&
            std::chrono::duration<double>(Clock::now() - lastCheckpoint).count() >=
                control.checkpointInterval) {
            control.checkpoint();
            lastCheckpoint = Clock::now();
        }
        // Land exactly on the end time.
        if (s.time + s.dt > tEnd) s.dt = tEnd - s.time;
        step(model, s, ws);
        guard.afterStep(s, ws);
        if (onProgress && s.steps % 2000 == 0) onProgress("free", s.time, tEnd, s.steps);
        if (s.time >= tEnd) break;
        if (interval <= 0.0) {
            emit("");
        } else if (s.time >= g.nextOutput) {
            emit("");
            g.nextOutput = nextOutputAfter(s.time, g.nextOutput, interval);
        }
    }
    if (!r.interrupted) {
        emit("end");
        for (FrameSink* sink : sinks) sink->finish();
    }
    r.steps = s.steps;
    r.simulatedTime = s.time;
    r.wallTime = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
}

}  // namespace tabletsim
