// scenario/after_cycle.h — what follows the compaction cycle: the ejection, the relaxation on the
// die table and the diametral (Brazilian) breaking tests (docs/model.md §12–§13).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analysis/tablet_strength.h"
#include "scenario/die.h"
#include "scenario/frame.h"
#include "scenario/run_control.h"

namespace tabletsim {

/// One row of ejection.csv.
struct EjectionRow {
    double time = 0.0;            ///< [s]
    double punchZ = 0.0;          ///< lower punch face above its place during the fill [m]
    double punchForce = 0.0;      ///< normal force on the lower punch [N]
    double dieAxialForce = 0.0;   ///< z component of the force on the die wall (friction) [N]
    double dieRadialForce = 0.0;  ///< Σ normal force on the die wall [N]
    int bonds = 0;
    std::int64_t bondsBroken = 0;  ///< since the end of the cycle
};

struct EjectionReport {
    double stroke = 0.0;            ///< lower punch travel to the die table [m]
    double maxPunchForce = 0.0;     ///< peak ejection force on the lower punch [N]
    double punchZAtMaxForce = 0.0;  ///< [m]
    double maxDieAxialForce = 0.0;  ///< largest die-wall friction, along +z [N]
    std::int64_t bondsBroken = 0;
    int particlesFallen = 0;     ///< knocked off the rim onto the die table, set aside
    double simulatedTime = 0.0;  ///< [s]
    std::int64_t steps = 0;
    std::vector<EjectionRow> rows;
};

struct RelaxationReport {
    TabletShape endOfCycle;                  ///< in the die after the cycle: the spheres' extent
    TabletShape relaxed;                     ///< on the die table, at rest
    double axialRecovery = 0.0;              ///< (t − h_min)/h_min [-]
    double axialRecoveryFromCycleEnd = 0.0;  ///< (t − t_end of cycle)/t_end of cycle [-]
    double radialRecovery = 0.0;             ///< (D − D_die)/D_die [-]
    int looseParticles = 0;  ///< touching and bonded to nothing of the tablet: left out of tests
    std::int64_t bondsBroken = 0;
    int bonds = 0;          ///< live bonds of the relaxed tablet
    double strength = 0.0;  ///< S_t of the relaxed tablet (Eq. 6) [N]
    bool atRest = true;     ///< came to rest within ejection.relaxation_max_time
    std::vector<std::string> warnings;
    double simulatedTime = 0.0;  ///< [s]
    std::int64_t steps = 0;
};

/// One row of breaking.csv.
struct BreakingRow {
    double time = 0.0;    ///< [s]
    double travel = 0.0;  ///< upper platen travel since the test started [m]
    double force = 0.0;   ///< platen force, averaged over the row [N]
    int bonds = 0;
    std::int64_t bondsBroken = 0;  ///< since the test started
};

/// One diametral test of the relaxed tablet.
struct BreakingTest {
    double orientation = 0.0;    ///< turn about the tablet's axis [deg]
    double peakForce = 0.0;      ///< the breaking force F, simulated [N]
    double travelAtPeak = 0.0;   ///< [m]
    double timeOfPeak = 0.0;     ///< [s]
    bool broke = false;          ///< the force fell by force_drop after its peak
    double timeOfBreak = 0.0;    ///< when it fell [s] (broke only)
    double planeStrength = 0.0;  ///< Σ F_BMax across the loaded diametral plane at the start [N]
    double planeBrokenAtPeak = 0.0;  ///< share of that plane's bonds broken by the peak [-]
    double planeBroken = 0.0;        ///< ... and by the test's end [-]
    double inertialNumber = 0.0;     ///< of the platen speed at the plane's mean strength (Eq. 8)
    std::int64_t bondsBroken = 0;
    std::vector<double> fragmentMass;  ///< mass shares of the fragments, falling [-]
    std::vector<BrokenBond> brokenBonds;
    std::vector<BreakingRow> rows;
    double simulatedTime = 0.0;  ///< [s]
    std::int64_t steps = 0;
};

struct AfterCycleReport {
    EjectionReport ejection;
    RelaxationReport relaxation;
    std::vector<BreakingTest> tests;
    std::vector<std::string> testWarnings;  ///< tests that did not break, said how
    double wallTime = 0.0;                  ///< [s]
};

/// Ejects the tablet `sim` has pressed (its cycle complete), lets it relax on the die table and,
/// where [breaking_test] is on, breaks it once per orientation, each test from the relaxed tablet.
/// Frames go to `sinks` (phases "eject", "relax", "test"); a stop request throws Interrupted (the
/// phases restart from the end of the cycle; `control`'s checkpoints are not taken). An inertial
/// number above 1e-3 throws ConfigError.
AfterCycleReport ejectAndTest(DieSimulation& sim, const std::vector<FrameSink*>& sinks,
                              const RunControl& control, const ProgressFn& progress = {});

/// The largest inertial number a test may have (quasi-static).
inline constexpr double kMaxInertialNumber = 1e-3;

}  // namespace tabletsim
