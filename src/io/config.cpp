// io/config.cpp — TOML → RunConfig: unknown keys and bad values rejected with key, value and a fix.
#include "io/config.h"

#include <toml++/toml.h>

#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "core/errors.h"

namespace tabletsim {

namespace {

/// Reads one TOML table, remembering which keys were used so unknown ones (typos) are reported.
/// A short text of a TOML value for messages.
std::string describe(const toml::node& n) {
    std::ostringstream os;
    n.visit([&](auto&& v) {
        if constexpr (toml::is_string<decltype(v)>)
            os << '"' << v.get() << '"';
        else if constexpr (toml::is_number<decltype(v)> || toml::is_boolean<decltype(v)>)
            os << v.get();
        else if constexpr (toml::is_array<decltype(v)>)
            os << "an array";
        else if constexpr (toml::is_table<decltype(v)>)
            os << "a table";
        else
            os << "a date/time";
    });
    return os.str();
}

class TableReader {
  public:
    TableReader(const toml::table* table, std::string prefix, std::vector<ConfigProblem>& problems)
        : mTable(table), mPrefix(std::move(prefix)), mProblems(problems) {}

    bool has(const std::string& key) const { return mTable && mTable->contains(key); }

    void number(const std::string& key, double& out) {
        const toml::node* n = node(key);
        if (!n) return;
        if (auto v = n->value<double>())
            out = *v;
        else
            wrongType(key, *n, "a number");
    }
    void integer(const std::string& key, int& out) {
        const toml::node* n = node(key);
        if (!n) return;
        if (n->is_integer())
            out = static_cast<int>(*n->value<std::int64_t>());
        else
            wrongType(key, *n, "an integer");
    }
    void unsignedInteger(const std::string& key, std::uint64_t& out) {
        const toml::node* n = node(key);
        if (!n) return;
        if (n->is_integer() && *n->value<std::int64_t>() >= 0)
            out = static_cast<std::uint64_t>(*n->value<std::int64_t>());
        else
            wrongType(key, *n, "a non-negative integer");
    }
    void boolean(const std::string& key, bool& out) {
        const toml::node* n = node(key);
        if (!n) return;
        if (auto v = n->value<bool>())
            out = *v;
        else
            wrongType(key, *n, "true or false");
    }
    void string(const std::string& key, std::string& out) {
        const toml::node* n = node(key);
        if (!n) return;
        if (auto v = n->value<std::string>())
            out = *v;
        else
            wrongType(key, *n, "a string");
    }
    void vector3(const std::string& key, std::array<double, 3>& out) {
        const toml::node* n = node(key);
        if (!n) return;
        const toml::array* arr = n->as_array();
        if (!arr || arr->size() != 3) return wrongType(key, *n, "an array of 3 numbers");
        for (size_t i = 0; i < 3; ++i) {
            auto v = (*arr)[i].value<double>();
            if (!v) return wrongType(key, *n, "an array of 3 numbers");
            out[i] = *v;
        }
    }
    template <class Enum>
    void choice(const std::string& key, Enum& out, const std::map<std::string, Enum>& options) {
        std::string text;
        const toml::node* n = node(key);
        if (!n) return;
        if (auto v = n->value<std::string>())
            text = *v;
        else
            return wrongType(key, *n, "a string");
        auto it = options.find(text);
        if (it != options.end()) {
            out = it->second;
            return;
        }
        std::string allowed;
        for (const auto& [name, value] : options)
            allowed += (allowed.empty() ? "\"" : ", \"") + name + "\"";
        mProblems.push_back({full(key), where(key) + full(key) + " = \"" + text +
                                            "\": expected one of " + allowed});
    }
    const toml::table* table(const std::string& key) {
        const toml::node* n = node(key);
        if (!n) return nullptr;
        if (const toml::table* t = n->as_table()) return t;
        wrongType(key, *n, "a table");
        return nullptr;
    }
    const toml::array* array(const std::string& key) {
        const toml::node* n = node(key);
        if (!n) return nullptr;
        if (const toml::array* a = n->as_array()) return a;
        wrongType(key, *n, "an array of tables");
        return nullptr;
    }
    /// Reports keys never read: almost always typos.
    void reportUnknown(const std::string& hint) {
        if (!mTable) return;
        for (const auto& [k, v] : *mTable) {
            const std::string key(k.str());
            if (mUsed.count(key)) continue;
            mProblems.push_back({full(key), where(key) + "unknown key " + full(key) + "; " + hint});
        }
    }
    std::string full(const std::string& key) const {
        return mPrefix.empty() ? key : mPrefix + "." + key;
    }

