// engine/integrator.cpp — velocity Verlet with an adaptive step: the drift, the lists' rebuild
// tests, the re-sort, the force pass, the next Δt.
#include "engine/integrator.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tabletsim {

namespace {

/// Particles per block of the drift's split among a team's threads (as the force pass's).
constexpr int kDriftBlock = 512;

/// Builds both lists afresh.
void rebuildLists(const Model& model, State& s, Workspace& ws) {
    ws.forces.releasePairBuffers();  // (stale with the old list; recomputed by the next pass)
    buildPairs(model, s, ws.neighbors, ws.drift.maxRadius);
    buildWallContacts(model, s, ws.wallList);
}

/// Velocity Verlet's first half-kick and drift of every particle; returns the measure of their
/// displacements since the last neighbour build about the cache's centre. Through the drift
/// kernel (its divisions in vector lanes), or with the vector kernels off as these Eigen
/// expressions, whose bits the kernel gives.
DriftMeasure kickAndDrift(const EngineOptions& options, State& s, Workspace& ws, double half,
                          double dt) {
    ParticleStore& p = s.particles;
    const int n = p.size();
    const Matrix3X& reference = ws.neighbors.referencePosition;
    const MotionArrays arrays{p.velocity.data(), p.angularVelocity.data(), p.position.data(),
                              p.force.data(),    p.torque.data(),          p.mass.data(),
                              p.inertia.data(),  reference.data()};
    const Vec3 centre = ws.neighbors.displacementCentre;
    auto kickAndDriftRange = [&](int begin, int end) {
        if (options.vectorKernels)
            return kernels().kickAndDrift(arrays, centre.data(), half, dt, begin, end);
        DriftMeasure m;
        for (int i = begin; i < end; ++i) {
            p.velocity.col(i) += half * p.force.col(i) / p.mass[i];
            p.angularVelocity.col(i) += half * p.torque.col(i) / p.inertia[i];
            p.position.col(i) += dt * p.velocity.col(i);
            const Vec3 moved = p.position.col(i) - reference.col(i);
            for (int c = 0; c < 3; ++c) {
                m.low[c] = std::min(m.low[c], moved[c]);
                m.high[c] = std::max(m.high[c], moved[c]);
            }
            m.offCentre2 = std::max(m.offCentre2, (moved - centre).squaredNorm());
            m.fastest2 = std::max(m.fastest2, p.velocity.col(i).squaredNorm());
        }
        return m;
    };
    const int nThreads = omp_get_max_threads();
    if (nThreads == 1 || n <= kMinParticlesForTeam)
        return kickAndDriftRange(0, n);  // (no team: `parallel for if (false)` would build one)
    // In blocks split by the threads' speeds, as the force pass's loops (BlockSplit).
    DriftCache& dc = ws.drift;
    const int blocks = (n + kDriftBlock - 1) / kDriftBlock;
    dc.split.rebalance(blocks, nThreads);
    dc.perThread.assign(nThreads, DriftMeasure{});
#pragma omp parallel
    {
        const int t = omp_get_thread_num();
        const BlockRange range = rangeOfThisThread(dc.split, blocks, t, omp_get_num_threads());
        const int begin = std::min(n, range.begin * kDriftBlock);
        const int end = std::min(n, range.end * kDriftBlock);
        dc.perThread[t] = kickAndDriftRange(begin, end);
        dc.split.seconds[t] = omp_get_wtime() - range.start;
    }
    DriftMeasure drift;
    for (const DriftMeasure& m : dc.perThread) drift.merge(m);
    return drift;
}

/// Every sortEveryBuilds-th build of a bed of sortMinParticles or more re-sorts storage along the
/// Z curve first, where that brings pair partners nearer.
void resortIfDue(const Model& model, State& s, Workspace& ws) {
    const EngineOptions& o = ws.options;
    if (o.sortEveryBuilds <= 0 || s.particles.size() < o.sortMinParticles ||
        s.neighborBuilds % o.sortEveryBuilds != 0)
        return;
    const std::vector<int> order = zOrder(s.particles, neighborCellEdge(model, ws.drift.maxRadius));
    if (!resortBringsPartnersNearer(s.pairs, order)) return;
    reorderParticles(s, ws, order);
    ++ws.neighbors.resorts;
}

}  // namespace

