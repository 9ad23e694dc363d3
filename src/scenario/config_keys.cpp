// scenario/config_keys.cpp — the key tables of every section, and docs/config.md made from them.
#include "scenario/config_keys.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace tabletsim {

namespace {

/// A number as the docs show it: 1e6, 0.00071.
std::string docNumber(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", v);
    std::string out = text;
    // 1e+06 → 1e6, 1e-05 → 1e-5
    const auto e = out.find('e');
    if (e != std::string::npos) {
        std::string mantissa = out.substr(0, e), exponent = out.substr(e + 1);
        const bool negative = exponent[0] == '-';
        exponent = exponent.substr(exponent[0] == '-' || exponent[0] == '+' ? 1 : 0);
        while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
        out = mantissa + "e" + (negative ? "-" : "") + exponent;
    }
    return out;
}

}  // namespace

bool Range::contains(double v) const {
    if (std::isnan(v) || (finite && !std::isfinite(v))) return false;
    const bool aboveLo = loOpen ? v > lo : v >= lo;
    const bool belowHi = hiOpen ? v < hi : v <= hi;
    return aboveLo && belowHi;
}

std::string Range::expected() const {
    const bool openTop = hi == std::numeric_limits<double>::infinity();
    if (openTop && lo == 0.0 && loOpen) return "a positive number";
    if (openTop) return std::string(loOpen ? "> " : "≥ ") + messageNumber(lo);
    return std::string("a value in ") + (loOpen ? "(" : "[") + messageNumber(lo) + ", " +
           messageNumber(hi) + (hiOpen ? ")" : "]");
}

std::string Range::text() const {
    if (lo == -std::numeric_limits<double>::infinity() &&
        hi == std::numeric_limits<double>::infinity())
        return "";
    if (hi == std::numeric_limits<double>::infinity())
        return std::string(loOpen ? "> " : "≥ ") + docNumber(lo);
    return std::string(loOpen ? "(" : "[") + docNumber(lo) + ", " + docNumber(hi) +
           (hiOpen ? ")" : "]");
}

std::string fullKey(const std::string& prefix, const char* name) {
    return prefix.empty() ? std::string(name) : prefix + "." + name;
}

std::string messageNumber(double v, int significant) {
    std::ostringstream os;
    os.precision(significant);
    os << v;
    return os.str();
}

