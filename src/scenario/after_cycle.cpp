// scenario/after_cycle.cpp — ejection, relaxation and the diametral breaking tests.
#include "scenario/after_cycle.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "core/errors.h"
#include "engine/contact_network.h"
#include "scenario/config_keys.h"
#include "scenario/rest_clock.h"
#include "scenario/run_guard.h"

namespace tabletsim {

namespace {

/// A number in this file's messages: 4 significant digits unless told.
std::string fmt(double v, int significant = 4) {
    return messageNumber(v, significant);
}

/// One phase's step loop: the stop request, the step and the divergence guard.
class PhaseStepper {
  public:
    PhaseStepper(const Model& model, State& state, Workspace& ws, const RunConfig& config,
                 const RunControl& control, const ProgressFn& progress, std::string phase)
        : mModel(model),
          mState(state),
          mWs(ws),
          mGuard(config.time),
          mControl(control),
          mProgress(progress),
          mPhase(std::move(phase)) {}

    void step(double tEnd) {
        if ((mControl.stopRequested && *mControl.stopRequested) ||
            mState.steps == mControl.stopAfterStep)
            throw Interrupted("stopped during the " + mPhase + " at t = " + fmt(mState.time, 6) +
                              " s; the ejection and breaking tests restart from the end of the "
                              "cycle (they are deterministic)");
        tabletsim::step(mModel, mState, mWs);
        mGuard.afterStep(mState, mWs);
        if (mProgress && mState.steps % 2000 == 0)
            mProgress(mPhase, mState.time - mStart, tEnd - mStart, mState.steps);
    }

