// scenario/run_config.h — every input of a run as plain structs, each default once: here, or in
// the model's own structs where a section is one (ContactLaw, BondParams, TimeStepRule). The keys
// that name them are in config_keys.h.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "model/model.h"

namespace tabletsim {

/// One named material; `pellet` is the particles', `wall` the die's and punches'. Defaults: Eq. 1
/// calibrated to the paper's measured forces (ContactLaw, docs/calibration.md); the printed
/// constants (k = 900, a = 60000, A = 0.00032) are in examples/paper/as_printed/.
struct MaterialConfig {
    std::string name = "pellet";
    Material material;
};

/// The walls' density [kg/m³]: steel (it does not matter, walls are infinitely heavy).
inline constexpr double kWallDensity = 7800.0;

enum class SizeDistribution { kUniform, kMonodisperse, kFile };
enum class FillMode { kCount, kVolume };

struct ParticlesConfig {
    int count = 616;  ///< particles to generate (fill_mode count)
    FillMode fillMode = FillMode::kCount;
    SizeDistribution distribution = SizeDistribution::kUniform;
    double diameterMin = 0.71e-3;      ///< uniform: smallest diameter [m]
    double diameterMax = 1.00e-3;      ///< uniform: largest diameter [m]
    double diameter = 0.855e-3;        ///< monodisperse diameter [m]
    std::string diameterFile;          ///< CSV of diameters [m], one per row
    std::vector<double> diameterList;  ///< diameters read from diameterFile [m]
};

struct DieConfig {
    double diameter = 9.0e-3;  ///< die bore D [m]
    double depth = 7.0e-3;     ///< lower punch below the die table during the fill [m]
};

struct FillConfig {
    double regionHeight =
        0.0;  ///< height of the generation region above the lower punch [m]; 0 = auto
    double generationFraction = 0.2;  ///< auto region height: sphere volume / region volume [-]
    double keThreshold =
        1e-13;                 ///< settled when translational KE per particle stays below this [J]
    double settleTime = 0.02;  ///< ... for this long [s]
    double maxTime = 2.0;      ///< give up (error) after this much simulated time [s]
    double overfill = 1.3;     ///< volume mode: generated sphere volume / (0.6 × die volume) [-]
};

struct CompressionConfig {
    bool enabled = true;
    double minSeparation = 3.17e-3;  ///< h_min, minimum punch separation = tablet thickness [m]
    double halfPeriod = 0.5;         ///< T_c: time from the start to h_min [s]
    double startGap =
        0.05e-3;  ///< a bed standing above the table: punch starts this far above it [m]
    /// End the cycle once the punch has left the tablet and the bed has been at rest (the fill's
    /// criterion) this long [s]; 0 = the full 2·T_c.
    double stopAfterRelease = 0.02;
    bool unload = true;  ///< false: end at maximum compression (calibration runs)
};

enum class StrokeProfile { kLinear, kCosine };

/// Ejection and relaxation after the cycle (docs/model.md §12): the lower punch pushes the tablet
/// up through the die to the die table, then the tablet rests there, free of the die.
struct EjectionConfig {
    bool enabled = false;
    double speed = 0.05;  ///< mean speed of the lower punch's stroke [m/s]
    StrokeProfile profile =
        StrokeProfile::kCosine;      ///< a half cosine (from rest to rest), or constant speed
    double relaxationMaxTime = 0.5;  ///< time the tablet is given to come to rest [s]
};

/// The diametral (Brazilian) test of the relaxed tablet (docs/model.md §13).
struct BreakingTestConfig {
    bool enabled = false;
    int orientations = 3;       ///< tests per tablet, turned about its axis by k·180°/n [-]
    double platenSpeed = 0.01;  ///< speed of the upper platen [m/s]
    double forceDrop = 0.5;     ///< broken once the force falls this fraction below its peak [-]
    double maxStrain = 0.08;    ///< or gives up after this travel / diameter [-]
    double afterBreakStrain = 0.02;  ///< travel / diameter after the drop [-]
    double gap = 0.02e-3;            ///< the upper platen starts this far above the tablet [m]
    double rowInterval = 1e-4;       ///< rows of breaking.csv [s]
    double frameInterval = 1e-3;     ///< VTK frames during a test [s]; 0 = its events only
    double fragmentMinMass = 0.02;   ///< a fragment holds at least this share of the mass [-]
};

/// Bonds (docs/model.md §4): whether they form, and their law.
struct BondConfig {
    bool enabled = true;
    BondParams law;
};

/// The time-step rule (docs/model.md §6) and the divergence guards.
struct TimeConfig {
    TimeStepRule rule;
    double maxOverlapFraction = 1.0;  ///< guard: overlap / smaller radius that stops a run [-]
    double energyJump = 1e4;  ///< guard: kinetic-energy growth within 100 steps that stops it [-]
};

struct OutputConfig {
    double interval = 0.01;        ///< particle frames every this much simulated time [s]; 0 = none
    double seriesInterval = 1e-3;  ///< rows of series.csv [s]
    double forceScale = 0.001;     ///< simulated / press force (docs/model.md §7) [-]
    bool frames = true;            ///< write VTK frames
    bool fields = true;            ///< write OpenVDB fields and (r, h) maps (die runs)
    double fieldInterval = 0.05;   ///< field frames every this much simulated time [s]; 0 = events
    double voxelSize = 0.0;        ///< field voxel size [m]; 0 = a quarter mean diameter
    double kernelWidth = 0.0;      ///< Gaussian FWHM [m]; 0 = one mean diameter
    double checkpointInterval = 60.0;  ///< checkpoint.h5 every this much wall time [s]; 0 = at
                                       ///< phase ends only
};

/// One explicitly given particle of the free scenario.
struct FreeParticle {
    std::array<double, 3> position{0, 0, 0};         ///< [m]
    std::array<double, 3> velocity{0, 0, 0};         ///< [m/s]
    std::array<double, 3> angularVelocity{0, 0, 0};  ///< [rad/s]
    double radius = 0.4275e-3;                       ///< [m]
    std::string material = "pellet";
};

/// One infinite plane of the free scenario.
struct FreePlane {
    std::array<double, 3> point{0, 0, 0};
    std::array<double, 3> normal{0, 0, 1};  ///< towards the particles
    std::string material = "wall";
};

struct FreeConfig {
    double duration = 0.01;              ///< simulated time [s]
    double trajectoryInterval = 0.0;     ///< rows of trajectories.csv [s]; 0 = every step
    double maxOutputMegabytes = 1000.0;  ///< refused above: trajectories + frames, estimated [MB]
    std::vector<FreeParticle> particles;
    std::vector<FreePlane> planes;
};

/// The paper's series: packings (seeds) × thicknesses, each packing filled once.
struct SeriesConfig {
    std::vector<std::uint64_t> seeds;  ///< one packing per seed
    std::vector<double> thicknesses;   ///< h_min of each tablet [m]
    std::string paperTable;            ///< optional CSV shaped like table3_simulated.csv
    std::string measuredTable;         ///< optional CSV shaped like table1_measured.csv
};

enum class Scenario { kDie, kFree };

/// The whole input of a run: read from TOML by io::loadConfig, checked by validate().
struct RunConfig {
    std::string name = "paper_tablet";
    std::uint64_t seed = 1;
    int threads = 0;  ///< 0 = all cores (results do not depend on it)
    Scenario scenario = Scenario::kDie;
    Unloading unloading = Unloading::kPlastic;
    double gravity = kStandardGravity;  ///< magnitude, along −z [m/s²]
    double skin = 0.0;                  ///< Verlet skin [m]; 0 = 0.2 × the largest radius
    std::vector<MaterialConfig> materials{
        MaterialConfig{},
        MaterialConfig{"wall", Material{ContactLaw{}, Material{}.friction, kWallDensity}}};
    ParticlesConfig particles;
    DieConfig die;
    FillConfig fill;
    CompressionConfig compression;
    EjectionConfig ejection;
    BreakingTestConfig breakingTest;
    BondConfig bonds;
    TimeConfig time;
    OutputConfig output;
    FreeConfig free;
    SeriesConfig series;
    std::string sourcePath;  ///< file the config came from, for messages

    const MaterialConfig* material(const std::string& n) const {
        for (const auto& m : materials)
            if (m.name == n) return &m;
        return nullptr;
    }
};

/// One problem found by validate(): the key, the value, what was expected, and a fix.
struct ConfigProblem {
    std::string key;
    std::string message;
};

/// Checks ranges and consistency; returns every problem, empty when the config can run.
std::vector<ConfigProblem> validate(const RunConfig& config);

/// Expected volume of one sphere of the configured size distribution [m³].
double meanSphereVolume(const ParticlesConfig& particles);

/// h_min below this fraction of the bed's solid height (sphere volume / die area) is refused; up
/// to the solid height it is a warning.
constexpr double kMinSeparationOfSolidHeight = 0.8;

}  // namespace tabletsim
