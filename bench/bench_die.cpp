// bench/bench_die.cpp — the die-compaction benchmark case on tabletsim's engine, and the packed bed
// it shares with LIGGGHTS and LAMMPS (bench/compare_peers).
//
//   bench_die bed N OUT.data [--seed S]        build and relax a bed; write it as a LAMMPS data
//   file bench_die run BED.data --law linear|eq1 --steps S --dt DT --travel D [--threads T]
//                                               press it; print one JSON line of timings and forces
#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/heap.h"
#include "core/rng.h"
#include "dense_bed.h"
#include "engine/engine.h"
#include "scenario/run_config.h"

using namespace tabletsim;

namespace {

constexpr double kDensity = 1530.0;  // [kg/m³]
constexpr double kFriction = 0.3;    // μ [-]

/// The comparison law: Eq. 1 with A = 0, a linear spring k = 900 N/m, and B = 0.1 (plastic
/// unloading: restitution √B = 0.316); Coulomb friction μ = 0.3 with tangential history, k_t =
/// 2/7·k. The peers use the same spring and friction and a viscous normal damping with the same
/// restitution for the mean pair (bench/peers/*.in), so their punch forces must be comparable.
ContactLaw linearLaw() {
    return ContactLaw{900.0, 60000.0, 0.0, 0.1};
}
/// The settling law: the same spring without normal dissipation (the quench dissipates), so the
/// bed rests without plastic memory that the peers could not be given.
ContactLaw elasticLaw() {
    return ContactLaw{900.0, 60000.0, 0.0, 1.0};
}
/// tabletsim's own law: the calibrated Eq. 1 (exponential on) with plastic unloading, B = 0.1.
ContactLaw eq1Law() {
    return ContactLaw{20.7, 20000.0, 0.003105, 0.1};
}

struct Bed {
    ParticleStore particles;
    double dieRadius = 0.0;  // [m]
    double top = 0.0;        // highest sphere top [m]
};

/// Writes the bed as a LAMMPS/LIGGGHTS data file (atom_style sphere / granular: id type diameter
/// density x y z); the die radius is in the header comment so `run` can read it back.
void writeBed(const std::string& path, const ParticleStore& p, double dieRadius) {
    std::vector<double> tops(p.size());
    for (int i = 0; i < p.size(); ++i) tops[i] = p.position(2, i) + p.radius[i];
    std::sort(tops.begin(), tops.end());
    const double top = tops.back();
    // The surface the punch must reach before it presses the bed, not a last loose pellet.
    const double surface = tops[static_cast<size_t>(0.95 * (tops.size() - 1))];
    std::ofstream out(path);
    out.precision(17);
    out << "tabletsim bench bed: die_radius " << dieRadius << " top " << top << " surface "
        << surface << "\n\n"
        << p.size() << " atoms\n1 atom types\n\n"
        << -1.05 * dieRadius << " " << 1.05 * dieRadius << " xlo xhi\n"
        << -1.05 * dieRadius << " " << 1.05 * dieRadius << " ylo yhi\n"
        << -1e-3 << " " << top + 2e-3 << " zlo zhi\n\nAtoms\n\n";
    for (int i = 0; i < p.size(); ++i)
        out << i + 1 << " 1 " << 2.0 * p.radius[i] << " " << kDensity << " " << p.position(0, i)
            << " " << p.position(1, i) << " " << p.position(2, i) << "\n";
    if (!out) throw std::runtime_error("cannot write " + path);
}

Bed readBed(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    Bed bed;
    std::string line, word;
    std::getline(in, line);
    std::istringstream head(line.substr(line.find("die_radius")));
    head >> word >> bed.dieRadius >> word >> bed.top;
    while (std::getline(in, line) && line != "Atoms") {
    }
    int id, type;
    double d, rho, x, y, z;
    while (in >> id >> type >> d >> rho >> x >> y >> z)
        bed.particles.add(id - 1, Vec3(x, y, z), 0.5 * d, rho, 0);
    if (bed.particles.size() == 0 || bed.dieRadius <= 0.0)
        throw std::runtime_error(path + ": not a bench bed (no atoms or no die radius)");
    return bed;
}

void setMaterial(Model& model, const ContactLaw& law) {
    Material m;
    m.law = law;
    m.friction = kFriction;
    m.density = kDensity;
    model.materials = {m};
    model.unloading = Unloading::kPlastic;
}

/// bed: pellets (0.71–1.00 mm, seed) on the sites of a close-packed (ABC) lattice 0.90 mm apart
/// in a die about as wide as the bed is high (a quarter of the neighbour pairs overlap, by at most
/// 0.1 mm), then settled with the elastic linear law under a quench (velocities × q after every
/// step): 1500 steps without gravity (q = 0.9) push the overlaps apart, 1500 at 100 g (q = 0.999)
/// let every pellet drop into contact, 1000 at 100 g (q = 0.95) stop the motion, 3000 at 1 g
/// (q = 0.99) and 1500 at 1 g (q = 0.9) relax the bed to its weight. The cost does not grow with
/// the bed's height.
int makeBed(int n, const std::string& out, std::uint64_t seed) {
    Model model;
    setMaterial(model, elasticLaw());
    State s;
    Rng rng(seed);
    const double site = 0.90e-3;                                    // [m]
    const double siteVolume = site * site * site / std::sqrt(2.0);  // per close-packed site [m³]
    // π·R²·2R = n·siteVolume: the lattice is as high as the die is wide.
    const double dieR = std::cbrt(n * siteVolume / (2.0 * kPi)) + 0.5 * site;
    const double dy = site * std::sqrt(3.0) / 2.0, dz = site * std::sqrt(2.0 / 3.0);
    const int across = static_cast<int>(2.0 * dieR / site) + 2;
    for (int layer = 0; s.particles.size() < n; ++layer) {
        const double shiftX = (layer % 3) * 0.5 * site, shiftY = (layer % 3) * dy / 3.0;
        for (int row = -across; row <= across && s.particles.size() < n; ++row)
            for (int col = -across; col <= across && s.particles.size() < n; ++col) {
                const double x = col * site + (row & 1) * 0.5 * site + shiftX;
                const double y = row * dy + shiftY;
                if (std::hypot(x, y) > dieR - 0.5 * site) continue;
                s.particles.add(s.particles.size(), Vec3(x, y, 0.5 * site + layer * dz),
                                0.5 * rng.uniform(0.71e-3, 1.00e-3), kDensity, 0);
            }
    }
    s.walls = bench::dieAndLowerPunch(dieR);
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    auto settle = [&](int steps, double gravity, double quench) {
        model.gravity = Vec3(0, 0, -gravity);
        initialize(model, s, ws);
        for (int k = 0; k < steps; ++k) {
            step(model, s, ws);
            s.particles.velocity *= quench;
            s.particles.angularVelocity *= quench;
        }
    };
    settle(1500, 0.0, 0.9);
    settle(1500, 100 * 9.81, 0.999);
    settle(1000, 100 * 9.81, 0.95);
    settle(3000, 9.81, 0.99);
    settle(1500, 9.81, 0.9);
    long touching = 0;
    for (std::uint8_t t : ws.forces.pairTouching) touching += t;
    writeBed(out, s.particles, dieR);
    double top = 0.0;
    for (int i = 0; i < n; ++i)
        top = std::max(top, s.particles.position(2, i) + s.particles.radius[i]);
    std::printf(
        "{\"N\": %d, \"die_radius_m\": %.6g, \"bed_height_m\": %.6g, \"settle_steps\": %d, "
        "\"max_speed_m_s\": %.3g, \"contacts_per_particle\": %.3f}\n",
        n, dieR, top, 8500, s.maxSpeed, 2.0 * touching / n);
    return 0;
}

/// This process's peak resident set [KB].
long peakRssKb() {
    // VmHWM starts afresh at exec; getrusage's ru_maxrss keeps the forking parent's peak where
    // that was larger (bench/compare_peers.py's Python, ~15 MB, above a 616-pellet run's 5 MB).
    std::ifstream status("/proc/self/status");
    for (std::string line; std::getline(status, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
    rusage u{};  // (no procfs)
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss;
}

/// run: die cylinder, fixed lower punch at z = 0, upper punch from the bed top down by `travel`
/// along docs/model.md §5's half cosine over the whole run (rest to rest); fixed Δt.
int runBed(const std::string& path, const std::string& lawName, long steps, double dt,
           double travel, int threads) {
    omp_set_num_threads(threads);
    Bed bed = readBed(path);
    Model model;
    if (lawName == "linear")
        setMaterial(model, linearLaw());
    else if (lawName == "eq1")
        setMaterial(model, eq1Law());
    else
        throw std::runtime_error("--law " + lawName + ": expected linear or eq1");
    // A fixed step: Δt_max = dt and the adaptive limits out of reach (the peers use fixed steps).
    model.timeStep.maxStep = dt;
    model.timeStep.stiffnessFactor = 1e9;
    model.timeStep.velocityFactor = 1e9;
    double rMax = 0.0;
    for (double r : bed.particles.radius) rMax = std::max(rMax, r);
    model.skin = 0.2 * rMax;
    State s;
    s.particles = std::move(bed.particles);
    s.walls = bench::dieAndLowerPunch(bed.dieRadius);
    Wall upper;
    upper.name = "upper_punch";
    upper.normal = -Vec3::UnitZ();
    upper.point = Vec3(0, 0, bed.top);
    upper.motion.kind = WallMotion::Kind::kSinusoid;
    upper.motion.start = bed.top;
    upper.motion.turn = bed.top - travel;
    upper.motion.halfPeriod = steps * dt;
    s.walls.push_back(upper);
    model = resolveModel(model, s.particles, s.walls);
    Workspace ws;
    initialize(model, s, ws);
    double maxForce = 0.0;
    const auto start = std::chrono::steady_clock::now();
    for (long k = 0; k < steps; ++k) {
        step(model, s, ws);
        maxForce = std::max(maxForce, s.walls[2].force.z());
    }
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    long touching = 0;
    for (std::uint8_t t : ws.forces.pairTouching) touching += t;
    const int n = s.particles.size();
    std::printf(
        "{\"code\": \"tabletsim\", \"law\": \"%s\", \"N\": %d, \"threads\": %d, \"steps\": %ld, "
        "\"dt_s\": %.6g, \"wall_s\": %.4f, \"particle_steps_per_s\": %.6g, "
        "\"upper_force_end_N\": %.6g, \"upper_force_max_N\": %.6g, \"lower_force_end_N\": %.6g, "
        "\"contacts_per_particle\": %.3f, \"neighbor_builds\": %lld, \"peak_rss_kb\": %ld, "
        "\"resorts\": %lld, \"wall_list_builds\": %lld, \"wall_pairs_listed\": %d, "
        "\"crossing_pairs_per_step\": %.1f, \"pairs_listed\": %d, \"final_dt_s\": %.6g}\n",
        lawName.c_str(), n, threads, steps, dt, wall, n * double(steps) / wall,
        s.walls[2].force.z(), maxForce, -s.walls[1].force.z(), 2.0 * touching / n,
        static_cast<long long>(s.neighborBuilds), peakRssKb(),
        static_cast<long long>(ws.neighbors.resorts), static_cast<long long>(ws.wallList.builds),
        s.wallContacts.size(), static_cast<double>(ws.forces.crossingPairsEvaluated) / steps,
        s.pairs.size(), s.dt);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    keepFreedBlocksInTheHeap();  // as tabletsim does
    try {
        if (argc >= 4 && std::string(argv[1]) == "bed") {
            std::uint64_t seed = 1;
            for (int k = 4; k + 1 < argc; k += 2)
                if (std::string(argv[k]) == "--seed") seed = std::stoull(argv[k + 1]);
            return makeBed(std::stoi(argv[2]), argv[3], seed);
        }
        if (argc >= 3 && std::string(argv[1]) == "run") {
            std::string law = "linear";
            long steps = 1000;
            double dt = 5e-7, travel = 0.0;
            int threads = 1;
            for (int k = 3; k + 1 < argc; k += 2) {
                const std::string key = argv[k], value = argv[k + 1];
                if (key == "--law")
                    law = value;
                else if (key == "--steps")
                    steps = std::stol(value);
                else if (key == "--dt")
                    dt = std::stod(value);
                else if (key == "--travel")
                    travel = std::stod(value);
                else if (key == "--threads")
                    threads = std::stoi(value);
                else
                    throw std::runtime_error("unknown option " + key);
            }
            return runBed(argv[2], law, steps, dt, travel, threads);
        }
        std::fprintf(stderr,
                     "usage: bench_die bed N OUT.data [--seed S]\n"
                     "       bench_die run BED.data --law linear|eq1 --steps S --dt DT "
                     "--travel D [--threads T]\n");
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_die: %s\n", e.what());
        return 1;
    }
}
