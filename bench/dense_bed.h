// bench/dense_bed.h — a dense, resting bed of N pellets in a die, built on a jittered lattice.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "engine/engine.h"
#include "scenario/run_config.h"

namespace tabletsim::bench {

/// The benchmarks' die: a cylinder of the given radius [m] and a fixed lower punch at z = 0.
inline std::vector<Wall> dieAndLowerPunch(double dieRadius) {
    Wall die;
    die.kind = Wall::Kind::kCylinder;
    die.name = "die";
    die.radius = dieRadius;
    Wall floor;
    floor.name = "lower_punch";
    floor.normal = Vec3::UnitZ();
    return {die, floor};
}

/// How a bed's pellets are numbered: along the lattice's rows (as they are placed: storage in id
/// order keeps plane neighbours a plane of the bed apart) or along the engine's Z-order curve
/// through neighbour-grid cells (partners nearer in storage on average, at irregular strides).
enum class BedIds { kLatticeRows, kZCurve };

/// N pellets (0.71–1.00 mm, ρ = 1530) on a jittered simple-hexagonal lattice at ~0.6 packing in a
/// die sized for a bed about as high as wide, slightly pressed together, under gravity. The paper's
/// contact law and the default plastic unloading. Returns model + state ready to step, stored in
/// id order with ids numbered as `ids` says.
inline void makeDenseBed(int n, Model& model, State& s, std::uint64_t seed = 1,
                         BedIds ids = BedIds::kLatticeRows) {
    RunConfig defaults;
    Material pellet;
    pellet.law = ContactLaw{900.0, 60000.0, 0.00032, 0.1};
    pellet.friction = 0.3;
    pellet.density = 1530.0;
    model.materials = {pellet};
    model.unloading = Unloading::kPlastic;
    model.timeStep.stiffnessFactor = defaultStiffnessFactor(Unloading::kPlastic);
    Rng rng(seed);
    const double spacing = 0.84e-3;  // just below the mean diameter: neighbours touch
    const double dieR = spacing * std::cbrt(0.5 * n);
    const double dz = spacing * std::sqrt(2.0 / 3.0), dy = spacing * std::sqrt(3.0) / 2;
    int placed = 0;
    for (int layer = 0; placed < n; ++layer)
        for (int row = 0; row * dy < 2 * dieR && placed < n; ++row)
            for (int col = 0; col * spacing < 2 * dieR && placed < n; ++col) {
                const double x = -dieR + col * spacing + (row % 2) * 0.5 * spacing +
                                 (layer % 2) * 0.25 * spacing;
                const double y = -dieR + row * dy + (layer % 2) * 0.3 * spacing;
                const double r = 0.5 * rng.uniform(0.71e-3, 1.00e-3);
                if (std::hypot(x, y) > dieR - 0.5e-3) continue;
                const double z = 0.5e-3 + layer * dz;
                s.particles.add(placed, Vec3(x, y, z), r, 1530.0, 0);
                ++placed;
            }
    s.walls = dieAndLowerPunch(dieR);
    model = resolveModel(model, s.particles, s.walls);
    if (ids == BedIds::kZCurve) {
        const double maxRadius =
            *std::max_element(s.particles.radius.begin(), s.particles.radius.end());
        s.particles.select(zOrder(s.particles, neighborCellEdge(model, maxRadius)));
        for (int k = 0; k < s.particles.size(); ++k) s.particles.id[k] = k;
    }
}

/// Steps the lattice takes to relax into contact before timed steps begin.
constexpr int kRelaxSteps = 300;
/// Timed steps are steps kRelaxSteps … kRelaxSteps + kWindow − 1 of a bed, whatever N: the
/// pressed lattice keeps expanding and settling for thousands of steps (at 1000 pellets, 2.4
/// pairs per pellet after 33 000 steps against 3.0 after 12 000), so a case that runs more
/// steps because it is faster must not run them on a looser bed.
constexpr int kWindow = 200;

/// The bed of n pellets (makeDenseBed, seed 1), initialized and relaxed by kRelaxSteps steps. The
/// workspace's team governor carries over from the last bed, as in one long run.
inline void relaxedBed(int n, BedIds ids, Model& model, State& s, Workspace& ws) {
    s = State{};  // (the old state freed first: peak RSS counts one bed)
    const TeamGovernor governor = ws.team;
    ws = Workspace{};
    ws.team = governor;
    model = Model{};
    makeDenseBed(n, model, s, /*seed=*/1, ids);
    initialize(model, s, ws);
    for (int k = 0; k < kRelaxSteps; ++k) step(model, s, ws);
}

}  // namespace tabletsim::bench