namespace {

bool dieScenario(const RunConfig& c) {
    return c.scenario == Scenario::kDie;
}
bool compressing(const RunConfig& c) {
    return c.scenario == Scenario::kDie && c.compression.enabled;
}

const std::vector<Key<RunConfig>> kTopLevelKeys{
    {"name",
     "",
     kAnyValue,
     "run name; default output directory `runs/<name>/`",
     "it names the run directory",
     field<RunConfig, &RunConfig::name>,
     {},
     nullptr,
     false,
     "non-empty, no `/`"},
    {"seed", "", kAnyValue, "seeds particle sizes and placement", "",
     field<RunConfig, &RunConfig::seed>},
    {"threads", "", closedRange(0, 4096),
     "OpenMP threads; 0 = all cores, at most 4 × the cores of the machine that runs it. Results "
     "do not depend on it. A bed below 8000 pellets + "
     "listed pairs (the paper's 616-pellet tablet) steps its forces on one thread whatever the "
     "count, where a team would be slower (docs/performance.md)",
     "use 0 for all cores", field<RunConfig, &RunConfig::threads>},
    {"scenario",
     "",
     kAnyValue,
     "die fill (and compaction), or explicit particles",
     "",
     choiceField<RunConfig, Scenario, &RunConfig::scenario>,
     {"die", "free"}},
    {"unloading",
     "",
     kAnyValue,
     "unloading variant of Eq. 1 (docs/model.md §2)",
     "",
     choiceField<RunConfig, Unloading, &RunConfig::unloading>,
     {"paper", "plastic"}},
    {"gravity", "m/s²", kNonNegative, "magnitude, along −z",
     "gravity is the magnitude along −z in m/s²", field<RunConfig, &RunConfig::gravity>},
    {"skin", "m", kNonNegative, "Verlet-list skin; 0 = 0.2 × the largest radius",
     "use 0 for the automatic skin", field<RunConfig, &RunConfig::skin>},
};

const std::vector<Key<MaterialConfig>> kMaterialKeys{
    {"k",
     "N/m",
     kNonNegative,
     "linear stiffness of Eq. 1",
     "k is the linear stiffness of Eq. 1 in N/m (paper: 900)",
     field<MaterialConfig, &MaterialConfig::material, &Material::law, &ContactLaw::k>,
     {},
     nullptr,
     false,
     "k and A·a not both 0"},
    {"a", "1/m", kNonNegative, "exponential rate of Eq. 1",
     "a is the exponential rate of Eq. 1 in 1/m (paper: 60000)",
     field<MaterialConfig, &MaterialConfig::material, &Material::law, &ContactLaw::a>},
    {"A", "N", kNonNegative, "exponential magnitude of Eq. 1",
     "A is the exponential magnitude of Eq. 1 in N (paper: 0.00032)",
     field<MaterialConfig, &MaterialConfig::material, &Material::law, &ContactLaw::A>},
    {"B",
     "",
     closedRange(0.0, 1.0),
     "elasticity: fraction of the work returned; restitution √B",
     "B is the fraction of work returned (paper: 0.1)",
     field<MaterialConfig, &MaterialConfig::material, &Material::law, &ContactLaw::B>,
     {},
     nullptr,
     false,
     "> 0 for `plastic`"},
    {"friction", "", kNonNegative, "Coulomb coefficient μ",
     "friction is the Coulomb coefficient μ (paper: 0.3)",
     field<MaterialConfig, &MaterialConfig::material, &Material::friction>},
    {"density", "kg/m³", kPositive, "ρ (walls are infinitely heavy: theirs does not matter)",
     "density is in kg/m³ (paper: 1530)",
     field<MaterialConfig, &MaterialConfig::material, &Material::density>},
};

bool countMode(const RunConfig& c) {
    return dieScenario(c) && c.particles.fillMode == FillMode::kCount;
}
bool uniformSizes(const RunConfig& c) {
    return dieScenario(c) && c.particles.distribution == SizeDistribution::kUniform;
}
bool monodisperse(const RunConfig& c) {
    return dieScenario(c) && c.particles.distribution == SizeDistribution::kMonodisperse;
}

const std::vector<Key<ParticlesConfig>> kParticleKeys{
    {"count",
     "",
     closedRange(1, 1e8),
     "particles generated (fill mode `count`)",
     "the paper's tablet has 616 pellets",
     field<ParticlesConfig, &ParticlesConfig::count>,
     {},
     countMode},
    {"fill_mode",
     "",
     kAnyValue,
     "`volume`: overfill the die, scrape off above the die table",
     "",
     choiceField<ParticlesConfig, FillMode, &ParticlesConfig::fillMode>,
     {"count", "volume"}},
    {"size_distribution",
     "",
     kAnyValue,
     "how diameters are drawn",
     "",
     choiceField<ParticlesConfig, SizeDistribution, &ParticlesConfig::distribution>,
     {"uniform", "monodisperse", "file"}},
    {"diameter_min",
     "m",
     kPositive,
     "uniform: smallest diameter",
     "diameters are in metres (paper: 0.71e-3)",
     field<ParticlesConfig, &ParticlesConfig::diameterMin>,
     {},
     uniformSizes},
    {"diameter_max",
     "m",
     kPositive,
     "uniform: largest diameter",
     "diameters are in metres (paper: 1.00e-3)",
     field<ParticlesConfig, &ParticlesConfig::diameterMax>,
     {},
     uniformSizes,
     false,
     "≥ `diameter_min`"},
    {"diameter",
     "m",
     kPositive,
     "monodisperse diameter (the paper's mean)",
     "diameter in metres (paper mean: 0.855e-3)",
     field<ParticlesConfig, &ParticlesConfig::diameter>,
     {},
     monodisperse},
    {"diameter_file",
     "",
     kAnyValue,
     "`file`: CSV with one diameter [m] per row (a header row and `#` comments are skipped); "
     "relative to the config file. With as many rows as `count`, those diameters are used in "
     "order; otherwise `count` are drawn from them with replacement (seeded)",
     "",
     field<ParticlesConfig, &ParticlesConfig::diameterFile>,
     {},
     nullptr,
     true,
     "a readable file"},
};

const std::vector<Key<DieConfig>> kDieKeys{
    {"diameter",
     "m",
     kPositive,
     "die bore",
     "the paper's die is 9.0e-3 m",
     field<DieConfig, &DieConfig::diameter>,
     {},
     dieScenario,
     false,
     "> the largest particle"},
    {"depth",
     "m",
     kPositive,
     "lower punch below the die table during the fill",
     "the paper's cavity is 7.0e-3 m deep",
     field<DieConfig, &DieConfig::depth>,
     {},
     dieScenario},
};

const std::vector<Key<FillConfig>> kFillKeys{
    {"region_height",
     "m",
     kNonNegative,
     "height of the generation region above the lower punch; 0 = auto: sphere volume / (die "
     "area × `generation_fraction`), at least the die depth",
     "use 0 for the automatic height",
     field<FillConfig, &FillConfig::regionHeight>,
     {},
     dieScenario},
    {"generation_fraction",
     "",
     closedRange(0.01, 0.5),
     "solid fraction of the generation region (random placement jams above ~0.3)",
     "sphere volume over generation-region volume; random placement fails above ~0.35",
     field<FillConfig, &FillConfig::generationFraction>,
     {},
     dieScenario},
    {"ke_threshold",
     "J",
     kPositive,
     "settled when the translational kinetic energy per particle stays below this …",
     "kinetic energy per particle in J",
     field<FillConfig, &FillConfig::keThreshold>,
     {},
     dieScenario},
    {"settle_time",
     "s",
     kNonNegative,
     "… for this long",
     "seconds of simulated time",
     field<FillConfig, &FillConfig::settleTime>,
     {},
     dieScenario},
    {"max_time",
     "s",
     kPositive,
     "a fill that has not settled by then is an error",
     "seconds of simulated time",
     field<FillConfig, &FillConfig::maxTime>,
     {},
     dieScenario},
    {"overfill",
     "",
     closedRange(1.0, 5.0),
     "volume mode: generated sphere volume / (0.6 × die volume)",
     "volume mode generates this much more than the die holds",
     field<FillConfig, &FillConfig::overfill>,
     {},
     dieScenario},
};

const std::vector<Key<CompressionConfig>> kCompressionKeys{
    {"enabled", "", kAnyValue, "run the compaction after the fill", "",
     field<CompressionConfig, &CompressionConfig::enabled>},
    {"min_separation",
     "m",
     kPositive,
     "minimum punch separation (tablet thickness)",
     "the paper's tablets: 3.17e-3 to 3.50e-3 m",
     field<CompressionConfig, &CompressionConfig::minSeparation>,
     {},
     compressing,
     false,
     "< `die.depth`; ≥ 80 % of the bed's solid height"},
    {"half_period",
     "s",
     kPositive,
     "T_c, time from the start of the stroke to h_min",
     "T_c in seconds (paper: 0.5)",
     field<CompressionConfig, &CompressionConfig::halfPeriod>,
     {},
     compressing},
    {"start_gap",
     "m",
     kNonNegative,
     "a bed standing above the table: the punch starts this far above it",
     "metres above the bed",
     field<CompressionConfig, &CompressionConfig::startGap>,
     {},
     compressing},
    {"stop_after_release",
     "s",
     kNonNegative,
     "after h_min, end the cycle once the upper punch has touched nothing and the bed has been "
     "at rest (translational kinetic energy per particle below `fill.ke_threshold`) for this "
     "long; the rest of the up-stroke touches nothing; 0 = always run to 2·T_c",
     "seconds; 0 runs the full cycle",
     field<CompressionConfig, &CompressionConfig::stopAfterRelease>,
     {},
     compressing},
    {"unload", "", kAnyValue, "`false` ends the run at h_min (loading only; used by calibration)",
     "", field<CompressionConfig, &CompressionConfig::unload>},
};

bool ejecting(const RunConfig& c) {
    return dieScenario(c) && c.ejection.enabled;
}
bool testing(const RunConfig& c) {
    return dieScenario(c) && c.breakingTest.enabled;
}

const std::vector<Key<EjectionConfig>> kEjectionKeys{
    {"enabled",
     "",
     kAnyValue,
     "after the cycle, push the tablet out of the die and let it relax on the die table",
     "",
     field<EjectionConfig, &EjectionConfig::enabled>,
     {},
     nullptr,
     false,
     "needs the whole cycle: `compression.enabled` and `compression.unload`"},
    {"speed",
     "m/s",
     kPositive,
     "mean speed of the lower punch's stroke from its place to the die table",
     "metres per second (a rotary press ejects at ~0.05–0.2 m/s)",
     field<EjectionConfig, &EjectionConfig::speed>,
     {},
     ejecting},
    {"profile",
     "",
     kAnyValue,
     "`cosine`: a half cosine that starts and ends at rest (peak speed π/2 × `speed`); `linear`: "
     "constant speed, which starts with a jolt that shows in the ejection force",
     "",
     choiceField<EjectionConfig, StrokeProfile, &EjectionConfig::profile>,
     {"linear", "cosine"}},
    {"relaxation_max_time",
     "s",
     kPositive,
     "the ejected tablet is given this long to come to rest (the fill's criterion); a tablet "
     "that has not is measured and tested as it is, with a warning",
     "seconds of simulated time",
     field<EjectionConfig, &EjectionConfig::relaxationMaxTime>,
     {},
     ejecting},
};

const std::vector<Key<BreakingTestConfig>> kBreakingTestKeys{
    {"enabled",
     "",
     kAnyValue,
     "break the relaxed tablet between two flat platens (diametral compression)",
     "",
     field<BreakingTestConfig, &BreakingTestConfig::enabled>,
     {},
     nullptr,
     false,
     "needs `ejection.enabled` and `bonds.enabled`"},
    {"orientations",
     "",
     closedRange(1, 180),
     "tests per tablet, each from the relaxed tablet turned about its axis by k·180°/n",
     "a whole number of tests, e.g. 3",
     field<BreakingTestConfig, &BreakingTestConfig::orientations>,
     {},
     testing},
    {"platen_speed",
     "m/s",
     kPositive,
     "speed of the upper platen; refused where the inertial number exceeds 1e-3",
     "metres per second (quasi-static: the inertial number stays below 1e-3)",
     field<BreakingTestConfig, &BreakingTestConfig::platenSpeed>,
     {},
     testing},
    {"force_drop",
     "",
     {0.0, 1.0, true, true, true},
     "the tablet is broken once the platen force falls this fraction below its peak",
     "a fraction in (0, 1), e.g. 0.5",
     field<BreakingTestConfig, &BreakingTestConfig::forceDrop>,
     {},
     testing},
    {"max_strain",
     "",
     {0.0, 1.0, true, true, true},
     "a test that has not broken ends after the platen travelled this share of the diameter",
     "a fraction of the diameter in (0, 1), e.g. 0.08",
     field<BreakingTestConfig, &BreakingTestConfig::maxStrain>,
     {},
     testing},
    {"after_break_strain",
     "",
     {0.0, 1.0, false, true, true},
     "after the force has dropped, the platen travels on this share of the diameter (the force "
     "past the drop, the crack running on) before the test ends and the fragments are counted",
     "a fraction of the diameter in [0, 1), e.g. 0.02; 0 = end the test at the drop",
     field<BreakingTestConfig, &BreakingTestConfig::afterBreakStrain>,
     {},
     testing},
    {"gap",
     "m",
     kNonNegative,
     "the upper platen starts this far above the tablet",
     "metres",
     field<BreakingTestConfig, &BreakingTestConfig::gap>,
     {},
     testing},
    {"row_interval",
     "s",
     kPositive,
     "rows of `breaking.csv`",
     "seconds of simulated time",
     field<BreakingTestConfig, &BreakingTestConfig::rowInterval>,
     {},
     testing},
    {"frame_interval",
     "s",
     kNonNegative,
     "VTK frames during a test (its events `test_start`, `peak_force`, `broken`, `test_end` "
     "always)",
     "seconds of simulated time; 0 = the events only",
     field<BreakingTestConfig, &BreakingTestConfig::frameInterval>,
     {},
     testing},
    {"fragment_min_mass",
     "",
     {0.0, 1.0, true, false, true},
     "a piece of the bond graph counts as a fragment when it holds at least this share of the "
     "tablet's mass",
     "a fraction in (0, 1], e.g. 0.02",
     field<BreakingTestConfig, &BreakingTestConfig::fragmentMinMass>,
     {},
     testing},
};

const std::vector<Key<BondConfig>> kBondKeys{
    {"enabled", "", kAnyValue, "bonds form at all", "", field<BondConfig, &BondConfig::enabled>},
    {"min_force", "N", kNonNegative,
     "F_mb: a touching pair bonds when its loading force f(S − r) exceeds this; the default "
     "gives the paper's bond counts, higher values steepen the breaking force's rise with "
     "compaction until the tablet loses its rigidity (docs/model.md §13)",
     "F_mb in N: pairs pressed harder than this bond",
     field<BondConfig, &BondConfig::law, &BondParams::minForce>},
    {"coefficient", "N/m²", kNonNegative, "K_b: F_BMax = K_b·A_s (Eq. 5)",
     "K_b in N/m²: breaking force per contact area",
     field<BondConfig, &BondConfig::law, &BondParams::coefficient>},
    {"relaxation", "", closedRange(0.0, 1.0), "k_rel of Eq. 2", "k_rel of Eq. 2",
     field<BondConfig, &BondConfig::law, &BondParams::relaxation>},
    {"reform_limit", "", atLeast(1.0), "B_lim of Eq. 4 (the paper's value)",
     "B_lim of Eq. 4 (paper: 1.05)", field<BondConfig, &BondConfig::law, &BondParams::reformLimit>},
    {"damping_ratio", "", kNonNegative,
     "plastic unloading only: viscous bond damping as a fraction of critical",
     "a fraction of critical damping",
     field<BondConfig, &BondConfig::law, &BondParams::dampingRatio>},
    {"repulsion",
     "",
     kAnyValue,
     "plastic unloading only: a pressed bond pushes back along Eq. 1's loading curve "
     "(`elastic`) or along the plastic unloading line from its forming overlap (`plastic`, "
     "docs/model.md §4)",
     "",
     choiceField<BondConfig, BondRepulsion, &BondConfig::law, &BondParams::repulsion>,
     {"elastic", "plastic"}},
};

const std::vector<Key<TimeConfig>> kTimeKeys{
    {"max_step", "s", kNonNegative,
     "Δt_max; 0 = auto: the stiffness rule at first touch for the lightest pair",
     "use 0 for the automatic bound", field<TimeConfig, &TimeConfig::rule, &TimeStepRule::maxStep>},
    {"stiffness_factor", "", closedRange(0.0, 1.0),
     "C_c; 0 = auto: 0.10 (`plastic`), 0.02 (`paper`)",
     "use 0 for the variant's own (0.10 plastic, 0.02 paper)",
     field<TimeConfig, &TimeConfig::rule, &TimeStepRule::stiffnessFactor>},
    {"velocity_factor", "", kPositive, "C_v", "typical 0.01–0.05",
     field<TimeConfig, &TimeConfig::rule, &TimeStepRule::velocityFactor>},
    {"growth_limit", "", atLeast(1.0), "largest growth of Δt from one step to the next",
     "a step may grow by at most this factor",
     field<TimeConfig, &TimeConfig::rule, &TimeStepRule::growthLimit>},
    {"max_overlap_fraction", "", kPositive,
     "divergence guard: a pair overlapping by more than this fraction of the smaller radius "
     "stops the run (exit 4; docs/model.md §10)",
     "overlap / smaller radius that stops a run as diverged (the paper's 3.17 mm tablet "
     "reaches 0.6)",
     field<TimeConfig, &TimeConfig::maxOverlapFraction>},
    {"energy_jump", "", above(1.0),
     "divergence guard: kinetic-energy growth between two checks (100 steps) that stops the run",
     "the kinetic-energy growth within 100 steps that stops a run as diverged",
     field<TimeConfig, &TimeConfig::energyJump>},
};

const std::vector<Key<OutputConfig>> kOutputKeys{
    {"interval", "s", kNonNegative,
     "VTK frames every this much simulated time; 0 = only event frames", "use 0 for no frames",
     field<OutputConfig, &OutputConfig::interval>},
    {"series_interval", "s", kNonNegative,
     "rows of `series.csv` / `series.h5` during the compaction; 0 = every step",
     "in seconds of simulated time", field<OutputConfig, &OutputConfig::seriesInterval>},
    {"force_scale", "", kPositive, "simulated / press force (docs/model.md §7)",
     "simulated / press force (paper: 0.001)", field<OutputConfig, &OutputConfig::forceScale>},
    {"frames", "", kAnyValue, "write VTK frames at all", "",
     field<OutputConfig, &OutputConfig::frames>},
    {"fields", "", kAnyValue, "write OpenVDB fields and (r, h) maps (die runs; docs/outputs.md)",
     "", field<OutputConfig, &OutputConfig::fields>},
    {"field_interval", "s", kNonNegative,
     "field frames during the compaction at most this often, taken at particle-frame instants; "
     "0 = events only",
     "use 0 for fields at events only", field<OutputConfig, &OutputConfig::fieldInterval>},
    {"voxel_size", "m", kNonNegative,
     "field voxel size; 0 = a quarter of the mean particle diameter",
     "use 0 for a quarter mean diameter", field<OutputConfig, &OutputConfig::voxelSize>},
    {"kernel_width", "m", kNonNegative,
     "full width at half maximum of the Gaussian coarse-graining kernel (σ = FWHM/2.355); 0 = "
     "one mean diameter",
     "use 0 for one mean diameter", field<OutputConfig, &OutputConfig::kernelWidth>},
    {"checkpoint_interval", "s (wall)", kNonNegative,
     "`checkpoint.h5` during the compaction every this much wall time; 0 = at phase ends only "
     "(docs/cli.md)",
     "seconds of wall time; 0 writes checkpoints at phase ends only",
     field<OutputConfig, &OutputConfig::checkpointInterval>},
};

const std::vector<Key<SeriesConfig>> kSeriesKeys{
    {"seeds", "", kNonNegative, "one packing per seed, e.g. `[1, 2, 3, 4]`; each is filled once",
     "e.g. [1, 2, 3, 4]", field<SeriesConfig, &SeriesConfig::seeds>},
    {"thicknesses", "m", kPositive,
     "h_min of each tablet, e.g. `[3.50e-3, 3.39e-3, 3.25e-3, 3.17e-3]`",
     "in metres, e.g. [3.50e-3, 3.17e-3]", field<SeriesConfig, &SeriesConfig::thicknesses>},
    {"paper_table",
     "",
     kAnyValue,
     "optional CSV like `examples/paper/table3_simulated.csv`, shown beside the results",
     "",
     field<SeriesConfig, &SeriesConfig::paperTable>,
     {},
     nullptr,
     true},
    {"measured_table",
     "",
     kAnyValue,
     "optional CSV like `examples/paper/table1_measured.csv`",
     "",
     field<SeriesConfig, &SeriesConfig::measuredTable>,
     {},
     nullptr,
     true},
};

bool freeScenario(const RunConfig& c) {
    return c.scenario == Scenario::kFree;
}

const std::vector<Key<FreeConfig>> kFreeKeys{
    {"duration",
     "s",
     kPositive,
     "simulated time",
     "simulated time in seconds",
     field<FreeConfig, &FreeConfig::duration>,
     {},
     freeScenario},
    {"trajectory_interval",
     "s",
     kNonNegative,
     "rows of `trajectories.csv`; 0 = every step",
     "0 writes every step",
     field<FreeConfig, &FreeConfig::trajectoryInterval>,
     {},
     freeScenario},
    {"max_output_mb",
     "MB",
     kPositive,
     "the most `trajectories.csv` and the frames may take (estimated before the run); a run "
     "that would write more is refused",
     "raise free.max_output_mb or free.trajectory_interval",
     field<FreeConfig, &FreeConfig::maxOutputMegabytes>,
     {},
     freeScenario},
};

const std::vector<Key<FreeParticle>> kFreeParticleKeys{
    {"position", "m", kAnyValue, "centre", "", field<FreeParticle, &FreeParticle::position>},
    {"velocity", "m/s", kAnyValue, "initial velocity", "",
     field<FreeParticle, &FreeParticle::velocity>},
    {"angular_velocity", "rad/s", kAnyValue, "initial angular velocity", "",
     field<FreeParticle, &FreeParticle::angularVelocity>},
    {"radius", "m", kPositive, "radius", "radius in metres",
     field<FreeParticle, &FreeParticle::radius>},
    {"material", "", kAnyValue, "a `[materials.NAME]`", "",
     field<FreeParticle, &FreeParticle::material>},
};

const std::vector<Key<FreePlane>> kFreePlaneKeys{
    {"point", "m", kAnyValue, "a point on the plane", "", field<FreePlane, &FreePlane::point>},
    {"normal", "", kAnyValue, "towards the particles; normalized (not zero)", "",
     field<FreePlane, &FreePlane::normal>},
    {"material", "", kAnyValue, "a `[materials.NAME]`", "", field<FreePlane, &FreePlane::material>},
};

}  // namespace

