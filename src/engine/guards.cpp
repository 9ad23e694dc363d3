// engine/guards.cpp — divergence checks on a State.
#include "engine/guards.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace tabletsim {

namespace {

const char* kStepHint =
    "likely cause: a time step too large for the stiffness (lower time.stiffness_factor or "
    "time.max_step) or contact constants far stiffer than the rest of the config";

std::string num(double v) {
    char s[32];
    std::snprintf(s, sizeof s, "%.4g", v);
    return s;
}

/// A limit as the user gave it: the shortest text that reads back as the same double.
std::string exact(double v) {
    char s[32];
    for (int digits = 1; digits <= 17; ++digits) {
        std::snprintf(s, sizeof s, "%.*g", digits, v);
        if (std::strtod(s, nullptr) == v) break;
    }
    return s;
}

Divergence diverged(std::string quantity, ParticleId particle, std::string description) {
    std::string message = description + "; " + kStepHint;
    return Divergence{std::move(quantity), particle, std::move(description), std::move(message)};
}

}  // namespace

std::optional<Divergence> findDivergence(const State& s, const GuardLimits& limits, double energy,
                                         double previousEnergy) {
    const ParticleStore& p = s.particles;
    const std::string at = " at t = " + num(s.time) + " s (step " + std::to_string(s.steps) + ")";
    for (int i = 0; i < p.size(); ++i) {
        const bool finite = p.position.col(i).allFinite() && p.velocity.col(i).allFinite() &&
                            p.angularVelocity.col(i).allFinite() && p.force.col(i).allFinite();
        if (!finite)
            return diverged("non-finite state", p.id[i],
                            "particle " + std::to_string(p.id[i]) +
                                " has a non-finite position, velocity or force" + at);
    }
    const PairList& pl = s.pairs;
    for (int c = 0; c < pl.size(); ++c) {
        const int i = pl.first[c], j = pl.second[c];
        if (i >= p.size() || j >= p.size()) continue;
        const double overlap =
            p.radius[i] + p.radius[j] - (p.position.col(i) - p.position.col(j)).norm();
        const double smaller = std::min(p.radius[i], p.radius[j]);
        if (overlap > limits.maxOverlapFraction * smaller)
            return diverged("overlap", p.id[i],
                            "particles " + std::to_string(p.id[i]) + " and " +
                                std::to_string(p.id[j]) + " overlap by " + num(overlap / smaller) +
                                " of the smaller radius" + at + " (limit " +
                                exact(limits.maxOverlapFraction) + ")");
    }
    for (const Wall& w : s.walls) {
        if (!w.enabled) continue;
        for (int i = 0; i < p.size(); ++i) {
            const Vec3 x = p.position.col(i);
            bool through = false;
            if (w.kind == Wall::Kind::kPlane) {
                through = (x - w.point).dot(w.normal) < 0.0;
            } else if (x.z() >= w.zMin && x.z() <= w.zMax - p.radius[i]) {
                // (within a radius of a bore's end a sphere may stand over the rim: the die
                // table's face is not modelled)
                const Vec3 d = x - w.point;
                through = (d - d.dot(w.normal) * w.normal).norm() > w.radius;
            }
            if (through)
                return diverged("outside the die", p.id[i],
                                "particle " + std::to_string(p.id[i]) + " passed through the " +
                                    w.name + " (centre at " + num(1e3 * x.x()) + ", " +
                                    num(1e3 * x.y()) + ", " + num(1e3 * x.z()) + " mm)" + at);
        }
    }
    if (previousEnergy >= 0.0 && energy > limits.energyFloor &&
        energy > limits.energyJump * std::max(previousEnergy, limits.energyFloor))
        return diverged("kinetic energy", -1,
                        "the kinetic energy jumped from " + num(previousEnergy) + " J to " +
                            num(energy) + " J" + at + " (more than ×" + exact(limits.energyJump) +
                            " between two checks)");
    return std::nullopt;
}

}  // namespace tabletsim