void initialize(const Model& model, State& s, Workspace& ws) {
    fitWallListToParticles(s);
    double rMin = std::numeric_limits<double>::infinity(), rMax = 0.0;
    for (double r : s.particles.radius) {
        rMin = std::min(rMin, r);
        rMax = std::max(rMax, r);
    }
    ws.drift.minRadius = rMin;
    ws.drift.maxRadius = rMax;
    moveWalls(s.walls, s.time, 0.0);
    rebuildLists(model, s, ws);
    // The evaluation must not change the contact histories: even with Δt = 0 the friction update
    // rotates ξ into the tangent plane and caps it, which would make a run continued from a saved
    // state differ in the last bits from one that never stopped.
    computeForces(model, ws.options, ws.neighbors.storageInIdOrder, 0.0, 0.0, Histories::kKeep, s,
                  ws.forces);
    s.dt = nextTimeStep(model.timeStep, 0.0, ws.forces.contactStepLimit, ws.drift.minRadius,
                        s.maxSpeed);
}

namespace {

/// One step on the threads set (step() below chooses them).
void advance(const Model& model, State& s, Workspace& ws) {
    const double dt = s.dt;
    const double half = 0.5 * dt;
    const DriftMeasure drift = kickAndDrift(ws.options, s, ws, half, dt);
    s.time += dt;
    moveWalls(s.walls, s.time, dt);
    ws.wallList.pathSinceBuild += dt * std::sqrt(drift.fastest2);
    if (pairListIsStale(model, ws.neighbors, drift.offCentre2)) {
        resortIfDue(model, s, ws);
        rebuildLists(model, s, ws);
    } else {
        // The centre of the displacements' bounding box: a bed carried as a whole is not rebuilt
        // for the carrying, and one pressed from one side (each layer moving less than the one
        // above it) less often than under |d| ≤ skin / 2.
        if (s.particles.size() > 0)
            for (int c = 0; c < 3; ++c)
                ws.neighbors.displacementCentre[c] = 0.5 * (drift.low[c] + drift.high[c]);
        if (wallListIsStale(model, s, ws.wallList)) buildWallContacts(model, s, ws.wallList);
    }
    computeForces(model, ws.options, ws.neighbors.storageInIdOrder, dt, half, Histories::kAdvance,
                  s, ws.forces);
    ++s.steps;
    s.dt = nextTimeStep(model.timeStep, dt, ws.forces.contactStepLimit, ws.drift.minRadius,
                        s.maxSpeed);
}

}  // namespace

void step(const Model& model, State& s, Workspace& ws) {
    // A window of steps runs on one thread where the governor found that faster (engine/team.h);
    // the team's size is restored after the step.
    const int team = omp_get_max_threads();
    const int threads = ws.team.threadsForStep(team, ws.options);
    if (threads != team) omp_set_num_threads(threads);
    const double start = team > 1 ? omp_get_wtime() : 0.0;
    const std::int64_t builds = s.neighborBuilds;
    advance(model, s, ws);
    if (team > 1) ws.team.stepTook(omp_get_wtime() - start, s.neighborBuilds != builds, ws.options);
    if (threads != team) omp_set_num_threads(team);
}

void reorderParticles(State& s, Workspace& ws, const std::vector<int>& order) {
    // The pair list's storage indices go stale; it is rebuilt before the next force evaluation.
    ws.forces.releasePairBuffers();
    for (std::vector<int>* stale :
         {&s.pairs.first, &s.pairs.second, &s.pairs.incomingStart, &s.pairs.incoming})
        std::vector<int>().swap(*stale);
    reorderWallContacts(s, order);
    s.particles.select(order);
    ws.neighbors.indexOfId = indexById(s.particles);
    ws.neighbors.needsRebuild = true;
}

EnergySummary kineticEnergy(const State& s, const Workspace& ws) {
    EnergySummary e;
    const ParticleStore& p = s.particles;
    for (int i : ws.neighbors.indexOfId) {
        if (i < 0) continue;
        e.translational += 0.5 * p.mass[i] * p.velocity.col(i).squaredNorm();
        e.rotational += 0.5 * p.inertia[i] * p.angularVelocity.col(i).squaredNorm();
    }
    return e;
}

void moveWalls(std::vector<Wall>& walls, double t, double dt) {
    for (Wall& w : walls) {
        if (w.motion.kind == WallMotion::Kind::kFixed) {
            w.velocity.setZero();
            continue;
        }
        w.point.z() = w.motion.position(t);
        // Velocity over the last drift, consistent with the particles' half-step velocities.
        const double tMid = dt > 0.0 ? t - 0.5 * dt : t;
        w.velocity = Vec3(0.0, 0.0, w.motion.speed(tMid));
    }
}

}  // namespace tabletsim
