// scenario/free_run.cpp — the free scenario: explicit particles and planes, for drop and impact
// tests.
#include "scenario/free_run.h"

#include <chrono>

#include "scenario/build.h"

namespace tabletsim {

namespace {
Vec3 vec(const std::array<double, 3>& a) {
    return Vec3(a[0], a[1], a[2]);
}
}  // namespace

State buildFreeState(const RunConfig& c) {
    State s;
    for (size_t i = 0; i < c.free.particles.size(); ++i) {
        const FreeParticle& fp = c.free.particles[i];
        const int mat = materialIndex(c, fp.material);
        const int idx =
            s.particles.add(static_cast<ParticleId>(i), vec(fp.position), fp.radius,
                            c.materials[mat].material.density, static_cast<std::uint8_t>(mat));
        s.particles.velocity.col(idx) = vec(fp.velocity);
        s.particles.angularVelocity.col(idx) = vec(fp.angularVelocity);
    }
    for (size_t i = 0; i < c.free.planes.size(); ++i) {
        const FreePlane& pl = c.free.planes[i];
        Wall w;
        w.kind = Wall::Kind::kPlane;
        w.name = "plane_" + std::to_string(i);
        w.point = vec(pl.point);
        w.normal = vec(pl.normal).normalized();
        w.material = materialIndex(c, pl.material);
        s.walls.push_back(w);
    }
    return s;
}

FreeRunResult runFree(const RunConfig& c, State& s, Workspace& ws,
                      const std::vector<FrameSink*>& sinks) {
    const auto start = std::chrono::steady_clock::now();
    FreeRunResult r{resolveModel(buildModel(c), s.particles, s.walls)};
    const Model& model = r.model;
    initialize(model, s, ws);
    const std::string phase = "free";
    auto emit = [&](const std::string& event) {
        const Frame frame{s, ws.forces.coordination, phase, event};
        for (FrameSink* sink : sinks) sink->write(frame);
    };
    emit("start");
    double nextOutput = c.free.trajectoryInterval;
    const double tEnd = c.free.duration;
    while (s.time < tEnd) {
        // Land exactly on the end time.
        if (s.time + s.dt > tEnd) s.dt = tEnd - s.time;
        step(model, s, ws);
        if (s.time >= tEnd) break;
        if (c.free.trajectoryInterval <= 0.0) {
            emit("");
        } else if (s.time >= nextOutput) {
            emit("");
            while (nextOutput <= s.time) nextOutput += c.free.trajectoryInterval;
        }
    }
    emit("end");
    for (FrameSink* sink : sinks) sink->finish();
    r.steps = s.steps;
    r.simulatedTime = s.time;
    r.wallTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return r;
}

}  // namespace tabletsim