const Section<RunConfig>& topLevelSection() {
    static const Section<RunConfig> s{
        "",
        "Top level",
        "",
        +[](RunConfig& c) -> RunConfig& { return c; },
        kTopLevelKeys,
        {"materials", "particles", "die", "fill", "compression", "ejection", "breaking_test",
         "bonds", "time", "output", "free", "series"}};
    return s;
}

const Section<MaterialConfig>& materialSection() {
    static const Section<MaterialConfig> s{
        "materials", "`[materials.NAME]`",
        "`pellet` is the particles' material, `wall` the die's and punches'. Other names may be "
        "defined for the free scenario. A new material starts from the pellet's values. **Wall "
        "constants default to the pellet's**, key by key, where `[materials.wall]` does not give "
        "them (the wall's density, which does not matter, is its own). Two different materials in "
        "contact use the arithmetic mean of their k, a, A, B and μ.",
        nullptr, kMaterialKeys};
    return s;
}

const Section<ParticlesConfig>& particlesSection() {
    static const Section<ParticlesConfig> s{
        "particles", "`[particles]` (die scenario)", "",
        +[](RunConfig& c) -> ParticlesConfig& { return c.particles; }, kParticleKeys};
    return s;
}

const Section<DieConfig>& dieSection() {
    static const Section<DieConfig> s{"die", "`[die]`", "",
                                      +[](RunConfig& c) -> DieConfig& { return c.die; }, kDieKeys};
    return s;
}

