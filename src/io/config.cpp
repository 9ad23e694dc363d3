// io/config.cpp — TOML → RunConfig through the key tables of scenario/config_keys.h: unknown keys
// and bad values rejected with key, value and a fix; and the resolved config written back.
#include "io/config.h"

#include <toml++/toml.h>

#include <climits>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "core/errors.h"
#include "scenario/config_keys.h"

namespace tabletsim {

namespace {

using Problems = std::vector<ConfigProblem>;

/// A short text of a TOML value for messages.
std::string describe(const toml::node& n) {
    std::ostringstream os;
    n.visit([&](auto&& v) {
        if constexpr (toml::is_string<decltype(v)>)
            os << '"' << v.get() << '"';
        else if constexpr (toml::is_boolean<decltype(v)>)
            os << (v.get() ? "true" : "false");
        else if constexpr (toml::is_number<decltype(v)>)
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

/// "line N: " for a node from the file, "" for one without a source.
std::string where(const toml::node& n) {
    if (!n.source().begin) return "";
    std::ostringstream os;
    os << "line " << n.source().begin.line << ": ";
    return os.str();
}

std::string directoryOf(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

/// Reads the tables of one config file into a RunConfig, collecting every problem.
class Reader {
  public:
    Reader(const std::string& sourceName, Problems& problems)
        : mDirectory(directoryOf(sourceName)), mProblems(problems) {}

    /// Every key of `table` (null: none given) into `target` by the section's keys; a key the
    /// section does not have, and is not one of its subtables, is reported.
    template <class S>
    void read(const toml::table* table, const Section<S>& section, const std::string& prefix,
              S& target) {
        if (!table) return;
        for (const auto& [k, node] : *table) {
            const std::string name(k.str());
            const std::string key = fullKey(prefix, name.c_str());
            const Key<S>* found = nullptr;
            for (const Key<S>& candidate : section.keys)
                if (name == candidate.name) found = &candidate;
            if (found) {
                readValue(*found, key, node, target);
                continue;
            }
            bool subtable = false;
            for (const char* s : section.subtables) subtable |= name == s;
            if (!subtable)
                mProblems.push_back({key, where(node) + "unknown key " + key + "; " +
                                              keysAre(section, prefix) + " (docs/config.md)"});
        }
    }

    /// `table[name]` as a table, or null (a value of another kind is reported).
    const toml::table* subtable(const toml::table& table, const std::string& name,
                                const std::string& key) {
        const toml::node* n = table.get(name);
        if (!n) return nullptr;
        if (const toml::table* t = n->as_table()) return t;
        wrongType(key, *n, "a table");
        return nullptr;
    }

    /// `table[name]` as an array of tables, or null (a value of another kind is reported).
    const toml::array* arrayOfTables(const toml::table& table, const std::string& name,
                                     const std::string& key) {
        const toml::node* n = table.get(name);
        if (!n) return nullptr;
        if (const toml::array* a = n->as_array()) return a;
        wrongType(key, *n, "an array of tables");
        return nullptr;
    }

    void wrongType(const std::string& key, const toml::node& n, const std::string& expected) {
        mProblems.push_back({key, where(n) + key + " = " + describe(n) + ": expected " + expected});
    }

  private:
    /// "[particles] keys are count, …": the section's table as its heading names it.
    template <class S>
    static std::string keysAre(const Section<S>& section, const std::string& prefix) {
        const std::string heading = section.heading;
        const auto open = heading.find('`'), close = heading.find('`', open + 1);
        std::string text = prefix.empty()
                               ? "top-level keys are "
                               : heading.substr(open + 1, close - open - 1) + " keys are ";
        text += keyNames(section);
        if (!section.subtables.empty()) {
            text += prefix.empty() ? " and the tables " : ", ";
            std::string tables;
            for (const char* s : section.subtables)
                tables += (tables.empty() ? "" : ", ") + std::string(s);
            text += tables;
        }
        return text;
    }

    template <class S>
    void readValue(const Key<S>& key, const std::string& name, const toml::node& n, S& target) {
        std::visit([&](const auto& f) { take(key, name, n, target, f); }, key.value);
    }

    template <class S>
    void take(const Key<S>&, const std::string& name, const toml::node& n, S& s, double& (*f)(S&)) {
        if (auto v = n.value<double>(); v && !n.is_boolean())
            f(s) = *v;
        else
            wrongType(name, n, "a number");
    }
    template <class S>
    void take(const Key<S>& key, const std::string& name, const toml::node& n, S& s,
              int& (*f)(S&)) {
        if (!n.is_integer()) return wrongType(name, n, "an integer");
        const std::int64_t v = *n.value<std::int64_t>();
        if (v < INT_MIN || v > INT_MAX)  // (as given: a cast would print another number)
            return mProblems.push_back({name, where(n) + name + " = " + std::to_string(v) +
                                                  ": expected " + key.range.expected() + "; " +
                                                  key.fix});
        f(s) = static_cast<int>(v);
    }
    template <class S>
    void take(const Key<S>&, const std::string& name, const toml::node& n, S& s,
              std::uint64_t& (*f)(S&)) {
        if (n.is_integer() && *n.value<std::int64_t>() >= 0)
            f(s) = static_cast<std::uint64_t>(*n.value<std::int64_t>());
        else
            wrongType(name, n, "a non-negative integer");
    }
    template <class S>
    void take(const Key<S>&, const std::string& name, const toml::node& n, S& s, bool& (*f)(S&)) {
        if (auto v = n.value<bool>())
            f(s) = *v;
        else
            wrongType(name, n, "true or false");
    }
    template <class S>
    void take(const Key<S>& key, const std::string& name, const toml::node& n, S& s,
              std::string& (*f)(S&)) {
        const auto v = n.value<std::string>();
        if (!v) return wrongType(name, n, "a string");
        f(s) = *v;
        // A file named relative to the config file, as an absolute path (the resolved config
        // and a checkpoint are read from elsewhere).
        if (key.isPath && !v->empty() && (*v)[0] != '/')
            f(s) = std::filesystem::absolute(mDirectory + *v).lexically_normal().string();
    }
    template <class S>
    void take(const Key<S>&, const std::string& name, const toml::node& n, S& s,
              std::array<double, 3>& (*f)(S&)) {
        const toml::array* arr = n.as_array();
        if (!arr || arr->size() != 3) return wrongType(name, n, "an array of 3 numbers");
        std::array<double, 3> out;
        for (size_t i = 0; i < 3; ++i) {
            auto v = (*arr)[i].value<double>();
            if (!v || (*arr)[i].is_boolean()) return wrongType(name, n, "an array of 3 numbers");
            out[i] = *v;
        }
        f(s) = out;
    }
    template <class S>
    void take(const Key<S>& key, const std::string& name, const toml::node& n, S& s,
              std::vector<double>& (*f)(S&)) {
        const toml::array* arr = n.as_array();
        if (!arr) return wrongType(name, n, "an array of numbers");
        for (const toml::node& e : *arr) {
            const auto v = e.value<double>();
            if (v && !e.is_boolean() && key.range.contains(*v)) {
                f(s).push_back(*v);
            } else {
                mProblems.push_back({name, where(e) + name + ": expected an array of numbers " +
                                               key.range.text() + "; " + key.fix});
                return;
            }
        }
    }
    template <class S>
    void take(const Key<S>& key, const std::string& name, const toml::node& n, S& s,
              std::vector<std::uint64_t>& (*f)(S&)) {
        const toml::array* arr = n.as_array();
        if (!arr) return wrongType(name, n, "an array of non-negative integers");
        for (const toml::node& e : *arr) {
            if (e.is_integer() && *e.value<std::int64_t>() >= 0) {
                f(s).push_back(static_cast<std::uint64_t>(*e.value<std::int64_t>()));
            } else {
                mProblems.push_back(
                    {name,
                     where(e) + name + ": expected an array of non-negative integers; " + key.fix});
                return;
            }
        }
    }
    template <class S>
    void take(const Key<S>& key, const std::string& name, const toml::node& n, S& s,
              const ChoiceField<S>& f) {
        const auto text = n.value<std::string>();
        if (!text) return wrongType(name, n, "a string");
        std::string allowed;
        for (size_t i = 0; i < key.options.size(); ++i) {
            if (*text == key.options[i]) return f.set(s, static_cast<int>(i));
            allowed += (allowed.empty() ? "\"" : ", \"") + std::string(key.options[i]) + "\"";
        }
        mProblems.push_back(
            {name, where(n) + name + " = \"" + *text + "\": expected one of " + allowed});
    }

    std::string mDirectory;
    Problems& mProblems;
};

/// Diameter files beyond this size are refused before reading: a hundred million pellets (the
/// largest count allowed) take about 1.5 GB as text, and /dev/zero or a pipe would never end.
constexpr std::uintmax_t kMaxDiameterFileBytes = std::uintmax_t{2} << 30;

std::vector<double> readDiameterFile(const std::string& path, Problems& problems) {
    std::vector<double> out;
    std::error_code ec;
    const bool regular = std::filesystem::is_regular_file(path, ec);
    if (std::filesystem::exists(path, ec) && !regular) {
        problems.push_back({"particles.diameter_file",
                            "particles.diameter_file = \"" + path +
                                "\": not a regular file (a directory, device or pipe); give a CSV "
                                "with one diameter in metres per row"});
        return out;
    }
    if (regular && std::filesystem::file_size(path, ec) > kMaxDiameterFileBytes) {
        problems.push_back({"particles.diameter_file",
                            "particles.diameter_file = \"" + path +
                                "\": " + std::to_string(std::filesystem::file_size(path, ec)) +
                                " bytes, more than the 2 GiB a diameter list can need; check "
                                "the path"});
        return out;
    }
    std::ifstream in(path);
    if (!in) {
        problems.push_back({"particles.diameter_file",
                            "particles.diameter_file = \"" + path +
                                "\": cannot open the file; check the path (relative paths are "
                                "relative to the config file)"});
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
            out.push_back(std::stod(cell, &used));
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

/// [materials.NAME] tables. A new material starts from the pellet's values; the wall's constants
/// default to the pellet's, key by key, where [materials.wall] does not give them [choice] (its
/// density is its own).
void readMaterials(const toml::table* materials, RunConfig& c, Reader& reader) {
    if (!materials) return;
    for (const auto& [k, v] : *materials) {
        const std::string name(k.str());
        const std::string key = "materials." + name;
        MaterialConfig* target = nullptr;
        for (MaterialConfig& m : c.materials)
            if (m.name == name) target = &m;
        if (!target) {
            MaterialConfig m = c.materials.front();
            m.name = name;
            c.materials.push_back(m);
            target = &c.materials.back();
        }
        if (!v.is_table()) {
            reader.wrongType(key, v, "a table of " + keyNames(materialSection()));
            continue;
        }
        reader.read(v.as_table(), materialSection(), key, *target);
    }
    const toml::table* pellet = (*materials)["pellet"].as_table();
    const toml::table* wall = (*materials)["wall"].as_table();
    MaterialConfig* w = nullptr;
    MaterialConfig* p = nullptr;
    for (MaterialConfig& m : c.materials) {
        if (m.name == "wall") w = &m;
        if (m.name == "pellet") p = &m;
    }
    if (!w || !p || !pellet) return;
    for (const Key<MaterialConfig>& key : materialSection().keys) {
        const std::string name = key.name;
        if (name == "density" || !pellet->contains(name) || (wall && wall->contains(name)))
            continue;
        auto* f = std::get_if<double& (*)(MaterialConfig&)>(&key.value);
        if (f) (*f)(*w) = (*f)(*p);
    }
}

/// [free] with its [[free.particle]] and [[free.plane]] arrays.
void readFree(const toml::table* free, RunConfig& c, Reader& reader) {
    if (!free) return;
    reader.read(free, freeSection(), "free", c.free);
    if (const toml::array* ps = reader.arrayOfTables(*free, "particle", "free.particle"))
        for (size_t i = 0; i < ps->size(); ++i) {
            FreeParticle fp;
            reader.read((*ps)[i].as_table(), freeParticleSection(),
                        "free.particle[" + std::to_string(i) + "]", fp);
            c.free.particles.push_back(fp);
        }
    if (const toml::array* planes = reader.arrayOfTables(*free, "plane", "free.plane"))
        for (size_t i = 0; i < planes->size(); ++i) {
            FreePlane pl;
            reader.read((*planes)[i].as_table(), freePlaneSection(),
                        "free.plane[" + std::to_string(i) + "]", pl);
            c.free.planes.push_back(pl);
        }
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
    Problems problems;
    Reader reader(sourceName, problems);
    reader.read(&root, topLevelSection(), "", c);
    readMaterials(reader.subtable(root, "materials", "materials"), c, reader);
    forEachSection([&](const auto& section) {
        if (*section.name == '\0' || std::string(section.name) == "free") return;
        reader.read(reader.subtable(root, section.name, section.name), section, section.name,
                    section.of(c));
    });
    readFree(reader.subtable(root, "free", "free"), c, reader);
    // A section of the other scenario would be ignored: say so rather than run without it.
    const bool free = c.scenario == Scenario::kFree;
    for (const auto& [name, node] : root) {
        const std::string section(name.str());
        if (!node.is_table() || sectionApplies(section, c.scenario)) continue;
        problems.push_back({section, "line " + std::to_string(node.source().begin.line) + ": [" +
                                         section + "] belongs to the " + (free ? "die" : "free") +
                                         " scenario, and this config has scenario = \"" +
                                         (free ? "free" : "die") +
                                         "\"; remove the section, or set scenario = \"" +
                                         (free ? "die" : "free") + "\""});
    }
    ParticlesConfig& particles = c.particles;
    if (particles.distribution == SizeDistribution::kFile) {
        if (particles.diameterFile.empty())
            problems.push_back(
                {"particles.diameter_file",
                 "particles.size_distribution = \"file\" needs particles.diameter_file, a CSV "
                 "with one diameter in metres per row"});
        else
            particles.diameterList = readDiameterFile(particles.diameterFile, problems);
    }
    for (const ConfigProblem& p : validate(c)) problems.push_back(p);
    if (!problems.empty()) throw ConfigProblems(sourceName, problems);
    return c;
}

RunConfig loadConfig(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw ConfigError(path +
                          ": a directory, not a config file; give a .toml file (a run "
                          "directory's config is its config.resolved.toml)");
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

/// A TOML string: quoted, with quotes, backslashes and control characters escaped.
std::string tomlString(const std::string& s) {
    std::ostringstream os;
    os << '"';
    for (const char ch : s) {
        const auto u = static_cast<unsigned char>(ch);
        if (ch == '"' || ch == '\\')
            os << '\\' << ch;
        else if (u < 0x20 || u == 0x7f)
            os << "\\u" << std::hex << std::setw(4) << std::setfill('0') << static_cast<int>(u)
               << std::dec;
        else
            os << ch;
    }
    os << '"';
    return os.str();
}

/// A number that reads back to the same bits.
std::string exact(double v) {
    std::ostringstream os;
    os << std::setprecision(17) << v;
    std::string s = os.str();
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

/// Writes `name = value` for every key of the section, in TOML.
template <class S>
void writeKeys(std::ostream& o, const Section<S>& section, S& values) {
    for (const Key<S>& key : section.keys) {
        struct Value {
            S& s;
            const Key<S>& key;
            std::string operator()(double& (*f)(S&)) const { return exact(f(s)); }
            std::string operator()(int& (*f)(S&)) const { return std::to_string(f(s)); }
            std::string operator()(std::uint64_t& (*f)(S&)) const { return std::to_string(f(s)); }
            std::string operator()(bool& (*f)(S&)) const { return f(s) ? "true" : "false"; }
            std::string operator()(std::string& (*f)(S&)) const { return tomlString(f(s)); }
            std::string operator()(std::array<double, 3>& (*f)(S&)) const {
                const auto& v = f(s);
                return "[" + exact(v[0]) + ", " + exact(v[1]) + ", " + exact(v[2]) + "]";
            }
            std::string operator()(std::vector<double>& (*f)(S&)) const {
                std::string out;
                for (double v : f(s)) out += (out.empty() ? "" : ", ") + exact(v);
                return "[" + out + "]";
            }
            std::string operator()(std::vector<std::uint64_t>& (*f)(S&)) const {
                std::string out;
                for (std::uint64_t v : f(s)) out += (out.empty() ? "" : ", ") + std::to_string(v);
                return "[" + out + "]";
            }
            std::string operator()(const ChoiceField<S>& f) const {
                return tomlString(key.options[f.get(s)]);
            }
        };
        o << key.name << " = " << std::visit(Value{values, key}, key.value) << "\n";
    }
}

}  // namespace

std::string resolvedConfigToml(const RunConfig& config, const ResolvedValues& r) {
    RunConfig c = config;
    c.skin = r.skin;
    c.time.rule.maxStep = r.maxStep;
    c.time.rule.stiffnessFactor = r.stiffnessFactor;
    return "# Every value this run used (defaults resolved). Re-running this file repeats the "
           "run.\n" +
           configToml(c);
}

std::string configToml(const RunConfig& config, bool withSeries) {
    RunConfig c = config;  // (the tables' fields give mutable access)
    std::ostringstream o;
    writeKeys(o, topLevelSection(), c);
    for (MaterialConfig& m : c.materials) {
        const bool bare =
            !m.name.empty() && m.name.find_first_not_of(
                                   "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                   "0123456789_-") == std::string::npos;
        o << "\n[materials." << (bare ? m.name : tomlString(m.name)) << "]\n";
        writeKeys(o, materialSection(), m);
    }
    forEachSection([&](const auto& section) {
        const std::string name = section.name;
        // (a series' table describes a study, not a run; each scenario's keys only where they run)
        if (name.empty() || (name == "series" && !withSeries) || !sectionApplies(name, c.scenario))
            return;
        o << "\n[" << name << "]\n";
        writeKeys(o, section, section.of(c));
    });
    if (c.scenario == Scenario::kFree) {
        for (FreeParticle& p : c.free.particles) {
            o << "\n[[free.particle]]\n";
            writeKeys(o, freeParticleSection(), p);
        }
        for (FreePlane& p : c.free.planes) {
            o << "\n[[free.plane]]\n";
            writeKeys(o, freePlaneSection(), p);
        }
    }
    return o.str();
}

}  // namespace tabletsim