  private:
    const Model& mModel;
    State& mState;
    Workspace& mWs;
    RunGuard mGuard;
    const RunControl& mControl;
    const ProgressFn& mProgress;
    std::string mPhase;
    double mStart = mState.time;
};

void emit(const std::vector<FrameSink*>& sinks, const Model& model, const State& state,
          std::vector<int> coordination, const std::string& phase, const std::string& event,
          const std::vector<int>* fragment = nullptr) {
    const Frame frame{
        state,    std::move(coordination),
        phase,    event,
        fragment, anyWantsContacts(sinks) ? contactNetwork(model, state) : ContactNetwork{}};
    for (FrameSink* s : sinks) s->write(frame);
}

/// Translational kinetic energy per particle of the tablet, the heaviest piece held by bonds and
/// contacts [J]: a pellet or a few left alone on the die table roll on without resistance (ideal
/// spheres), so only the tablet's are counted [choice].
double tabletKineticEnergyPerParticle(const State& s, const std::vector<int>& piece) {
    double energy = 0.0;
    int counted = 0;
    for (int i = 0; i < s.particles.size(); ++i) {
        if (piece[i] != 0) continue;
        energy += 0.5 * s.particles.mass[i] * s.particles.velocity.col(i).squaredNorm();
        ++counted;
    }
    return counted > 0 ? energy / counted : 0.0;
}

EjectionRow ejectionRow(const State& s, std::int64_t brokenBefore) {
    EjectionRow r;
    r.time = s.time;
    r.punchZ = s.walls[kLowerPunch].point.z();
    r.punchForce = s.walls[kLowerPunch].normalForce;
    r.dieAxialForce = s.walls[kDieWall].force.z();
    r.dieRadialForce = s.walls[kDieWall].normalForce;
    r.bonds = s.bonds.aliveCount();
    r.bondsBroken = s.bonds.broken - brokenBefore;
    return r;
}

/// Keeps particles `kept` (storage indices, in order) and removes the rest with their bonds: those
/// are logged as broken where `bondsBreak` (a pellet torn off), else dropped (a loose piece set
/// aside with its own bonds).
void removeParticles(const Model& model, State& s, Workspace& ws, const std::vector<int>& kept,
                     bool bondsBreak) {
    const ParticleStore& p = s.particles;
    std::vector<char> stays(static_cast<size_t>(*std::max_element(p.id.begin(), p.id.end())) + 1,
                            0);
    for (int i : kept) stays[p.id[i]] = 1;
    BondStore& bonds = s.bonds;
    const std::vector<int> indexOfId = indexById(p);
    for (int b : bonds.byKey()) {
        if (stays[bonds.idA[b]] && stays[bonds.idB[b]]) continue;
        bonds.alive[b] = 0;
        if (!bondsBreak) continue;
        const Vec3 mid = 0.5 * (p.position.col(indexOfId[bonds.idA[b]]) +
                                p.position.col(indexOfId[bonds.idB[b]]));
        ++bonds.broken;
        bonds.brokenLog.push_back({s.time, bonds.idA[b], bonds.idB[b], mid, bonds.breakForce[b]});
    }
    reorderParticles(s, ws, kept);
    initialize(model, s, ws);
}

/// A pellet knocked off the tablet's rim as it leaves the bore lands on the die table, whose face
/// is not modelled: one whose centre is outside the bore and below the table's face is set aside
/// (removed, its bonds broken, and counted) [choice, docs/model.md §12].
void setAsideFallenOnTable(const DieSimulation& sim, State& s, Workspace& ws,
                           EjectionReport& report) {
    const double r2 = sim.dieRadius() * sim.dieRadius(), table = sim.tableZ();
    const ParticleStore& p = s.particles;
    auto fallen = [&](int i) {
        return p.position(2, i) < table && p.position.col(i).head<2>().squaredNorm() >= r2;
    };
    bool any = false;
    for (int i = 0; i < p.size() && !any; ++i) any = fallen(i);
    if (!any) return;
    std::vector<int> kept;
    for (int i = 0; i < p.size(); ++i)
        if (fallen(i))
            ++report.particlesFallen;
        else
            kept.push_back(i);
    removeParticles(sim.model(), s, ws, kept, /*bondsBreak=*/true);
}

/// The lower punch's stroke from its place to the die table; the upper punch withdrawn, the die's
/// bore ending at the table (docs/model.md §12).
EjectionReport eject(DieSimulation& sim, const std::vector<FrameSink*>& sinks,
                     const RunControl& control, const ProgressFn& progress) {
    const RunConfig& c = sim.config();
    State& s = sim.state();
    Workspace& ws = sim.workspace();
    EjectionReport report;
    const std::int64_t brokenBefore = s.bonds.broken;
    const std::int64_t stepsBefore = s.steps;
    const double t0 = s.time;
    Wall& lower = s.walls[kLowerPunch];
    const double z0 = lower.point.z();
    report.stroke = sim.tableZ() - z0;
    const double duration = report.stroke / c.ejection.speed;
    s.walls[kUpperPunch].enabled = false;
    s.walls[kUpperPunch].motion.kind = WallMotion::Kind::kFixed;
    s.walls[kDieWall].zMax = sim.tableZ();
    lower.motion.kind = c.ejection.profile == StrokeProfile::kLinear ? WallMotion::Kind::kLinear
                                                                     : WallMotion::Kind::kCosine;
    lower.motion.start = z0;
    lower.motion.turn = sim.tableZ();
    lower.motion.t0 = t0;
    lower.motion.halfPeriod = duration;
    initialize(sim.model(), s, ws);
    report.rows.push_back(ejectionRow(s, brokenBefore));
    PhaseStepper stepper(sim.model(), s, ws, c, control, progress, "ejection");
    double nextRow = t0 + c.output.seriesInterval, nextFrame = t0 + c.output.interval;
    const double tEnd = t0 + duration;
    while (s.time < tEnd) {
        // The last step lands on the table.
        if (s.time + s.dt > tEnd) s.dt = std::max(tEnd - s.time, 1e-15);
        stepper.step(tEnd);
        setAsideFallenOnTable(sim, s, ws, report);
        const Wall& punch = s.walls[kLowerPunch];
        if (punch.normalForce > report.maxPunchForce) {
            report.maxPunchForce = punch.normalForce;
            report.punchZAtMaxForce = punch.point.z();
        }
        report.maxDieAxialForce = std::max(report.maxDieAxialForce, s.walls[kDieWall].force.z());
        if (c.output.seriesInterval <= 0.0 || s.time >= nextRow || s.time >= tEnd) {
            report.rows.push_back(ejectionRow(s, brokenBefore));
            while (nextRow <= s.time) nextRow += std::max(c.output.seriesInterval, 1e-300);
        }
        if (c.output.interval > 0.0 && s.time >= nextFrame && s.time < tEnd) {
            emit(sinks, sim.model(), s, ws.forces.coordination, "eject", "");
            while (nextFrame <= s.time) nextFrame += c.output.interval;
        }
    }
    emit(sinks, sim.model(), s, ws.forces.coordination, "eject", "ejected");
    report.bondsBroken = s.bonds.broken - brokenBefore;
    report.simulatedTime = s.time - t0;
    report.steps = s.steps - stepsBefore;
    return report;
}

/// The ejected tablet on the die table, free of the die, until at rest; then what touches or is
/// bonded to nothing of it is set aside (docs/model.md §12).
RelaxationReport relax(DieSimulation& sim, const TabletShape& endOfCycle,
                       const std::vector<FrameSink*>& sinks, const RunControl& control,
                       const ProgressFn& progress) {
    const RunConfig& c = sim.config();
    State& s = sim.state();
    Workspace& ws = sim.workspace();
    RelaxationReport report;
    report.endOfCycle = endOfCycle;
    const std::int64_t brokenBefore = s.bonds.broken;
    const std::int64_t stepsBefore = s.steps;
    const double t0 = s.time;
    s.walls[kDieWall].enabled = false;
    s.walls[kLowerPunch].motion.kind = WallMotion::Kind::kFixed;  // (at the table, where it ended)
    initialize(sim.model(), s, ws);
    PhaseStepper stepper(sim.model(), s, ws, c, control, progress, "relaxation");
    const double tEnd = t0 + c.ejection.relaxationMaxTime;
    RestClock rest(c.fill.keThreshold, c.fill.settleTime);
    double nextFrame = t0 + c.output.interval;
    std::vector<int> piece;
    for (;;) {
        stepper.step(tEnd);
        // Which particles the tablet has changes slowly: looked up every 100 steps.
        if (piece.empty() || s.steps % 100 == 0) piece = findPieces(s, /*touching=*/true).label;
        const double perParticle = tabletKineticEnergyPerParticle(s, piece);
        if (rest.rested(perParticle, s.time)) break;
        if (c.output.interval > 0.0 && s.time >= nextFrame) {
            emit(sinks, sim.model(), s, ws.forces.coordination, "relax", "");
            while (nextFrame <= s.time) nextFrame += c.output.interval;
        }
        if (s.time >= tEnd) {
            // A tablet that creeps on just above the threshold is measured and tested as it is: a
            // study should not lose every other tablet to one [choice].
            report.atRest = false;
            report.warnings.push_back(
                "relaxation: the ejected tablet did not come to rest within "
                "ejection.relaxation_max_time = " +
                fmt(c.ejection.relaxationMaxTime) +
                " s (translational kinetic energy per particle of the tablet " + fmt(perParticle) +
                " J, threshold fill.ke_threshold = " + fmt(c.fill.keThreshold) +
                " J); it is measured and tested as it is. Raise ejection.relaxation_max_time to "
                "let it settle");
            break;
        }
    }
    emit(sinks, sim.model(), s, ws.forces.coordination, "relax", "relaxed");
    const Pieces pieces = findPieces(s, /*touching=*/true);
    std::vector<int> tablet;
    for (int i = 0; i < s.particles.size(); ++i)
        if (pieces.label[i] == 0) tablet.push_back(i);
    report.looseParticles = s.particles.size() - static_cast<int>(tablet.size());
    if (report.looseParticles > 0) removeParticles(sim.model(), s, ws, tablet, false);
    report.relaxed = measureTablet(s.particles, Vec3::UnitZ());
    const double h = c.compression.minSeparation;
    report.axialRecovery = (report.relaxed.thickness - h) / h;
    report.axialRecoveryFromCycleEnd =
        (report.relaxed.thickness - endOfCycle.thickness) / endOfCycle.thickness;
    report.radialRecovery = (report.relaxed.diameter - c.die.diameter) / c.die.diameter;
    report.bondsBroken = s.bonds.broken - brokenBefore;
    report.bonds = s.bonds.aliveCount();
    report.strength = sim.strength();
    report.simulatedTime = s.time - t0;
    report.steps = s.steps - stepsBefore;
    return report;
}

/// A frame kept back until the test knows whether it follows the peak.
struct HeldFrame {
    State state;
    std::vector<int> coordination;
    std::vector<int> fragment;
};

/// The relaxed tablet turned about its axis by `degrees`, then laid on its side: the axis along
/// y, the load along z (docs/model.md §13). Contact histories turn with it; wall contacts start
/// afresh.
void layOnSide(State& s, const Vec3& centre, double degrees) {
    const Eigen::Matrix3d turn = (Eigen::AngleAxisd(-0.5 * kPi, Vec3::UnitX()) *
                                  Eigen::AngleAxisd(degrees * kPi / 180.0, Vec3::UnitZ()))
                                     .toRotationMatrix();
    ParticleStore& p = s.particles;
    for (int i = 0; i < p.size(); ++i) {
        p.position.col(i) = centre + turn * (p.position.col(i) - centre);
        p.velocity.col(i) = turn * p.velocity.col(i);
        p.angularVelocity.col(i) = turn * p.angularVelocity.col(i);
    }
    for (ContactHistory& h : s.pairs.history) h.tangential = turn * h.tangential;
    for (ContactHistory& h : s.wallContacts.history) h = ContactHistory{};
}

BreakingTest breakOnce(const DieSimulation& sim, const State& relaxed, double clock, double degrees,
                       const std::vector<FrameSink*>& sinks, const RunControl& control,
                       const ProgressFn& progress) {
    const RunConfig& c = sim.config();
    const BreakingTestConfig& bt = c.breakingTest;
    State s = relaxed;
    s.time = clock;
    Workspace ws(sim.workspace().options);
    BreakingTest test;
    test.orientation = degrees;
    const TabletShape shape = measureTablet(s.particles, Vec3::UnitZ());
    layOnSide(s, shape.centroid, degrees);
    double zLow = std::numeric_limits<double>::infinity(), zHigh = -zLow, dMean = 0.0;
    for (int i = 0; i < s.particles.size(); ++i) {
        zLow = std::min(zLow, s.particles.position(2, i) - s.particles.radius[i]);
        zHigh = std::max(zHigh, s.particles.position(2, i) + s.particles.radius[i]);
        dMean += 2.0 * s.particles.radius[i];
    }
    dMean /= std::max(1, s.particles.size());
    // The inertial number at the strength of the loaded plane (the axis and the load span it):
    // the mean tensile stress there when it cracks is its Σ F_BMax over D·t.
    const std::vector<std::uint64_t> plane = bondsAcrossPlane(s, shape.centroid, Vec3::UnitX());
    test.planeStrength = bondStrengthAcrossPlane(s, shape.centroid, Vec3::UnitX());
    const double pressure = test.planeStrength / (shape.diameter * shape.thickness);
    const double density = c.material("pellet")->material.density;
    const double strainRate = bt.platenSpeed / shape.diameter;
    if (pressure > 0.0) {
        test.inertialNumber = inertialNumber(strainRate, dMean, density, pressure);
        if (test.inertialNumber > kMaxInertialNumber)
            throw ConfigError(
                "breaking_test.platen_speed = " + fmt(bt.platenSpeed) +
                " m/s: the test's inertial number is " + fmt(test.inertialNumber) +
                " (strain rate " + fmt(strainRate) + " 1/s, mean pellet " + fmt(1e3 * dMean) +
                " mm, the loaded plane's bond strength " + fmt(pressure / 1e3) + " kPa), above " +
                fmt(kMaxInertialNumber) + ", so the test is not quasi-static; use at most " +
                fmt(bt.platenSpeed * kMaxInertialNumber / test.inertialNumber) + " m/s");
    }
    Wall& die = s.walls[kDieWall];
    die.enabled = false;
    Wall& lower = s.walls[kLowerPunch];
    lower.name = "lower_platen";
    lower.point = Vec3(shape.centroid.x(), shape.centroid.y(), zLow);
    lower.normal = Vec3::UnitZ();
    lower.motion = WallMotion{};
    Wall& upper = s.walls[kUpperPunch];
    upper.name = "upper_platen";
    upper.enabled = true;
    const double start = zHigh + bt.gap, travel = bt.gap + bt.maxStrain * shape.diameter;
    upper.point = Vec3(shape.centroid.x(), shape.centroid.y(), start);
    upper.normal = -Vec3::UnitZ();
    upper.motion.kind = WallMotion::Kind::kLinear;
    upper.motion.start = start;
    upper.motion.turn = start - travel;
    upper.motion.t0 = s.time;
    upper.motion.halfPeriod = travel / bt.platenSpeed;
    const double tEnd = s.time + upper.motion.halfPeriod;
    // Without gravity [choice]: at force_scale the tablet's weight is a thousandth of what the
    // simulated forces would make it, comparable to the first platen forces, and a tablet on its
    // side rolls on the lower platen before the upper one holds it (docs/model.md §13).
    Model model = sim.model();
    model.gravity = Vec3::Zero();
    initialize(model, s, ws);

    const std::int64_t brokenBefore = s.bonds.broken, stepsBefore = s.steps;
    const size_t logBefore = s.bonds.brokenLog.size();
    const double t0 = s.time;
    auto pieces = [&] { return findPieces(s, /*touching=*/false).label; };
    {
        const std::vector<int> fragment = pieces();
        emit(sinks, model, s, ws.forces.coordination, "test", "test_start", &fragment);
    }
    PhaseStepper stepper(model, s, ws, c, control, progress, "breaking test");
    std::optional<HeldFrame> peakFrame;
    std::vector<HeldFrame> afterPeak;
    auto hold = [&] { return HeldFrame{s, ws.forces.coordination, pieces()}; };
    auto emitHeld = [&](const HeldFrame& f, const std::string& event) {
        emit(sinks, model, f.state, f.coordination, "test", event, &f.fragment);
    };
    // The frames held since the peak, now that it is known to have been one.
    auto releaseHeld = [&] {
        if (peakFrame) emitHeld(*peakFrame, "peak_force");
        for (const HeldFrame& f : afterPeak) emitHeld(f, "");
        peakFrame.reset();
        afterPeak.clear();
    };
    size_t logAtPeak = logBefore;
    double impulse = 0.0, rowStart = t0, nextFrame = t0 + bt.frameInterval;
    // After the drop the platen travels on by after_break_strain·D (within its stroke): the rows
    // and frames show the force past the drop and the crack, which starts inside the tablet,
    // running on [choice, docs/model.md §13]; the breaking force stays the peak before the drop.
    double stop = tEnd;
    while (s.time < stop) {
        const double before = s.time;
        stepper.step(stop);
        impulse += s.walls[kUpperPunch].normalForce * (s.time - before);
        if (bt.frameInterval > 0.0 && s.time >= nextFrame) {
            if (peakFrame) {
                afterPeak.push_back(hold());
            } else {
                const std::vector<int> fragment = pieces();
                emit(sinks, model, s, ws.forces.coordination, "test", "", &fragment);
            }
            while (nextFrame <= s.time) nextFrame += bt.frameInterval;
        }
        if (s.time - rowStart < bt.rowInterval && s.time < stop) continue;
        BreakingRow row;
        row.time = s.time;
        row.travel = start - s.walls[kUpperPunch].point.z();
        row.force = impulse / (s.time - rowStart);
        row.bonds = s.bonds.aliveCount();
        row.bondsBroken = s.bonds.broken - brokenBefore;
        test.rows.push_back(row);
        impulse = 0.0;
        rowStart = s.time;
        if (test.broke) continue;
        if (row.force > test.peakForce) {
            test.peakForce = row.force;
            test.travelAtPeak = row.travel;
            test.timeOfPeak = row.time;
            logAtPeak = s.bonds.brokenLog.size();
            // Frames held since the last peak precede this one: they are periodic frames.
            for (const HeldFrame& f : afterPeak) emitHeld(f, "");
            afterPeak.clear();
            peakFrame = hold();
        } else if (row.bondsBroken > 0 && row.force < (1.0 - bt.forceDrop) * test.peakForce) {
            test.broke = true;
            test.timeOfBreak = s.time;
            releaseHeld();
            const std::vector<int> fragment = pieces();
            emit(sinks, model, s, ws.forces.coordination, "test", "broken", &fragment);
            stop = std::min(tEnd, s.time + bt.afterBreakStrain * shape.diameter / bt.platenSpeed);
            nextFrame = s.time + bt.frameInterval;
        }
    }
    releaseHeld();
    const Pieces fragments = findPieces(s, /*touching=*/false);
    if (!test.broke || s.time > test.timeOfBreak)
        emit(sinks, model, s, ws.forces.coordination, "test", "test_end", &fragments.label);
    for (double share : fragments.massFraction)
        if (share >= bt.fragmentMinMass) test.fragmentMass.push_back(share);
    test.bondsBroken = s.bonds.broken - brokenBefore;
    test.brokenBonds.assign(s.bonds.brokenLog.begin() + static_cast<std::ptrdiff_t>(logBefore),
                            s.bonds.brokenLog.end());
    // How far a crack ran along the loaded plane: a split breaks all its bonds, a tablet that
    // flattens breaks them spread over a band (docs/model.md §13).
    test.planeBroken = shareBroken(plane, test.brokenBonds);
    test.planeBrokenAtPeak =
        shareBroken(plane, std::span(test.brokenBonds).first(logAtPeak - logBefore));
    test.simulatedTime = s.time - t0;
    test.steps = s.steps - stepsBefore;
    return test;
}

/// What a user must know when tests ran to the end of their travel without the force falling:
/// their "breaking force" is the highest force reached, and the loaded plane's bonds broken tell
/// whether the tablet was splitting at all.
std::vector<std::string> unbrokenTestWarnings(const BreakingTestConfig& bt,
                                              const std::vector<BreakingTest>& tests) {
    int unbroken = 0;
    double least = 1.0, most = 0.0;
    for (const BreakingTest& t : tests) {
        if (t.broke) continue;
        ++unbroken;
        least = std::min(least, t.planeBroken);
        most = std::max(most, t.planeBroken);
    }
    if (unbroken == 0) return {};
    const auto percent = [](double share) { return fmt(100.0 * share, 2); };
    return {std::to_string(unbroken) + " of " + std::to_string(tests.size()) +
            " breaking tests did not break: the platen force did not fall by "
            "breaking_test.force_drop = " +
            fmt(bt.forceDrop) + " within breaking_test.max_strain = " + fmt(bt.maxStrain) +
            " of the diameter, so their breaking force is the highest force reached; " +
            (least == most ? percent(most) : percent(least) + "–" + percent(most)) +
            " % of the loaded plane's bonds broke (a split breaks them all), and Eq. 7's σ_t "
            "assumes a split. Raise breaking_test.max_strain to follow the test further "
            "(docs/model.md §13)"};
}

}  // namespace

AfterCycleReport ejectAndTest(DieSimulation& sim, const std::vector<FrameSink*>& sinks,
                              const RunControl& control, const ProgressFn& progress) {
    const auto wallStart = std::chrono::steady_clock::now();
    const RunConfig& c = sim.config();
    AfterCycleReport report;
    const TabletShape endOfCycle = measureTablet(sim.state().particles, Vec3::UnitZ());
    report.ejection = eject(sim, sinks, control, progress);
    report.relaxation = relax(sim, endOfCycle, sinks, control, progress);
    if (c.breakingTest.enabled) {
        // Each test starts a row interval after the phase before it ended: one frame per instant.
        double clock = sim.state().time + c.breakingTest.rowInterval;
        for (int k = 0; k < c.breakingTest.orientations; ++k) {
            const double degrees = 180.0 * k / c.breakingTest.orientations;
            report.tests.push_back(
                breakOnce(sim, sim.state(), clock, degrees, sinks, control, progress));
            clock += report.tests.back().simulatedTime + c.breakingTest.rowInterval;
        }
        report.testWarnings = unbrokenTestWarnings(c.breakingTest, report.tests);
    }
    report.wallTime =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
    return report;
}

}  // namespace tabletsim