const Section<FillConfig>& fillSection() {
    static const Section<FillConfig> s{
        "fill", "`[fill]`", "", +[](RunConfig& c) -> FillConfig& { return c.fill; }, kFillKeys};
    return s;
}

const Section<CompressionConfig>& compressionSection() {
    static const Section<CompressionConfig> s{
        "compression", "`[compression]`", "",
        +[](RunConfig& c) -> CompressionConfig& { return c.compression; }, kCompressionKeys};
    return s;
}

const Section<EjectionConfig>& ejectionSection() {
    static const Section<EjectionConfig> s{
        "ejection", "`[ejection]` (after the cycle)",
        "docs/model.md §12. Off by default. The lower punch pushes the tablet to the die table "
        "(where the die's bore ends), the upper punch withdrawn; the tablet then relaxes there, "
        "free of the die, until at rest.",
        +[](RunConfig& c) -> EjectionConfig& { return c.ejection; }, kEjectionKeys};
    return s;
}

const Section<BreakingTestConfig>& breakingTestSection() {
    static const Section<BreakingTestConfig> s{
        "breaking_test", "`[breaking_test]` (after the ejection)",
        "docs/model.md §13. Off by default. The relaxed tablet is laid on its side between two "
        "flat platens and broken; σ_t = 2F/(πDt).",
        +[](RunConfig& c) -> BreakingTestConfig& { return c.breakingTest; }, kBreakingTestKeys};
    return s;
}

