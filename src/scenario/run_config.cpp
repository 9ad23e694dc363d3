// scenario/run_config.cpp — the checks of a RunConfig: every key's range (config_keys.h) and the
// conditions between keys, every problem at once.
#include "scenario/run_config.h"

#include <algorithm>
#include <cmath>

#include "core/machine.h"
#include "core/vec.h"
#include "engine/resolve_model.h"
#include "scenario/build.h"
#include "scenario/config_keys.h"

namespace tabletsim {

namespace {

constexpr std::size_t kMaxNameLength = 200;

using Problems = std::vector<ConfigProblem>;

void fail(Problems& problems, const std::string& key, const std::string& message) {
    problems.push_back({key, message});
}

/// Conditions between a material's keys.
void checkMaterial(const RunConfig& c, const MaterialConfig& m, Problems& problems) {
    const std::string pre = "materials." + m.name + ".";
    const ContactLaw& law = m.material.law;
    if (law.k <= 0.0 && (law.A <= 0.0 || law.a <= 0.0))
        fail(problems, pre + "k",
             pre + "k = " + messageNumber(law.k) +
                 " with A·a = 0: the contact has no stiffness; set k > 0 or A, a > 0");
    if (c.unloading == Unloading::kPlastic && law.B <= 0.0)
        fail(problems, pre + "B",
             pre +
                 "B = 0 with unloading = \"plastic\": the unloading slope would be infinite; use "
                 "B > 0 or unloading = \"paper\"");
}

/// The free scenario's particles and planes.
void checkFree(const RunConfig& c, Problems& problems) {
    if (c.free.particles.empty())
        fail(problems, "free.particle",
             "free scenario without particles: add [[free.particle]] tables");
    auto checkMaterialName = [&](const std::string& key, const std::string& name) {
        if (!c.material(name))
            fail(problems, key,
                 key + " = \"" + name + "\": no such material; define [materials." + name + "]");
    };
    for (size_t i = 0; i < c.free.particles.size(); ++i) {
        const std::string key = "free.particle[" + std::to_string(i) + "]";
        FreeParticle particle = c.free.particles[i], defaults;
        checkRanges(freeParticleSection(), key, particle, defaults, c, problems);
        checkMaterialName(key + ".material", particle.material);
    }
    for (size_t i = 0; i < c.free.planes.size(); ++i) {
        const std::string key = "free.plane[" + std::to_string(i) + "]";
        FreePlane plane = c.free.planes[i], defaults;
        checkRanges(freePlaneSection(), key, plane, defaults, c, problems);
        const auto& n = plane.normal;
        if (!(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) > 0.0))
            fail(problems, key + ".normal",
                 key + ".normal = [0, 0, 0]: expected a non-zero vector towards the particles");
        checkMaterialName(key + ".material", plane.material);
    }
}

std::string mm(double metres) {
    return messageNumber(1e3 * metres) + " mm";
}

/// The bytes free.trajectory_interval makes trajectories.csv (and output.interval the frames)
/// grow to by the end, estimated at time step dt [s] before the run.
double expectedFreeOutputBytes(const RunConfig& c, double dt) {
    // A trajectory row is 11 numbers of up to 24 characters; a frame ~150 bytes per particle.
    constexpr double kRowBytes = 11 * 24, kFrameBytesPerParticle = 150;
    const double n = static_cast<double>(c.free.particles.size());
    const double steps = c.free.duration / dt;
    const double rows = c.free.trajectoryInterval > 0.0
                            ? std::min(steps, c.free.duration / c.free.trajectoryInterval)
                            : steps;
    double bytes = (rows + 2) * n * kRowBytes;
    if (c.output.frames && c.output.interval > 0.0)
        bytes +=
            (std::min(steps, c.free.duration / c.output.interval) + 2) * n * kFrameBytesPerParticle;
    return bytes;
}

/// Where the free scenario's particles start: finite, in front of every plane, apart from each
/// other, slow enough for the time step; and what it will write, against free.max_output_mb. A
/// start overlap is elastic energy the first steps release (0.77 of the radius launches a pellet
/// at ~900 m/s): at most 5 % of the radius, or time.max_overlap_fraction if that is smaller.
void checkFreePlacement(const RunConfig& c, Problems& problems) {
    const std::vector<FreeParticle>& ps = c.free.particles;
    constexpr double kMaxStartOverlap = 0.05;
    const double fraction = std::min(kMaxStartOverlap, c.time.maxOverlapFraction);
    auto finite = [](const std::array<double, 3>& v) {
        return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
    };
    auto vec = [](const std::array<double, 3>& v) { return Vec3(v[0], v[1], v[2]); };
    bool placed = true;
    for (size_t i = 0; i < ps.size(); ++i) {
        const std::string key = "free.particle[" + std::to_string(i) + "]";
        for (const auto& [name, v] : {std::pair{"position", ps[i].position},
                                      {"velocity", ps[i].velocity},
                                      {"angular_velocity", ps[i].angularVelocity}})
            if (!finite(v)) {
                fail(problems, key + "." + name,
                     key + "." + name + " = [" + messageNumber(v[0]) + ", " + messageNumber(v[1]) +
                         ", " + messageNumber(v[2]) + "]: expected finite numbers");
                placed = false;
            }
    }
    for (size_t j = 0; j < c.free.planes.size(); ++j)
        if (!finite(c.free.planes[j].point) || !finite(c.free.planes[j].normal)) {
            fail(problems, "free.plane[" + std::to_string(j) + "]",
                 "free.plane[" + std::to_string(j) + "]: point and normal must be finite numbers");
            placed = false;
        }
    if (!placed) return;
    for (size_t i = 0; i < ps.size(); ++i) {
        const std::string key = "free.particle[" + std::to_string(i) + "]";
        const Vec3 x = vec(ps[i].position);
        const double r = ps[i].radius;
        for (size_t j = 0; j < c.free.planes.size(); ++j) {
            const FreePlane& pl = c.free.planes[j];
            const double d = (x - vec(pl.point)).dot(vec(pl.normal).normalized());
            const std::string plane = "free.plane[" + std::to_string(j) + "]";
            if (d < 0.0)
                fail(problems, key + ".position",
                     key + ".position: the centre lies " + mm(-d) + " behind " + plane +
                         " (the side its normal points away from); place it at least its radius (" +
                         mm(r) + ") in front");
            else if (r - d > fraction * r)
                fail(problems, key + ".position",
                     key + ".position: the centre is " + mm(d) + " from " + plane +
                         ", an overlap of " + messageNumber((r - d) / r) +
                         " of its radius (at most " + messageNumber(fraction) +
                         " at the start); place it at least its radius (" + mm(r) + ") in front");
        }
        for (size_t k = 0; k < i; ++k) {
            const double gap = (x - vec(ps[k].position)).norm();
            const double overlap = r + ps[k].radius - gap;
            const double smaller = std::min(r, ps[k].radius);
            if (overlap > fraction * smaller)
                fail(problems, key + ".position",
                     key + " and free.particle[" + std::to_string(k) + "] overlap by " +
                         messageNumber(overlap / smaller) + " of the smaller radius (centres " +
                         mm(gap) + " apart; at most " + messageNumber(fraction) +
                         " at the start); move them apart");
        }
    }
    if (!problems.empty()) return;
    // The time step the run would take, and how far the fastest particle moves in one.
    const Model model = freeRunModel(c, buildFreeState(c));
    const double dt = model.timeStep.maxStep;
    constexpr double kMaxTravelPerStep = 0.1;  // of the radius: a contact takes tens of steps
    for (size_t i = 0; i < ps.size(); ++i) {
        const double speed = vec(ps[i].velocity).norm();
        if (speed * dt > kMaxTravelPerStep * ps[i].radius)
            fail(problems, "free.particle[" + std::to_string(i) + "].velocity",
                 "free.particle[" + std::to_string(i) + "].velocity: " + messageNumber(speed) +
                     " m/s moves it " + messageNumber(speed * dt / ps[i].radius) +
                     " of its radius in one time step (" + messageNumber(dt) + " s); at most " +
                     messageNumber(kMaxTravelPerStep * ps[i].radius / dt) +
                     " m/s at this time step: lower the speed, or time.max_step");
    }
    const double megabytes = expectedFreeOutputBytes(c, dt) / 1e6;
    if (megabytes > c.free.maxOutputMegabytes)
        fail(problems, "free.trajectory_interval",
             "free.trajectory_interval = " + messageNumber(c.free.trajectoryInterval) +
                 " s would write about " + messageNumber(megabytes) + " MB (" +
                 (c.free.trajectoryInterval > 0.0 ? "" : "every step, ") + "time step " +
                 messageNumber(dt) +
                 " s), above free.max_output_mb = " + messageNumber(c.free.maxOutputMegabytes) +
                 "; raise the interval, or free.max_output_mb if you mean it");
}

/// The plastic bond repulsion is the plastic variant's unloading line: the paper variant has its
/// own (B').
void checkBonds(const RunConfig& c, Problems& problems) {
    if (c.bonds.law.repulsion == BondRepulsion::kPlastic && c.unloading == Unloading::kPaper)
        fail(problems, "bonds.repulsion",
             "bonds.repulsion = \"plastic\" with unloading = \"paper\": the paper variant's "
             "bonds unload through its B' switch; set unloading = \"plastic\", or bonds.repulsion "
             "= \"elastic\"");
}

/// The phases after the cycle need what comes before them: the ejection the whole cycle, the
/// breaking test the ejected tablet and its bonds.
void checkAfterCycle(const RunConfig& c, Problems& problems) {
    if (c.ejection.enabled && (!c.compression.enabled || !c.compression.unload))
        fail(problems, "ejection.enabled",
             std::string("ejection.enabled = true with compression.") +
                 (!c.compression.enabled ? "enabled" : "unload") +
                 " = false: the tablet is ejected after the whole compaction cycle; set "
                 "compression.enabled = true and compression.unload = true, or ejection.enabled "
                 "= false");
    if (c.breakingTest.enabled && !c.ejection.enabled)
        fail(problems, "breaking_test.enabled",
             "breaking_test.enabled = true with ejection.enabled = false: the test breaks the "
             "ejected, relaxed tablet; set ejection.enabled = true");
    if (c.breakingTest.enabled && !c.bonds.enabled)
        fail(problems, "breaking_test.enabled",
             "breaking_test.enabled = true with bonds.enabled = false: without bonds the tablet "
             "has no strength to measure; set bonds.enabled = true, or breaking_test.enabled = "
             "false");
}

/// The die scenario's conditions between keys.
void checkDie(const RunConfig& c, Problems& problems) {
    if (!c.material("pellet"))
        fail(problems, "materials.pellet", "the die scenario needs [materials.pellet]");
    if (!c.material("wall"))
        fail(problems, "materials.wall", "the die scenario needs [materials.wall]");
    const ParticlesConfig& p = c.particles;
    double dMax = 0.0;
    switch (p.distribution) {
        case SizeDistribution::kUniform:
            if (p.diameterMax < p.diameterMin)
                fail(problems, "particles.diameter_max",
                     "particles.diameter_max = " + messageNumber(p.diameterMax) +
                         " is below particles.diameter_min = " + messageNumber(p.diameterMin) +
                         "; swap them");
            dMax = p.diameterMax;
            break;
        case SizeDistribution::kMonodisperse:
            dMax = p.diameter;
            break;
        case SizeDistribution::kFile:
            if (p.diameterList.empty())
                fail(problems, "particles.diameter_file",
                     "particles.diameter_file = \"" + p.diameterFile +
                         "\": no diameters read; give a CSV with one diameter in metres per row");
            for (double d : p.diameterList) {
                if (!(d > 0.0)) {
                    fail(problems, "particles.diameter_file",
                         "particles.diameter_file = \"" + p.diameterFile + "\": diameter " +
                             messageNumber(d) + " is not positive");
                    break;
                }
                dMax = std::max(dMax, d);
            }
            break;
    }
    if (dMax > 0.0 && c.die.diameter <= dMax)
        fail(problems, "die.diameter",
             "die.diameter = " + messageNumber(c.die.diameter) +
                 " m is not wider than the largest particle (" + messageNumber(dMax) +
                 " m); widen the die or use smaller particles");
    if (c.compression.enabled && c.compression.minSeparation >= c.die.depth)
        fail(problems, "compression.min_separation",
             "compression.min_separation = " + messageNumber(c.compression.minSeparation) +
                 " m is not below the die depth (" + messageNumber(c.die.depth) +
                 " m): the punch would not enter the die; lower it");
    checkAfterCycle(c, problems);
}

/// Derived from several keys: only meaningful once each of them is valid.
void checkSolidHeight(const RunConfig& c, Problems& problems) {
    if (c.scenario != Scenario::kDie || !c.compression.enabled ||
        c.particles.fillMode != FillMode::kCount || !(c.die.diameter > 0.0) ||
        !(c.compression.minSeparation > 0.0))
        return;
    // The expected solid height; the exact one is checked again after the fill.
    const double solid = c.particles.count * meanSphereVolume(c.particles) /
                         (kPi * 0.25 * c.die.diameter * c.die.diameter);
    const double h = c.compression.minSeparation;
    if (solid > 0.0 && h < kMinSeparationOfSolidHeight * solid)
        fail(problems, "compression.min_separation",
             "compression.min_separation = " + messageNumber(h) + " m is " +
                 messageNumber(100.0 * h / solid) + " % of the bed's expected solid height (" +
                 messageNumber(solid) + " m = sphere volume / die area); below " +
                 messageNumber(100.0 * kMinSeparationOfSolidHeight) +
                 " % the overlaps are beyond the contact model. Raise it or use fewer particles");
}

/// Bytes of memory a die run takes per particle (state, pair list with histories, kernels'
/// buffers: ~800 measured on the paper's tablet, with headroom) and per field voxel (four grids of
/// doubles and the writers' copies).
constexpr double kBytesPerParticle = 1200.0, kBytesPerVoxel = 64.0;
/// Beyond this many steps the constants, not the machine, are wrong: a thousand times the
/// paper's tablet.
constexpr double kMostSteps = 1e10;

/// What `run` would fail on after starting, seen from the config: the time step its constants
/// give against the simulated time, the memory for its particles and field grids against this
/// machine's.
void checkRunCost(const RunConfig& c, Problems& problems) {
    const ParticlesConfig& p = c.particles;
    double dMin = p.diameter;
    if (p.distribution == SizeDistribution::kUniform) dMin = p.diameterMin;
    if (p.distribution == SizeDistribution::kFile && !p.diameterList.empty())
        dMin = *std::min_element(p.diameterList.begin(), p.diameterList.end());
    // The first-touch time step of the lightest pellet on a pellet and on the wall, by the same
    // rule the run resolves (docs/model.md §6).
    State probe;
    probe.particles.add(0, Vec3::Zero(), 0.5 * dMin, c.material("pellet")->material.density,
                        static_cast<std::uint8_t>(materialIndex(c, "pellet")));
    Wall wall;
    wall.kind = Wall::Kind::kPlane;
    wall.material = materialIndex(c, "wall");
    probe.walls.push_back(wall);
    Model model = buildModel(c);
    model.timeStep.maxStep = 0.0;
    double dt = resolveModel(model, probe.particles, probe.walls).timeStep.maxStep;
    if (c.time.rule.maxStep > 0.0) dt = std::min(dt, c.time.rule.maxStep);
    const double simulated =
        c.fill.maxTime + (c.compression.enabled ? 2.0 * c.compression.halfPeriod : 0.0);
    const double steps = simulated / dt;
    if (!(steps <= kMostSteps))
        fail(problems, "materials.pellet",
             "the time step these constants give is " + messageNumber(dt) +
                 " s (first touch of a " + mm(dMin) + " pellet, materials.pellet k = " +
                 messageNumber(c.material("pellet")->material.law.k) +
                 ", A = " + messageNumber(c.material("pellet")->material.law.A) +
                 ", a = " + messageNumber(c.material("pellet")->material.law.a) +
                 ", time.max_step, time.stiffness_factor): up to " + messageNumber(steps) +
                 " steps for " + messageNumber(simulated) +
                 " s of fill and cycle; check the constants (the paper's k = 20.7 N/m, a = 20000 "
                 "/m, A = 0.003105 N)");
    // Memory: particles (fill_mode volume: the die's volume at random close packing) and the
    // field grids over the die, plus their kernel margin.
    const double dieVolume = kPi * 0.25 * c.die.diameter * c.die.diameter * c.die.depth;
    const double particles = p.fillMode == FillMode::kCount
                                 ? static_cast<double>(p.count)
                                 : 0.64 * dieVolume / std::max(meanSphereVolume(p), 1e-30);
    double voxels = 0.0;
    if (c.output.fields) {
        const double dMean = std::cbrt(6.0 / kPi * meanSphereVolume(p));
        const double h = c.output.voxelSize > 0.0 ? c.output.voxelSize : 0.25 * dMean;
        const double width = c.output.kernelWidth > 0.0 ? c.output.kernelWidth : dMean;
        const double margin = 2.0 * (4.0 * width / 2.355 + h);
        voxels = std::pow((c.die.diameter + margin) / h + 1.0, 2) *
                 ((c.die.depth + c.fill.regionHeight + margin) / h + 1.0);
        if (!(voxels <= 1e9))
            return fail(
                problems, "output.voxel_size",
                "output.voxel_size = " + messageNumber(c.output.voxelSize) + " m gives about " +
                    messageNumber(voxels) +
                    " voxels over the die, more than the 1e9 a field frame can hold; raise it "
                    "(0 = a quarter of the mean diameter), or set output.fields = false");
    }
    const double need = particles * kBytesPerParticle + voxels * kBytesPerVoxel;
    const double have = physicalMemoryBytes();
    if (have > 0.0 && need > 0.9 * have)
        fail(problems, "particles.count",
             "the run needs about " + messageNumber(std::ceil(need / 1e8) / 10.0) + " GB (" +
                 messageNumber(particles) + " particles" +
                 (voxels > 0.0 ? ", " + messageNumber(voxels) + " field voxels" : "") +
                 "), this machine has " + messageNumber(std::floor(have / 1e8) / 10.0) +
                 " GB; use fewer particles" +
                 (voxels > 0.0 ? " or a coarser output.voxel_size" : "") +
                 ", or a machine with more memory");
}

}  // namespace

