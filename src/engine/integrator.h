// engine/integrator.h — the step loop: velocity Verlet with an adaptive Δt (docs/model.md §6),
// the walls' prescribed motion, the lists' rebuilds and the Z-order re-sort (docs/engine.md).
#pragma once

#include <vector>

#include "engine/force_pass.h"
#include "engine/kernels/kernels.h"
#include "engine/neighbor_list.h"
#include "engine/options.h"
#include "engine/team.h"
#include "engine/wall_list.h"
#include "model/model.h"
#include "state/state.h"

namespace tabletsim {

/// What the drift keeps between steps.
struct DriftCache {
    BlockSplit split;                     ///< its particle blocks among a team's threads
    std::vector<DriftMeasure> perThread;  ///< each thread's measure of its drift
    double minRadius = 0.0;               ///< smallest radius, set by initialize() [m]
    double maxRadius = 0.0;               ///< largest radius [m]
};

/// The engine's caches, one per module, and its options; never needed to continue a run (a
/// State and its Model are). One Workspace steps one State.
struct Workspace {
    explicit Workspace(const EngineOptions& engineOptions = {}) : options(engineOptions) {}
    EngineOptions options;
    NeighborCache neighbors;
    WallListCache wallList;
    ForcePassCache forces;
    DriftCache drift;
    TeamGovernor team;
};

/// Kinetic energy of the particles, summed in id order (deterministic).
struct EnergySummary {
    double translational = 0.0;  ///< Σ ½·m·v² [J]
    double rotational = 0.0;     ///< Σ ½·I·ω² [J]
};

/// Builds the caches, evaluates forces at the current state without advancing the contact
/// histories, and picks Δt. Call after the particle set or the walls changed outside step().
/// Keeps the storage order: a resumed run puts the interrupted run's forces back by storage index
/// afterwards.
void initialize(const Model& model, State& state, Workspace& ws);

/// One velocity-Verlet step of length state.dt: half kick, drift, walls to t + Δt, the lists
/// rebuilt where stale, forces, half kick; then chooses the next Δt.
void step(const Model& model, State& state, Workspace& ws);

/// Reorders particle storage (new index k holds old index order[k]; a subset removes particles)
/// together with their wall history; the pair list is rebuilt at the next step, history kept by id.
void reorderParticles(State& state, Workspace& ws, const std::vector<int>& order);

EnergySummary kineticEnergy(const State& state, const Workspace& ws);

/// Moves every prescribed wall to time t (position, and the velocity over the last drift dt).
void moveWalls(std::vector<Wall>& walls, double t, double dt);

}  // namespace tabletsim