const Section<BondConfig>& bondsSection() {
    static const Section<BondConfig> s{
        "bonds", "`[bonds]`",
        "docs/model.md §4. Bonds form from the start of the compression stroke (not during the "
        "fill).",
        +[](RunConfig& c) -> BondConfig& { return c.bonds; }, kBondKeys};
    return s;
}

const Section<TimeConfig>& timeSection() {
    static const Section<TimeConfig> s{
        "time", "`[time]`",
        "Δt = min(Δt_max, C_c · min over contacts √(m_eff/k_eff), C_v · R_min / v_max); a step "
        "grows by at most `growth_limit` and shrinks at once (docs/model.md §6).",
        +[](RunConfig& c) -> TimeConfig& { return c.time; }, kTimeKeys};
    return s;
}

const Section<OutputConfig>& outputSection() {
    static const Section<OutputConfig> s{"output", "`[output]`", "",
                                         +[](RunConfig& c) -> OutputConfig& { return c.output; },
                                         kOutputKeys};
    return s;
}

const Section<SeriesConfig>& seriesSection() {
    static const Section<SeriesConfig> s{"series", "`[series]` (`tabletsim series`)", "",
                                         +[](RunConfig& c) -> SeriesConfig& { return c.series; },
                                         kSeriesKeys};
    return s;
}