  private:
    const toml::node* node(const std::string& key) {
        mUsed.insert(key);
        if (!mTable) return nullptr;
        return mTable->get(key);
    }
    std::string where(const std::string& key) const {
        if (!mTable) return "";
        const toml::node* n = mTable->get(key);
        if (!n || !n->source().begin) return "";
        std::ostringstream os;
        os << "line " << n->source().begin.line << ": ";
        return os.str();
    }
    void wrongType(const std::string& key, const toml::node& n, const std::string& expected) {
        mProblems.push_back(
            {full(key), where(key) + full(key) + " = " + describe(n) + ": expected " + expected});
    }
    const toml::table* mTable;
    std::string mPrefix;
    std::vector<ConfigProblem>& mProblems;
    std::set<std::string> mUsed;
};

void readMaterial(TableReader& r, MaterialConfig& m) {
    r.number("k", m.k);
    r.number("a", m.a);
    r.number("A", m.A);
    r.number("B", m.B);
    r.number("friction", m.friction);
    r.number("density", m.density);
    r.reportUnknown("material keys are k, a, A, B, friction, density (docs/config.md)");
}

std::vector<double> readDiameterFile(const std::string& path,
                                     std::vector<ConfigProblem>& problems) {
    std::vector<double> out;
    std::ifstream in(path);
    if (!in) {
        problems.push_back(
            {"particles.diameter_file", "particles.diameter_file = \"" + path +
                                            "\": cannot open the file; check the path (relative "
                                            "paths are relative to the config file)"});
        return out;
    }
    std::string line;
    int lineNo = 0;
    while (std::getline(in, line)) {
        ++lineNo;
        const auto first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        std::string cell = line.substr(first, line.find_first_of(",;\t ", first) - first);
        try {
            size_t used = 0;
            const double d = std::stod(cell, &used);
            out.push_back(d);
        } catch (const std::exception&) {
            if (out.empty() && lineNo == 1) continue;  // a header row
            problems.push_back({"particles.diameter_file",
                                "particles.diameter_file = \"" + path + "\" line " +
                                    std::to_string(lineNo) + ": \"" + cell +
                                    "\" is not a number; one diameter in metres per row"});
            break;
        }
    }
    return out;
}

std::string directoryOf(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

}  // namespace

RunConfig parseConfig(const std::string& text, const std::string& sourceName) {
    toml::table root;
    try {
        root = toml::parse(text, sourceName);
    } catch (const toml::parse_error& e) {
        std::ostringstream os;
        os << sourceName << ": line " << e.source().begin.line << ", column "
           << e.source().begin.column << ": " << e.description() << "; fix the TOML syntax there";
        throw ConfigError(os.str());
    }
    RunConfig c;
    c.sourcePath = sourceName;
    std::vector<ConfigProblem> problems;
    TableReader top(&root, "", problems);
    top.string("name", c.name);
    top.unsignedInteger("seed", c.seed);
    top.integer("threads", c.threads);
    top.choice("scenario", c.scenario,
               std::map<std::string, Scenario>{{"die", Scenario::kDie}, {"free", Scenario::kFree}});
    top.choice("unloading", c.unloading,
               std::map<std::string, Unloading>{{"paper", Unloading::kPaper},
                                                {"plastic", Unloading::kPlastic}});
    top.number("gravity", c.gravity);
    top.number("skin", c.skin);

    if (const toml::table* mats = top.table("materials")) {
        for (const auto& [k, v] : *mats) {
            const std::string name(k.str());
            MaterialConfig* target = nullptr;
            for (auto& m : c.materials)
                if (m.name == name) target = &m;
            if (!target) {
                // A new material starts from the pellet's values.
                MaterialConfig m = c.materials.front();
                m.name = name;
                c.materials.push_back(m);
                target = &c.materials.back();
            }
            TableReader r(v.as_table(), "materials." + name, problems);
            if (!v.is_table()) {
                problems.push_back(
                    {"materials." + name,
                     "materials." + name + ": expected a table of k, a, A, B, friction, density"});
                continue;
            }
            readMaterial(r, *target);
        }
    }
    // The wall material defaults to the pellet's constants, key by key, where not given [choice].
    if (const toml::table* mats = root["materials"].as_table()) {
        const toml::table* wall = (*mats)["wall"].as_table();
        const toml::table* pellet = (*mats)["pellet"].as_table();
        MaterialConfig* w = nullptr;
        const MaterialConfig* p = nullptr;
        for (auto& m : c.materials) {
            if (m.name == "wall") w = &m;
            if (m.name == "pellet") p = &m;
        }
        if (w && p && pellet) {
            for (const char* key : {"k", "a", "A", "B", "friction"}) {
                if (wall && wall->contains(key)) continue;
                if (!pellet->contains(key)) continue;
                const std::string k(key);
                if (k == "k") w->k = p->k;
                if (k == "a") w->a = p->a;
                if (k == "A") w->A = p->A;
                if (k == "B") w->B = p->B;
                if (k == "friction") w->friction = p->friction;
            }
        }
    }

    {
        TableReader r(top.table("particles"), "particles", problems);
        r.integer("count", c.particles.count);
        r.choice("fill_mode", c.particles.fillMode,
                 std::map<std::string, FillMode>{{"count", FillMode::kCount},
                                                 {"volume", FillMode::kVolume}});
        r.choice("size_distribution", c.particles.distribution,
                 std::map<std::string, SizeDistribution>{
                     {"uniform", SizeDistribution::kUniform},
                     {"monodisperse", SizeDistribution::kMonodisperse},
                     {"file", SizeDistribution::kFile}});
        r.number("diameter_min", c.particles.diameterMin);
        r.number("diameter_max", c.particles.diameterMax);
        r.number("diameter", c.particles.diameter);
        r.string("diameter_file", c.particles.diameterFile);
        r.reportUnknown(
            "[particles] keys are count, fill_mode, size_distribution, diameter_min, diameter_max, "
            "diameter, diameter_file");
        if (c.particles.distribution == SizeDistribution::kFile) {
            std::string path = c.particles.diameterFile;
            if (!path.empty() && path[0] != '/') path = directoryOf(sourceName) + path;
            if (c.particles.diameterFile.empty())
                problems.push_back(
                    {"particles.diameter_file",
                     "particles.size_distribution = \"file\" needs particles.diameter_file, a CSV "
                     "with one diameter in metres per row"});
            else
                c.particles.diameterList = readDiameterFile(path, problems);
        }
    }
    {
        TableReader r(top.table("die"), "die", problems);
        r.number("diameter", c.die.diameter);
        r.number("depth", c.die.depth);
        r.reportUnknown("[die] keys are diameter, depth");
    }
    {
        TableReader r(top.table("fill"), "fill", problems);
        r.number("region_height", c.fill.regionHeight);
        r.number("generation_fraction", c.fill.generationFraction);
        r.number("ke_threshold", c.fill.keThreshold);
        r.number("settle_time", c.fill.settleTime);
        r.number("max_time", c.fill.maxTime);
        r.number("overfill", c.fill.overfill);
        r.reportUnknown(
            "[fill] keys are region_height, generation_fraction, ke_threshold, settle_time, "
            "max_time, overfill");
    }
    {
        TableReader r(top.table("compression"), "compression", problems);
        r.boolean("enabled", c.compression.enabled);
        r.number("min_separation", c.compression.minSeparation);
        r.number("half_period", c.compression.halfPeriod);
        r.number("start_gap", c.compression.startGap);
        r.number("stop_after_release", c.compression.stopAfterRelease);
        r.boolean("unload", c.compression.unload);
        r.reportUnknown(
            "[compression] keys are enabled, min_separation, half_period, start_gap, "
            "stop_after_release, unload");
    }
    {
        TableReader r(top.table("bonds"), "bonds", problems);
        r.boolean("enabled", c.bonds.enabled);
        r.number("min_force", c.bonds.minForce);
        r.number("coefficient", c.bonds.coefficient);
        r.number("relaxation", c.bonds.relaxation);
        r.number("reform_limit", c.bonds.reformLimit);
        r.number("damping_ratio", c.bonds.dampingRatio);
        r.reportUnknown(
            "[bonds] keys are enabled, min_force, coefficient, relaxation, reform_limit, "
            "damping_ratio");
    }
    {
        TableReader r(top.table("time"), "time", problems);
        r.number("max_step", c.time.maxStep);
        r.number("stiffness_factor", c.time.stiffnessFactor);
        r.number("velocity_factor", c.time.velocityFactor);
        r.number("growth_limit", c.time.growthLimit);
        r.number("max_overlap_fraction", c.time.maxOverlapFraction);
        r.number("energy_jump", c.time.energyJump);
        r.reportUnknown(
            "[time] keys are max_step, stiffness_factor, velocity_factor, growth_limit, "
            "max_overlap_fraction, energy_jump");
    }
    {
        TableReader r(top.table("output"), "output", problems);
        r.number("interval", c.output.interval);
        r.number("series_interval", c.output.seriesInterval);
        r.number("force_scale", c.output.forceScale);
        r.boolean("frames", c.output.frames);
        r.boolean("fields", c.output.fields);
        r.number("field_interval", c.output.fieldInterval);
        r.number("voxel_size", c.output.voxelSize);
        r.number("kernel_width", c.output.kernelWidth);
        r.number("checkpoint_interval", c.output.checkpointInterval);
        r.reportUnknown(
            "[output] keys are interval, series_interval, force_scale, frames, fields, "
            "field_interval, voxel_size, kernel_width, checkpoint_interval");
    }
    if (const toml::table* seriesTable = top.table("series")) {
        TableReader r(seriesTable, "series", problems);
        if (const toml::array* seeds = r.array("seeds"))
            for (const toml::node& n : *seeds) {
                if (n.is_integer() && *n.value<std::int64_t>() >= 0)
                    c.series.seeds.push_back(static_cast<std::uint64_t>(*n.value<std::int64_t>()));
                else
                    problems.push_back(
                        {"series.seeds",
                         "series.seeds: expected non-negative integers, e.g. [1, 2, 3, 4]"});
            }
        if (const toml::array* hs = r.array("thicknesses"))
            for (const toml::node& n : *hs) {
                auto v = n.value<double>();
                if (v && *v > 0.0)
                    c.series.thicknesses.push_back(*v);
                else
                    problems.push_back({"series.thicknesses",
                                        "series.thicknesses: expected positive numbers in metres, "
                                        "e.g. [3.50e-3, 3.17e-3]"});
            }
        r.string("paper_table", c.series.paperTable);
        r.string("measured_table", c.series.measuredTable);
        for (std::string* path : {&c.series.paperTable, &c.series.measuredTable})
            if (!path->empty() && (*path)[0] != '/') *path = directoryOf(sourceName) + *path;
        r.reportUnknown("[series] keys are seeds, thicknesses, paper_table, measured_table");
    }
    if (const toml::table* freeTable = top.table("free")) {
        TableReader r(freeTable, "free", problems);
        r.number("duration", c.free.duration);
        r.number("trajectory_interval", c.free.trajectoryInterval);
        if (const toml::array* ps = r.array("particle")) {
            for (size_t i = 0; i < ps->size(); ++i) {
                FreeParticle fp;
                TableReader pr((*ps)[i].as_table(), "free.particle[" + std::to_string(i) + "]",
                               problems);
                pr.vector3("position", fp.position);
                pr.vector3("velocity", fp.velocity);
                pr.vector3("angular_velocity", fp.angularVelocity);
                pr.number("radius", fp.radius);
                pr.string("material", fp.material);
                pr.reportUnknown(
                    "particle keys are position, velocity, angular_velocity, radius, material");
                c.free.particles.push_back(fp);
            }
        }
        if (const toml::array* planes = r.array("plane")) {
            for (size_t i = 0; i < planes->size(); ++i) {
                FreePlane pl;
                TableReader pr((*planes)[i].as_table(), "free.plane[" + std::to_string(i) + "]",
                               problems);
                pr.vector3("point", pl.point);
                pr.vector3("normal", pl.normal);
                pr.string("material", pl.material);
                pr.reportUnknown("plane keys are point, normal, material");
                c.free.planes.push_back(pl);
            }
        }
        r.reportUnknown("[free] keys are duration, trajectory_interval, particle, plane");
    }
    top.reportUnknown(
        "top-level keys are name, seed, threads, scenario, unloading, gravity, skin and the tables "
        "materials, particles, die, fill, compression, bonds, time, output, free, series "
        "(docs/config.md)");

    for (const ConfigProblem& p : validate(c)) problems.push_back(p);
    if (!problems.empty()) throw ConfigProblems(sourceName, problems);
    return c;
}

RunConfig loadConfig(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw ConfigError(path + ": cannot open the config file; check the path");
    std::stringstream buffer;
    buffer << in.rdbuf();
    return parseConfig(buffer.str(), path);
}

ConfigProblems::ConfigProblems(const std::string& source, std::vector<ConfigProblem> problems)
    : ConfigError([&] {
          std::string msg = source + ": " + std::to_string(problems.size()) +
                            (problems.size() == 1 ? " problem" : " problems");
          for (const auto& p : problems) msg += "\n  " + p.message;
          return msg;
      }()),
      mProblems(std::move(problems)) {}

namespace {
std::string q(const std::string& s) {
    return "\"" + s + "\"";
}
std::string d(double v) {
    std::ostringstream os;
    os << std::setprecision(17) << v;
    std::string s = os.str();
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}
std::string v3(const std::array<double, 3>& a) {
    return "[" + d(a[0]) + ", " + d(a[1]) + ", " + d(a[2]) + "]";
}
}  // namespace

std::string resolvedConfigToml(const RunConfig& c, const ResolvedValues& r) {
    std::ostringstream o;
    o << "# Every value this run used (defaults resolved). Re-running this file repeats the run.\n";
    o << "name = " << q(c.name) << "\nseed = " << c.seed << "\nthreads = " << c.threads << "\n";
    o << "scenario = " << q(c.scenario == Scenario::kDie ? "die" : "free") << "\n";
    o << "unloading = " << q(c.unloading == Unloading::kPaper ? "paper" : "plastic") << "\n";
    o << "gravity = " << d(c.gravity) << "\nskin = " << d(r.skin) << "\n";
    for (const MaterialConfig& m : c.materials) {
        o << "\n[materials." << m.name << "]\nk = " << d(m.k) << "\na = " << d(m.a)
          << "\nA = " << d(m.A) << "\nB = " << d(m.B) << "\nfriction = " << d(m.friction)
          << "\ndensity = " << d(m.density) << "\n";
    }
    const char* dist[] = {"uniform", "monodisperse", "file"};
    o << "\n[particles]\ncount = " << c.particles.count
      << "\nfill_mode = " << q(c.particles.fillMode == FillMode::kCount ? "count" : "volume")
      << "\nsize_distribution = " << q(dist[static_cast<int>(c.particles.distribution)])
      << "\ndiameter_min = " << d(c.particles.diameterMin)
      << "\ndiameter_max = " << d(c.particles.diameterMax)
      << "\ndiameter = " << d(c.particles.diameter) << "\n";
    if (!c.particles.diameterFile.empty())
        o << "diameter_file = " << q(c.particles.diameterFile) << "\n";
    o << "\n[die]\ndiameter = " << d(c.die.diameter) << "\ndepth = " << d(c.die.depth) << "\n";
    o << "\n[fill]\nregion_height = " << d(c.fill.regionHeight)
      << "\ngeneration_fraction = " << d(c.fill.generationFraction)
      << "\nke_threshold = " << d(c.fill.keThreshold) << "\nsettle_time = " << d(c.fill.settleTime)
      << "\nmax_time = " << d(c.fill.maxTime) << "\noverfill = " << d(c.fill.overfill) << "\n";
    o << "\n[compression]\nenabled = " << (c.compression.enabled ? "true" : "false")
      << "\nmin_separation = " << d(c.compression.minSeparation)
      << "\nhalf_period = " << d(c.compression.halfPeriod)
      << "\nstart_gap = " << d(c.compression.startGap)
      << "\nstop_after_release = " << d(c.compression.stopAfterRelease)
      << "\nunload = " << (c.compression.unload ? "true" : "false") << "\n";
    o << "\n[bonds]\nenabled = " << (c.bonds.enabled ? "true" : "false")
      << "\nmin_force = " << d(c.bonds.minForce) << "\ncoefficient = " << d(c.bonds.coefficient)
      << "\nrelaxation = " << d(c.bonds.relaxation) << "\nreform_limit = " << d(c.bonds.reformLimit)
      << "\ndamping_ratio = " << d(c.bonds.dampingRatio) << "\n";
    o << "\n[time]\nmax_step = " << d(r.maxStep) << "\nstiffness_factor = " << d(r.stiffnessFactor)
      << "\nvelocity_factor = " << d(c.time.velocityFactor)
      << "\ngrowth_limit = " << d(c.time.growthLimit)
      << "\nmax_overlap_fraction = " << d(c.time.maxOverlapFraction)
      << "\nenergy_jump = " << d(c.time.energyJump) << "\n";
    o << "\n[output]\ninterval = " << d(c.output.interval)
      << "\nseries_interval = " << d(c.output.seriesInterval)
      << "\nforce_scale = " << d(c.output.forceScale)
      << "\nframes = " << (c.output.frames ? "true" : "false")
      << "\nfields = " << (c.output.fields ? "true" : "false")
      << "\nfield_interval = " << d(c.output.fieldInterval)
      << "\nvoxel_size = " << d(c.output.voxelSize)
      << "\nkernel_width = " << d(c.output.kernelWidth)
      << "\ncheckpoint_interval = " << d(c.output.checkpointInterval) << "\n";
    if (c.scenario == Scenario::kFree) {
        o << "\n[free]\nduration = " << d(c.free.duration)
          << "\ntrajectory_interval = " << d(c.free.trajectoryInterval) << "\n";
        for (const FreeParticle& p : c.free.particles)
            o << "\n[[free.particle]]\nposition = " << v3(p.position)
              << "\nvelocity = " << v3(p.velocity)
              << "\nangular_velocity = " << v3(p.angularVelocity) << "\nradius = " << d(p.radius)
              << "\nmaterial = " << q(p.material) << "\n";
        for (const FreePlane& p : c.free.planes)
            o << "\n[[free.plane]]\npoint = " << v3(p.point) << "\nnormal = " << v3(p.normal)
              << "\nmaterial = " << q(p.material) << "\n";
    }
    return o.str();
}

}  // namespace tabletsim