std::vector<ConfigProblem> validate(const RunConfig& config) {
    Problems problems;
    RunConfig c = config;  // (the tables' fields give mutable access)
    // The name is the run directory's under runs/: one plain path component of a length every
    // file system takes (a series adds "_seed<S>_h<h>mm" to it).
    const bool plain = !c.name.empty() && c.name != "." && c.name != ".." &&
                       std::none_of(c.name.begin(), c.name.end(), [](char ch) {
                           return ch == '/' || static_cast<unsigned char>(ch) < 0x20;
                       });
    if (!plain || c.name.size() > kMaxNameLength)
        fail(problems, "name",
             "name = \"" + (c.name.size() > 60 ? c.name.substr(0, 60) + "…" : c.name) + "\"" +
                 (c.name.size() > kMaxNameLength
                      ? " has " + std::to_string(c.name.size()) + " characters"
                      : "") +
                 ": expected a plain name of 1 to " + std::to_string(kMaxNameLength) +
                 " characters without '/' or control characters, not \".\" or \"..\"; it names "
                 "the run directory runs/<name>, e.g. name = \"tablet_317\"");
    if (c.threads > mostThreads())
        fail(problems, "threads",
             "threads = " + std::to_string(c.threads) + ": expected 0 (every core) to " +
                 std::to_string(mostThreads()) + " (4 × this machine's " +
                 std::to_string(coreCount()) +
                 " cores); results do not depend on it, so e.g. threads = 0");
    RunConfig defaults;
    forEachSection([&](const auto& section) {
        checkRanges(section, section.name, section.of(c), section.of(defaults), c, problems);
    });
    for (MaterialConfig& m : c.materials) {
        // (a material's defaults are the default material's of that name, else the pellet's)
        MaterialConfig fallback = defaults.materials.front();
        if (const MaterialConfig* same = defaults.material(m.name)) fallback = *same;
        checkRanges(materialSection(), "materials." + m.name, m, fallback, c, problems);
        checkMaterial(c, m, problems);
    }
    checkBonds(c, problems);
    if (c.scenario == Scenario::kFree) {
        checkFree(c, problems);
        if (problems.empty()) checkFreePlacement(c, problems);
        return problems;
    }
    checkDie(c, problems);
    if (problems.empty()) checkSolidHeight(c, problems);
    if (problems.empty()) checkRunCost(c, problems);
    return problems;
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