const Section<FreeConfig>& freeSection() {
    static const Section<FreeConfig> s{
        "free",    "`[free]` (scenario = \"free\")",
        "",        +[](RunConfig& c) -> FreeConfig& { return c.free; },
        kFreeKeys, {"particle", "plane"}};
    return s;
}

const Section<FreeParticle>& freeParticleSection() {
    static const Section<FreeParticle> s{"free.particle", "`[[free.particle]]`",
                                         "One table per particle, ids in file order.", nullptr,
                                         kFreeParticleKeys};
    return s;
}

const Section<FreePlane>& freePlaneSection() {
    static const Section<FreePlane> s{"free.plane", "`[[free.plane]]`", "One table per plane.",
                                      nullptr, kFreePlaneKeys};
    return s;
}

namespace {

template <class S>
std::string docDefault(const Key<S>& key, S& defaults) {
    struct Show {
        S& s;
        const Key<S>& key;
        std::string operator()(double& (*f)(S&)) const { return docNumber(f(s)); }
        std::string operator()(int& (*f)(S&)) const { return std::to_string(f(s)); }
        std::string operator()(std::uint64_t& (*f)(S&)) const { return std::to_string(f(s)); }
        std::string operator()(bool& (*f)(S&)) const { return f(s) ? "true" : "false"; }
        std::string operator()(std::string& (*f)(S&)) const {
            return f(s).empty() ? "" : "\"" + f(s) + "\"";
        }
        std::string operator()(std::array<double, 3>& (*f)(S&)) const {
            const auto& v = f(s);
            return "[" + docNumber(v[0]) + ", " + docNumber(v[1]) + ", " + docNumber(v[2]) + "]";
        }
        std::string operator()(std::vector<double>& (*)(S&)) const { return ""; }
        std::string operator()(std::vector<std::uint64_t>& (*)(S&)) const { return ""; }
        std::string operator()(const ChoiceField<S>& f) const {
            return "\"" + std::string(key.options[f.get(s)]) + "\"";
        }
    };
    const std::string shown = std::visit(Show{defaults, key}, key.value);
    return shown.empty() ? "–" : "`" + shown + "`";
}

template <class S>
std::string docRange(const Key<S>& key) {
    std::string range;
    if (const auto* choice = std::get_if<ChoiceField<S>>(&key.value)) {
        for (const char* option : key.options)
            range += (range.empty() ? "" : ", ") + std::string("`\"") + option + "\"`";
        return range;
    }
    if (std::holds_alternative<bool& (*)(S&)>(key.value)) return "bool";
    range = key.range.text();
    if (std::holds_alternative<std::uint64_t& (*)(S&)>(key.value) ||
        std::holds_alternative<std::vector<std::uint64_t>& (*)(S&)>(key.value))
        range = "integer ≥ 0";
    if (key.condition) range += (range.empty() ? "" : "; ") + std::string(key.condition);
    return range.empty() ? "–" : range;
}

/// The section's heading, text and table of keys with the defaults of `defaults` (materials: and
/// the wall's, where they differ from the pellet's).
template <class S>
void documentSection(std::ostream& o, const Section<S>& section, S& defaults, S* wall = nullptr) {
    o << "\n## " << section.heading << "\n\n";
    if (*section.intro) o << section.intro << "\n\n";
    o << "| key | default | unit | range | meaning |\n|---|---|---|---|---|\n";
    for (const Key<S>& key : section.keys) {
        std::string shown = docDefault(key, defaults);
        if (wall && docDefault(key, *wall) != shown)
            shown += " (pellet), " + docDefault(key, *wall) + " (wall)";
        o << "| `" << key.name << "` | " << shown << " | " << (*key.unit ? key.unit : "–") << " | "
          << docRange(key) << " | " << key.meaning << " |\n";
    }
}

}  // namespace

