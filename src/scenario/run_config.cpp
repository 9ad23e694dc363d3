// scenario/run_config.cpp — range and consistency checks of a RunConfig, every problem at once.
#include "scenario/run_config.h"

#include <cmath>
#include <sstream>

#include "core/vec.h"

namespace tabletsim {

namespace {

std::string num(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
}

struct Checker {
    std::vector<ConfigProblem> problems;
    void positive(const std::string& key, double v, const std::string& fix) {
        if (!(v > 0.0) || !std::isfinite(v))
            problems.push_back(
                {key, key + " = " + num(v) + ": expected a positive number; " + fix});
    }
    void nonNegative(const std::string& key, double v, const std::string& fix) {
        if (!(v >= 0.0) || !std::isfinite(v))
            problems.push_back({key, key + " = " + num(v) + ": expected ≥ 0; " + fix});
    }
    void range(const std::string& key, double v, double lo, double hi, const std::string& fix) {
        if (!(v >= lo && v <= hi))
            problems.push_back({key, key + " = " + num(v) + ": expected a value in [" + num(lo) +
                                         ", " + num(hi) + "]; " + fix});
    }
    void fail(const std::string& key, const std::string& message) {
        problems.push_back({key, message});
    }
};

}  // namespace

std::vector<ConfigProblem> validate(const RunConfig& c) {
    Checker ck;
    if (c.name.empty() || c.name.find('/') != std::string::npos)
        ck.fail("name",
                "name = \"" + c.name +
                    "\": expected a non-empty name without '/'; it names the run directory");
    ck.range("threads", c.threads, 0, 4096, "use 0 for all cores");
    ck.nonNegative("gravity", c.gravity, "gravity is the magnitude along −z in m/s²");
    ck.nonNegative("skin", c.skin, "use 0 for the automatic skin");
    for (const MaterialConfig& m : c.materials) {
        const std::string pre = "materials." + m.name + ".";
        ck.nonNegative(pre + "k", m.k, "k is the linear stiffness of Eq. 1 in N/m (paper: 900)");
        ck.nonNegative(pre + "a", m.a, "a is the exponential rate of Eq. 1 in 1/m (paper: 60000)");
        ck.nonNegative(pre + "A", m.A,
                       "A is the exponential magnitude of Eq. 1 in N (paper: 0.00032)");
        if (m.k <= 0.0 && (m.A <= 0.0 || m.a <= 0.0))
            ck.fail(pre + "k",
                    pre + "k = " + num(m.k) +
                        " with A·a = 0: the contact has no stiffness; set k > 0 or A, a > 0");
        ck.range(pre + "B", m.B, 0.0, 1.0, "B is the fraction of work returned (paper: 0.1)");
        if (c.unloading == Unloading::kPlastic && m.B <= 0.0)
            ck.fail(pre + "B", pre +
                                   "B = 0 with unloading = \"plastic\": the unloading slope would "
                                   "be infinite; use B > 0 or unloading = \"paper\"");
        ck.nonNegative(pre + "friction", m.friction,
                       "friction is the Coulomb coefficient μ (paper: 0.3)");
        ck.positive(pre + "density", m.density, "density is in kg/m³ (paper: 1530)");
    }
    ck.positive("time.velocity_factor", c.time.velocityFactor, "typical 0.01–0.05");
    ck.nonNegative("time.max_step", c.time.maxStep, "use 0 for the automatic bound");
    ck.positive("time.max_overlap_fraction", c.time.maxOverlapFraction,
                "overlap / smaller radius that stops a run as diverged (default 1; the paper's "
                "3.17 mm tablet reaches 0.6)");
    if (!(c.time.energyJump > 1.0))
        ck.fail("time.energy_jump", "time.energy_jump = " + num(c.time.energyJump) +
                                        ": expected > 1; the kinetic-energy growth within 100 "
                                        "steps that stops a run as diverged (default 1e4)");
    ck.range("time.stiffness_factor", c.time.stiffnessFactor, 0.0, 1.0,
             "use 0 for the default (0.10 plastic, 0.02 paper)");
    if (c.time.growthLimit < 1.0)
        ck.fail("time.growth_limit",
                "time.growth_limit = " + num(c.time.growthLimit) +
                    ": expected ≥ 1; a step may grow by at most this factor (default 1.05)");
    ck.nonNegative("output.field_interval", c.output.fieldInterval,
                   "use 0 for fields at events only");
    ck.nonNegative("output.voxel_size", c.output.voxelSize, "use 0 for a quarter mean diameter");
    ck.nonNegative("output.kernel_width", c.output.kernelWidth, "use 0 for one mean diameter");
    ck.nonNegative("output.interval", c.output.interval, "use 0 for no frames");
    ck.nonNegative("output.checkpoint_interval", c.output.checkpointInterval,
                   "seconds of wall time; 0 writes checkpoints at phase ends only");
    ck.nonNegative("output.series_interval", c.output.seriesInterval,
                   "in seconds of simulated time");
    ck.positive("output.force_scale", c.output.forceScale,
                "simulated / press force (paper: 0.001)");

    if (c.scenario == Scenario::kFree) {
        ck.positive("free.duration", c.free.duration, "simulated time in seconds");
        ck.nonNegative("free.trajectory_interval", c.free.trajectoryInterval,
                       "0 writes every step");
        if (c.free.particles.empty())
            ck.fail("free.particle",
                    "free scenario without particles: add [[free.particle]] tables");
        for (size_t i = 0; i < c.free.particles.size(); ++i) {
            const FreeParticle& fp = c.free.particles[i];
            const std::string key = "free.particle[" + std::to_string(i) + "]";
            ck.positive(key + ".radius", fp.radius, "radius in metres");
            if (!c.material(fp.material))
                ck.fail(key + ".material", key + ".material = \"" + fp.material +
                                               "\": no such material; define [materials." +
                                               fp.material + "]");
        }
        for (size_t i = 0; i < c.free.planes.size(); ++i) {
            const FreePlane& pl = c.free.planes[i];
            const std::string key = "free.plane[" + std::to_string(i) + "]";
            const double len = std::sqrt(pl.normal[0] * pl.normal[0] + pl.normal[1] * pl.normal[1] +
                                         pl.normal[2] * pl.normal[2]);
            if (!(len > 0.0))
                ck.fail(
                    key + ".normal",
                    key + ".normal = [0, 0, 0]: expected a non-zero vector towards the particles");
            if (!c.material(pl.material))
                ck.fail(key + ".material", key + ".material = \"" + pl.material +
                                               "\": no such material; define [materials." +
                                               pl.material + "]");
        }
        return ck.problems;
    }

    // Die scenario.
    if (!c.material("pellet"))
        ck.fail("materials.pellet", "the die scenario needs [materials.pellet]");
    if (!c.material("wall")) ck.fail("materials.wall", "the die scenario needs [materials.wall]");
    const ParticlesConfig& p = c.particles;
    if (p.fillMode == FillMode::kCount)
        ck.range("particles.count", p.count, 1, 1e8, "the paper's tablet has 616 pellets");
    double dMax = 0.0;
    switch (p.distribution) {
        case SizeDistribution::kUniform:
            ck.positive("particles.diameter_min", p.diameterMin,
                        "diameters are in metres (paper: 0.71e-3)");
            ck.positive("particles.diameter_max", p.diameterMax,
                        "diameters are in metres (paper: 1.00e-3)");
            if (p.diameterMax < p.diameterMin)
                ck.fail("particles.diameter_max", "particles.diameter_max = " + num(p.diameterMax) +
                                                      " is below particles.diameter_min = " +
                                                      num(p.diameterMin) + "; swap them");
            dMax = p.diameterMax;
            break;
        case SizeDistribution::kMonodisperse:
            ck.positive("particles.diameter", p.diameter,
                        "diameter in metres (paper mean: 0.855e-3)");
            dMax = p.diameter;
            break;
        case SizeDistribution::kFile:
            if (p.diameterList.empty())
                ck.fail(
                    "particles.diameter_file",
                    "particles.diameter_file = \"" + p.diameterFile +
                        "\": no diameters read; give a CSV with one diameter in metres per row");
            for (double d : p.diameterList) {
                if (!(d > 0.0)) {
                    ck.fail("particles.diameter_file", "particles.diameter_file = \"" +
                                                           p.diameterFile + "\": diameter " +
                                                           num(d) + " is not positive");
                    break;
                }
                dMax = std::max(dMax, d);
            }
            break;
    }
    ck.positive("die.diameter", c.die.diameter, "the paper's die is 9.0e-3 m");
    ck.positive("die.depth", c.die.depth, "the paper's cavity is 7.0e-3 m deep");
    if (dMax > 0.0 && c.die.diameter <= dMax)
        ck.fail("die.diameter", "die.diameter = " + num(c.die.diameter) +
                                    " m is not wider than the largest particle (" + num(dMax) +
                                    " m); widen the die or use smaller particles");
    ck.nonNegative("fill.region_height", c.fill.regionHeight, "use 0 for the automatic height");
    ck.range("fill.generation_fraction", c.fill.generationFraction, 0.01, 0.5,
             "sphere volume over generation-region volume; random placement fails above ~0.35");
    ck.positive("fill.ke_threshold", c.fill.keThreshold,
                "kinetic energy per particle in J (default 1e-13)");
    ck.nonNegative("fill.settle_time", c.fill.settleTime, "seconds of simulated time");
    ck.positive("fill.max_time", c.fill.maxTime, "seconds of simulated time");
    ck.range("fill.overfill", c.fill.overfill, 1.0, 5.0,
             "volume mode generates this much more than the die holds");
    if (c.compression.enabled) {
        ck.positive("compression.min_separation", c.compression.minSeparation,
                    "the paper's tablets: 3.17e-3 to 3.50e-3 m");
        ck.positive("compression.half_period", c.compression.halfPeriod,
                    "T_c in seconds (paper: 0.5)");
        if (c.compression.minSeparation >= c.die.depth)
            ck.fail("compression.min_separation",
                    "compression.min_separation = " + num(c.compression.minSeparation) +
                        " m is not below the die depth (" + num(c.die.depth) +
                        " m): the punch would not enter the die; lower it");
        ck.nonNegative("compression.start_gap", c.compression.startGap, "metres above the bed");
        ck.nonNegative("compression.stop_after_release", c.compression.stopAfterRelease,
                       "seconds; 0 runs the full cycle");
    }
    // Derived from several keys: only meaningful once each of them is valid.
    if (ck.problems.empty() && c.compression.enabled && c.particles.fillMode == FillMode::kCount &&
        c.die.diameter > 0.0 && c.compression.minSeparation > 0.0) {
        // The expected solid height; the exact one is checked again after the fill.
        const double solid = c.particles.count * meanSphereVolume(c.particles) /
                             (kPi * 0.25 * c.die.diameter * c.die.diameter);
        if (solid > 0.0 && c.compression.minSeparation < kMinSeparationOfSolidHeight * solid)
            ck.fail("compression.min_separation",
                    "compression.min_separation = " + num(c.compression.minSeparation) + " m is " +
                        num(100.0 * c.compression.minSeparation / solid) +
                        " % of the bed's expected solid height (" + num(solid) +
                        " m = sphere volume / die area); below " +
                        num(100.0 * kMinSeparationOfSolidHeight) +
                        " % the overlaps are beyond the contact model. Raise it or use fewer "
                        "particles");
    }
    ck.nonNegative("bonds.min_force", c.bonds.minForce,
                   "F_mb in N: pairs pressed harder than this bond");
    ck.nonNegative("bonds.coefficient", c.bonds.coefficient,
                   "K_b in N/m²: breaking force per contact area");
    ck.range("bonds.relaxation", c.bonds.relaxation, 0.0, 1.0, "k_rel of Eq. 2");
    if (!(c.bonds.reformLimit >= 1.0))
        ck.fail("bonds.reform_limit", "bonds.reform_limit = " + num(c.bonds.reformLimit) +
                                          ": expected ≥ 1; B_lim of Eq. 4 (paper: 1.05)");
    ck.nonNegative("bonds.damping_ratio", c.bonds.dampingRatio,
                   "fraction of critical damping (default 0.1)");
    return ck.problems;
}

double meanSphereVolume(const ParticlesConfig& p) {
    switch (p.distribution) {
        case SizeDistribution::kMonodisperse:
            return kPi / 6.0 * p.diameter * p.diameter * p.diameter;
        case SizeDistribution::kUniform: {
            // E[d³] for d uniform in [lo, hi] = (hi⁴ − lo⁴) / (4·(hi − lo)).
            const double lo = p.diameterMin, hi = p.diameterMax;
            const double d3 =
                hi > lo ? (std::pow(hi, 4) - std::pow(lo, 4)) / (4.0 * (hi - lo)) : lo * lo * lo;
            return kPi / 6.0 * d3;
        }
        case SizeDistribution::kFile: {
            double v = 0.0;
            for (double d : p.diameterList) v += kPi / 6.0 * d * d * d;
            return p.diameterList.empty() ? 0.0 : v / static_cast<double>(p.diameterList.size());
        }
    }
    return 0.0;
}

}  // namespace tabletsim
