// scenario/die.cpp — the die: particle generation, pour and settle (fill).
#include "scenario/die.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "analysis/compaction.h"
#include "core/errors.h"
#include "engine/contact_network.h"
#include "scenario/build.h"
#include "scenario/config_keys.h"
#include "scenario/rest_clock.h"
#include "scenario/run_guard.h"

namespace tabletsim {

namespace {

/// A number in this file's messages: 3 significant digits.
std::string fmt(double v) {
    return messageNumber(v, 3);
}

}  // namespace

std::vector<double> drawDiameters(const ParticlesConfig& p, int count, Rng& rng) {
    std::vector<double> d(count);
    for (int i = 0; i < count; ++i) {
        switch (p.distribution) {
            case SizeDistribution::kUniform:
                d[i] = rng.uniform(p.diameterMin, p.diameterMax);
                break;
            case SizeDistribution::kMonodisperse:
                d[i] = p.diameter;
                break;
            case SizeDistribution::kFile: {
                const size_t n = p.diameterList.size();
                // The list itself when the counts agree, otherwise a seeded sample with
                // replacement.
                d[i] = static_cast<size_t>(count) == n
                           ? p.diameterList[i]
                           : p.diameterList[std::min(
                                 n - 1,
                                 static_cast<size_t>(rng.uniform01() * static_cast<double>(n)))];
                break;
            }
        }
    }
    return d;
}

CompactionRecord compactionRecord(const CompressionReport& r, double forceScale, double dieRadius) {
    CompactionRecord record;
    for (const SeriesRow& row : r.series) {
        record.time.push_back(row.time);
        record.punchPosition.push_back(row.upperPunchZ);
        record.force.push_back(row.upperForce / forceScale);
        record.relativeDensity.push_back(row.relativeDensity);
    }
    record.timeOfMaxForce = r.timeOfMaxForce;
    record.releaseTime = r.releaseTime;
    record.minSeparation = r.minSeparation;
    record.maxUpperForce = r.maxUpperForce;
    record.maxLowerForce = r.maxLowerForce;
    record.dieRadius = dieRadius;
    return record;
}

DieSimulation::DieSimulation(const RunConfig& config, const EngineOptions& options)
    : mConfig(config), mWs(options), mRng(config.seed) {
    const double radius = dieRadius();
    Wall die;
    die.kind = Wall::Kind::kCylinder;
    die.name = "die";
    die.radius = radius;
    die.normal = Vec3::UnitZ();
    die.material = materialIndex(config, "wall");
    Wall lower;
    lower.name = "lower_punch";
    lower.point = Vec3::Zero();
    lower.normal = Vec3::UnitZ();
    lower.material = die.material;
    Wall upper = lower;
    upper.name = "upper_punch";
    upper.normal = -Vec3::UnitZ();
    upper.enabled = false;  // placed and enabled by the compression
    mState.walls = {die, lower, upper};
}

void DieSimulation::generate(int count, double regionHeight) {
    const std::vector<double> diameters = drawDiameters(mConfig.particles, count, mRng);
    const double dieR = dieRadius();
    const int pellet = materialIndex(mConfig, "pellet");
    const double density = mConfig.materials[pellet].material.density;
    double dMax = 0.0;
    for (double d : diameters) dMax = std::max(dMax, d);
    const double cell = dMax;
    auto key = [](long ix, long iy, long iz) {
        return (static_cast<std::uint64_t>(ix + 100000) << 40) ^
               (static_cast<std::uint64_t>(iy + 100000) << 20) ^
               static_cast<std::uint64_t>(iz + 100000);
    };
    std::unordered_map<std::uint64_t, std::vector<int>> cells;
    ParticleStore& p = mState.particles;
    constexpr int kMaxTries = 20000;
    for (int n = 0; n < count; ++n) {
        const double r = 0.5 * diameters[n];
        const double rMaxCentre = dieR - r;
        bool placed = false;
        for (int attempt = 0; attempt < kMaxTries && !placed; ++attempt) {
            // Uniform in the disc by rejection (keeps the draw sequence simple and seeded).
            const double x = mRng.uniform(-rMaxCentre, rMaxCentre);
            const double y = mRng.uniform(-rMaxCentre, rMaxCentre);
            const double z = mRng.uniform(r, regionHeight - r);
            if (x * x + y * y > rMaxCentre * rMaxCentre) continue;
            const Vec3 pos(x, y, z);
            const long cx = std::lround(std::floor(x / cell)),
                       cy = std::lround(std::floor(y / cell)),
                       cz = std::lround(std::floor(z / cell));
            bool free = true;
            for (long dz = -1; dz <= 1 && free; ++dz)
                for (long dy = -1; dy <= 1 && free; ++dy)
                    for (long dx = -1; dx <= 1 && free; ++dx) {
                        auto it = cells.find(key(cx + dx, cy + dy, cz + dz));
                        if (it == cells.end()) continue;
                        for (int j : it->second) {
                            const double s = r + p.radius[j];
                            if ((p.position.col(j) - pos).squaredNorm() < s * s) {
                                free = false;
                                break;
                            }
                        }
                    }
            if (!free) continue;
            const int idx = p.add(static_cast<ParticleId>(n), pos, r, density,
                                  static_cast<std::uint8_t>(pellet));
            cells[key(cx, cy, cz)].push_back(idx);
            placed = true;
        }
        if (!placed) {
            throw ModelError("fill: could not place particle " + std::to_string(n + 1) + " of " +
                             std::to_string(count) + " (diameter " + fmt(2e3 * r) +
                             " mm) without overlap in the generation region (diameter " +
                             fmt(2e3 * dieR) + " mm, height " + fmt(1e3 * regionHeight) +
                             " mm) after " + std::to_string(kMaxTries) +
                             " tries; raise fill.region_height or lower fill.generation_fraction");
        }
    }
}

void DieSimulation::emit(const std::vector<FrameSink*>& sinks, const std::string& phase,
                         const std::string& event) {
    const Model& model = phase == "fill" ? fillModel() : compactionModel();
    const Frame frame{
        mState,  mWs.forces.coordination,
        phase,   event,
        nullptr, anyWantsContacts(sinks) ? contactNetwork(model, mState) : ContactNetwork{}};
    for (FrameSink* s : sinks) s->write(frame);
}

void DieSimulation::settle(const std::string& phase, const std::vector<FrameSink*>& sinks,
                           const ProgressFn& progress, double& frameClock) {
    const FillConfig& f = mConfig.fill;
    const double tStart = mState.time;
    RestClock rest(f.keThreshold, f.settleTime);
    const double interval = mConfig.output.interval;
    const int n = mState.particles.size();
    for (;;) {
        if (mControl.stopRequested && *mControl.stopRequested)
            throw Interrupted("stopped during the fill at t = " + fmt(mState.time) +
                              " s; the fill has no checkpoint and is rerun from the start (it "
                              "is deterministic)");
        step(fillModel(), mState, mWs);
        mGuard.afterStep(mState, mWs);
        if (interval > 0.0 && mState.time >= frameClock + interval) {
            frameClock += interval * std::floor((mState.time - frameClock) / interval);
            emit(sinks, phase, "");
        }
        // Translational energy only: a rattler spinning in place (ideal spheres have no rolling or
        // spin resistance) keeps rotational energy forever without moving the bed [choice].
        const double perParticle = kineticEnergy(mState, mWs).translational / n;
        if (rest.rested(perParticle, mState.time)) return;
        if (progress && mState.steps % 2000 == 0)
            progress(phase, mState.time - tStart, f.maxTime, mState.steps);
        if (mState.time - tStart > f.maxTime) {
            throw ModelError(
                "fill: the bed did not settle within fill.max_time = " + fmt(f.maxTime) +
                " s (translational kinetic energy per particle " + fmt(perParticle) +
                " J, threshold fill.ke_threshold = " + fmt(f.keThreshold) +
                " J); raise fill.max_time or fill.ke_threshold");
        }
    }
}

int DieSimulation::startFill() {
    const FillConfig& f = mConfig.fill;
    const ParticlesConfig& pc = mConfig.particles;
    const double dieR = dieRadius();
    const double dieArea = kPi * dieR * dieR;
    const double meanVolume = meanSphereVolume(pc);
    int count = pc.count;
    if (pc.fillMode == FillMode::kVolume) {
        // Enough spheres to overfill the cavity at a loose packing of 0.6.
        count = static_cast<int>(
            std::ceil(f.overfill * 0.6 * dieArea * mConfig.die.depth / meanVolume));
    }
    double regionHeight = f.regionHeight;
    if (regionHeight <= 0.0)
        regionHeight =
            std::max(mConfig.die.depth, count * meanVolume / (dieArea * f.generationFraction));
    generate(count, regionHeight);
    resolveModels();
    initialize(fillModel(), mState, mWs);
    return count;
}

FillReport DieSimulation::fill(const std::vector<FrameSink*>& sinks, const ProgressFn& progress) {
    const auto wallStart = std::chrono::steady_clock::now();
    const ParticlesConfig& pc = mConfig.particles;
    const int count = startFill();
    FillReport report;
    report.generated = count;
    double frameClock = mState.time;
    emit(sinks, "fill", "start_of_fill");
    settle("fill", sinks, progress, frameClock);

    if (pc.fillMode == FillMode::kVolume) {
        // The feed shoe: remove every particle that reaches above the die table, then let the rest
        // settle again [choice, docs/model.md §5].
        std::vector<int> kept;
        for (int i = 0; i < mState.particles.size(); ++i)
            if (mState.particles.position(2, i) + mState.particles.radius[i] <= tableZ())
                kept.push_back(i);
        report.removed = count - static_cast<int>(kept.size());
        reorderParticles(mState, mWs, kept);
        initialize(fillModel(), mState, mWs);
        settle("fill", sinks, progress, frameClock);
    }

    report.bed = measureBed(mState, mWs.forces.coordination, 0.0, dieRadius());
    report.particles = mState.particles.size();
    report.simulatedTime = mState.time;
    report.steps = mState.steps;
    report.bedTop = report.bed.fillHeight;
    report.bedAboveTable = report.bedTop > tableZ();
    if (report.bedAboveTable) {
        report.warnings.push_back(
            "fill: the bed's top stands " + fmt(1e3 * report.bedTop) +
            " mm above the lower punch, " + fmt(1e3 * (report.bedTop - tableZ())) +
            " mm above the die table (die.depth = " + fmt(1e3 * tableZ()) +
            " mm); the upper punch starts just above the bed. Use " +
            "particles.fill_mode = \"volume\" to fill the die as a press does, or fewer particles");
    }
    emit(sinks, "fill", "end_of_fill");
    report.wallTime =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    return report;
}

FillReport DieSimulation::adoptFill(State state) {
    if (state.walls.size() != mState.walls.size())
        throw ConfigError("fill state: has " + std::to_string(state.walls.size()) +
                          " walls, a die run has " + std::to_string(mState.walls.size()) +
                          "; use a fill_state.h5 written by a die run");
    for (std::uint8_t m : state.particles.material)
        if (m >= mConfig.materials.size())
            throw ConfigError(
                "fill state: particle material " + std::to_string(m) +
                " is not defined in this config; use the config the fill was made with");
    // The die geometry comes from this config; the particles, histories and clock from the file.
    for (size_t w = 0; w < state.walls.size(); ++w) {
        state.walls[w].material = mState.walls[w].material;
        state.walls[w].radius = mState.walls[w].radius;
    }
    state.walls[kUpperPunch].enabled = false;
    refuseBrokenSavedState(state, mConfig.time, "fill state");
    mState = std::move(state);
    resolveModels();
    // Adopting a state is not a step of the run: its neighbour build is not counted, so a
    // resumed run's counter is the uninterrupted one's.
    const std::int64_t builds = mState.neighborBuilds;
    initialize(fillModel(), mState, mWs);
    mState.neighborBuilds = builds;
    FillReport report;
    report.bed = measureBed(mState, mWs.forces.coordination, 0.0, dieRadius());
    report.particles = report.generated = mState.particles.size();
    report.simulatedTime = mState.time;
    report.steps = mState.steps;
    report.bedTop = report.bed.fillHeight;
    report.bedAboveTable = report.bedTop > tableZ();
    return report;
}

void DieSimulation::resolveModels() {
    mFillModel = resolveModel(buildModel(mConfig), mState.particles, mState.walls);
    mCompactionModel =
        resolveModel(buildModel(mConfig, /*bondsForm=*/true), mState.particles, mState.walls);
}

double DieSimulation::strength() const {
    const int n = mState.particles.size();
    return n > 0 ? mState.bonds.totalBreakForce() / n : 0.0;
}

SeriesRow DieSimulation::row() const {
    SeriesRow r;
    const auto& walls = mState.walls;
    r.time = mState.time;
    r.upperPunchZ = walls[kUpperPunch].point.z();
    r.upperForce = walls[kUpperPunch].normalForce;
    r.lowerForce = walls[kLowerPunch].normalForce;
    r.dieRadialForce = walls[kDieWall].normalForce;
    r.dieAxialForce = walls[kDieWall].force.z();
    r.bonds = mState.bonds.aliveCount();
    r.bondsFormed = mState.bonds.formed;
    r.bondsReformed = mState.bonds.reformed;
    r.bondsBroken = mState.bonds.broken;
    r.strength = strength();
    r.dt = mState.dt;
    const EnergySummary e = kineticEnergy(mState, mWs);
    r.kineticEnergy = e.translational + e.rotational;
    // Overlap-corrected (lenses and wall caps removed), so it stays below 1 (docs/model.md §9).
    const double R = dieRadius();
    if (walls[kUpperPunch].enabled && r.upperPunchZ > 0.0)
        r.relativeDensity =
            solidVolumeInDie(mState, R, walls[kLowerPunch].point.z(), r.upperPunchZ) /
            (kPi * R * R * (r.upperPunchZ - walls[kLowerPunch].point.z()));
    return r;
}

void DieSimulation::record(const SeriesFn& onRow) {
    // One row per instant: events and the periodic clock may coincide.
    if (!mReport.series.empty() && mReport.series.back().time == mState.time) return;
    const SeriesRow r = row();
    mReport.series.push_back(r);
    if (onRow) onRow(r);
}

CompressionReport DieSimulation::compress(const std::vector<FrameSink*>& sinks,
                                          const SeriesFn& onRow, const ProgressFn& progress) {
    const CompressionConfig& cc = mConfig.compression;
    mReport = CompressionReport{};
    // Start at the die table, or just above a bed that stands higher: never inside particles.
    double bedTop = 0.0;
    for (int i = 0; i < mState.particles.size(); ++i)
        bedTop = std::max(bedTop, mState.particles.position(2, i) + mState.particles.radius[i]);
    mReport.startZ = std::max(tableZ(), bedTop + cc.startGap);
    mReport.minSeparation = cc.minSeparation;
    // Setup check against the bed's solid height (sphere volume / die area), now known exactly.
    double sphereVolumeSum = 0.0;
    for (double r : mState.particles.radius) sphereVolumeSum += sphereVolume(r);
    const double solidHeight = sphereVolumeSum / (kPi * dieRadius() * dieRadius());
    if (cc.minSeparation < kMinSeparationOfSolidHeight * solidHeight)
        throw ConfigError(
            "compression.min_separation = " + fmt(cc.minSeparation) + " m is " +
            fmt(100.0 * cc.minSeparation / solidHeight) + " % of the bed's solid height (" +
            fmt(1e3 * solidHeight) + " mm = sphere volume / die area); below " +
            fmt(100.0 * kMinSeparationOfSolidHeight) +
            " % the overlaps are beyond the contact model. Raise it or use fewer particles");
    if (cc.minSeparation < solidHeight)
        mReport.warnings.push_back(
            "compression: h_min = " + fmt(1e3 * cc.minSeparation) + " mm is " +
            fmt(100.0 * cc.minSeparation / solidHeight) + " % of the bed's solid height (" +
            fmt(1e3 * solidHeight) +
            " mm): the tablet ends denser than its spheres, which the overlap model allows "
            "(the paper's 3.17 mm tablet is at ~97 %)");
    Wall& upper = mState.walls[kUpperPunch];
    upper.enabled = true;
    upper.motion.kind = WallMotion::Kind::kSinusoid;
    upper.motion.start = mReport.startZ;
    upper.motion.turn = cc.minSeparation;
    upper.motion.t0 = mState.time;
    upper.motion.halfPeriod = cc.halfPeriod;
    upper.point = Vec3(0.0, 0.0, mReport.startZ);
    mPhase = Phase::kCompaction;
    initialize(compactionModel(), mState, mWs);

    mProgress = CompressionProgress{};
    mProgress.t0 = mState.time;
    mProgress.tTurn = mState.time + cc.halfPeriod;
    mProgress.tEnd = mState.time + 2.0 * cc.halfPeriod;
    mProgress.steps0 = mState.steps;
    mProgress.nextRow = mState.time;
    mProgress.nextFrame = mState.time + mConfig.output.interval;
    mProgress.lastUnrest = mState.time;
    mReport.minStep = mReport.maxStep = mState.dt;
    record(onRow);
    emit(sinks, "compress", "start_of_compression");
    return runCompression(sinks, onRow, progress);
}

CompressionReport DieSimulation::resumeCompression(
    State state, const CompressionProgress& progressSoFar, CompressionReport reportSoFar,
    const std::vector<FrameSink*>& sinks, const SeriesFn& onRow, const ProgressFn& progress) {
    if (state.walls.size() != mState.walls.size())
        throw ConfigError("checkpoint: has " + std::to_string(state.walls.size()) +
                          " walls, a die run has " + std::to_string(mState.walls.size()));
    // initialize() rebuilds caches and re-evaluates forces; the step's half kick must use the
    // forces, Δt and speed the interrupted run had, so they are put back afterwards.
    const Matrix3X force = state.particles.force, torque = state.particles.torque;
    const double dt = state.dt, maxSpeed = state.maxSpeed;
    mState = std::move(state);
    resolveModels();
    mPhase = Phase::kCompaction;
    initialize(compactionModel(), mState, mWs);
    mState.particles.force = force;
    mState.particles.torque = torque;
    mState.dt = dt;
    mState.maxSpeed = maxSpeed;
    mProgress = progressSoFar;
    mReport = std::move(reportSoFar);
    mReport.interrupted = false;
    return runCompression(sinks, onRow, progress);
}

void DieSimulation::adoptCycledState(State state) {
    if (state.walls.size() != mState.walls.size())
        throw ConfigError("checkpoint: has " + std::to_string(state.walls.size()) +
                          " walls, a die run has " + std::to_string(mState.walls.size()));
    mState = std::move(state);
    resolveModels();
    mPhase = Phase::kCompaction;
}

CompressionReport DieSimulation::runCompression(const std::vector<FrameSink*>& sinks,
                                                const SeriesFn& onRow, const ProgressFn& progress) {
    using Clock = std::chrono::steady_clock;
    const auto wallStart = Clock::now();
    auto lastCheckpoint = wallStart;
    const CompressionConfig& cc = mConfig.compression;
    CompressionProgress& g = mProgress;
    CompressionReport& report = mReport;
    const std::string phase = "compress";
    auto wallSoFar = [&] {
        return g.wallTimeBefore + std::chrono::duration<double>(Clock::now() - wallStart).count();
    };
    // The fill's rest criterion (settle): translational energy per particle below the threshold.
    auto bedAtRest = [&] {
        return kineticEnergy(mState, mWs).translational / mState.particles.size() <
               mConfig.fill.keThreshold;
    };
    while (mState.time < g.tEnd) {
        if ((mControl.stopRequested && *mControl.stopRequested) ||
            mState.steps == mControl.stopAfterStep) {
            report.interrupted = true;
            report.wallTime = wallSoFar();
            g.wallTimeBefore = report.wallTime;
            if (mControl.checkpoint) mControl.checkpoint();
            return report;
        }
        if (mControl.checkpoint && mControl.checkpointInterval > 0.0 &&
            std::chrono::duration<double>(Clock::now() - lastCheckpoint).count() >=
                mControl.checkpointInterval) {
            // The checkpoint records the wall time so far; the loop keeps counting from its
            // own start, so the value is restored afterwards.
            const double before = g.wallTimeBefore;
            g.wallTimeBefore = wallSoFar();
            mControl.checkpoint();
            g.wallTimeBefore = before;
            lastCheckpoint = Clock::now();
        }
        if (!g.turned && mState.time + mState.dt > g.tTurn)
            mState.dt = std::max(g.tTurn - mState.time, 1e-15);
        report.minStep = std::min(report.minStep, mState.dt);
        report.maxStep = std::max(report.maxStep, mState.dt);
        step(compactionModel(), mState, mWs);
        mGuard.afterStep(mState, mWs);
        const Wall& up = mState.walls[kUpperPunch];
        if (up.normalForce > report.maxUpperForce) {
            report.maxUpperForce = up.normalForce;
            report.timeOfMaxForce = mState.time;
            report.upperZAtMaxForce = up.point.z();
        }
        report.maxLowerForce =
            std::max(report.maxLowerForce, mState.walls[kLowerPunch].normalForce);
        report.maxDieRadialForce =
            std::max(report.maxDieRadialForce, mState.walls[kDieWall].normalForce);
        // After h_min the cycle ends once the tablet has been left alone and at rest for
        // stop_after_release: the upper punch touches nothing and the translational kinetic energy
        // per particle is below the fill's rest threshold, fill.ke_threshold [choice].
        if (up.contacts > 0 || (g.turned && cc.stopAfterRelease > 0.0 && !bedAtRest()))
            g.lastUnrest = mState.time;
        if (!g.turned && mState.time >= g.tTurn) {
            g.turned = true;
            report.bondsAtMax = mState.bonds.aliveCount();
            report.strengthAtMax = strength();
            record(onRow);
            emit(sinks, phase, "max_compression");
            if (!cc.unload) break;
        }
        if (mConfig.output.seriesInterval <= 0.0 || mState.time >= g.nextRow) {
            record(onRow);
            while (g.nextRow <= mState.time)
                g.nextRow += std::max(mConfig.output.seriesInterval, 1e-300);
        }
        if (mConfig.output.interval > 0.0 && mState.time >= g.nextFrame) {
            emit(sinks, phase, "");
            while (g.nextFrame <= mState.time) g.nextFrame += mConfig.output.interval;
        }
        if (progress && mState.steps % 2000 == 0)
            progress(phase, mState.time - g.t0, g.tEnd - g.t0, mState.steps);
        if (g.turned && up.contacts == 0 && report.releaseTime < 0.0)
            report.releaseTime = mState.time;
        if (g.turned && up.contacts > 0) report.releaseTime = -1.0;
        if (g.turned && cc.stopAfterRelease > 0.0 &&
            mState.time - g.lastUnrest >= cc.stopAfterRelease)
            break;
    }
    // The punch leaves the die region: it no longer takes part.
    record(onRow);
    report.bondsFinal = mState.bonds.aliveCount();
    report.strengthFinal = strength();
    report.bondsFormed = mState.bonds.formed;
    report.bondsReformed = mState.bonds.reformed;
    report.bondsBroken = mState.bonds.broken;
    report.simulatedTime = mState.time - g.t0;
    report.steps = mState.steps - g.steps0;
    emit(sinks, phase, "end_of_cycle");
    report.wallTime = wallSoFar();
    return report;
}

}  // namespace tabletsim