std::string configReference() {
    std::ostringstream o;
    o << "# Configuration reference\n\n"
         "A run is described by one TOML file. Every key is optional; the defaults are the "
         "paper's tablet. Units are SI: metres, kilograms, seconds, newtons. Unknown keys are "
         "rejected (they are almost always typos), as are values out of range; `tabletsim check "
         "FILE` lists every problem at once, each with the key, the value, what was expected and "
         "a fix, and exits with code 2.\n\n"
         "`config.resolved.toml` in each run directory holds every value a run used, automatic "
         "ones resolved; running it again repeats the run.\n\n"
         "This page is made by `tabletsim config-reference` from the key tables in "
         "`src/scenario/config_keys.cpp`, where every key, its unit, range and meaning are "
         "written once (its default is its member's initializer in `src/scenario/run_config.h` "
         "or in the model's structs); a test fails where the two differ.\n";
    RunConfig defaults;
    forEachSection([&](const auto& section) {
        auto& target = section.of(defaults);
        documentSection(o, section, target);
        if (*section.name == '\0') {  // (the materials after the top level)
            documentSection(o, materialSection(), defaults.materials[0], &defaults.materials[1]);
        }
    });
    FreeParticle particle;
    documentSection(o, freeParticleSection(), particle);
    FreePlane plane;
    documentSection(o, freePlaneSection(), plane);
    return o.str();
}

bool sectionApplies(const std::string& section, Scenario s) {
    if (section == "free") return s == Scenario::kFree;
    for (const char* die :
         {"particles", "die", "fill", "compression", "ejection", "breaking_test", "series"})
        if (section == die) return s == Scenario::kDie;
    return true;
}

}  // namespace tabletsim
