// scenario/config_keys.h — every configuration key once: its section, name, member, unit, range
// and meaning (its default is the member's initializer in run_config.h). The TOML reader
// (io/config.cpp), the unknown-key messages, the range checks of validate(), config.resolved.toml
// and docs/config.md (configReference()) are all made from these tables.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "scenario/run_config.h"

namespace tabletsim {

/// The values a numeric key takes: between lo and hi, either end open, and finite where `finite`.
struct Range {
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    bool loOpen = false, hiOpen = false;
    bool finite = false;
    bool contains(double v) const;
    /// What a message says was expected: "a positive number", "≥ 0", "a value in [0, 1]", "> 1".
    std::string expected() const;
    /// The docs' range column: "> 0", "≥ 0", "[0, 1]", "> 1".
    std::string text() const;
};

inline constexpr Range kAnyValue{};
inline constexpr Range kPositive{0.0, std::numeric_limits<double>::infinity(), true, false, true};
inline constexpr Range kNonNegative{0.0, std::numeric_limits<double>::infinity(), false, false,
                                    true};
constexpr Range closedRange(double lo, double hi) {
    return {lo, hi, false, false, false};
}
constexpr Range atLeast(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, false, false};
}
constexpr Range above(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), true, false, false};
}

/// A key's member in its section struct S, by kind.
template <class S>
struct ChoiceField {
    int (*get)(S&);
    void (*set)(S&, int);
};
template <class S>
using Field = std::variant<double& (*)(S&),                      // a number
                           int& (*)(S&),                         // an integer
                           std::uint64_t& (*)(S&),               // a non-negative integer
                           bool& (*)(S&),                        // true or false
                           std::string& (*)(S&),                 // a string
                           std::array<double, 3>& (*)(S&),       // an array of 3 numbers
                           std::vector<double>& (*)(S&),         // an array of numbers
                           std::vector<std::uint64_t>& (*)(S&),  // of non-negative integers
                           ChoiceField<S>>;                      // one of named options

/// The member S.m1.m2… as a Field (e.g. field<MaterialConfig, &MaterialConfig::material,
/// &Material::law, &ContactLaw::k>).
template <class S, auto... Members>
constexpr auto field = +[](S& s) -> decltype(auto) { return (s.*....*Members); };

/// An enum member as a ChoiceField: its options are listed in the enum's declaration order.
template <class S, class Enum, auto... Members>
constexpr ChoiceField<S> choiceField{
    +[](S& s) { return static_cast<int>((s.*....*Members)); },
    +[](S& s, int v) { (s.*....*Members) = static_cast<Enum>(v); }};

/// One key of a section whose values live in S.
template <class S>
struct Key {
    const char* name;
    const char* unit;     ///< "" where there is none
    Range range;          ///< numbers (and each number of an array): the values it takes
    const char* meaning;  ///< the docs' description
    const char* fix;      ///< what a message about a value out of range suggests
    Field<S> value;
    std::vector<const char*> options = {};  ///< a choice's options, in the enum's order
    /// Where the range is checked (others keys decide whether this one is used); null: always.
    bool (*checkedWhen)(const RunConfig&) = nullptr;
    /// A string naming a file, relative to the config file's folder.
    bool isPath = false;
    /// The docs: a condition on other keys, which validate() checks by hand (null: none).
    const char* condition = nullptr;
};

/// One TOML table of keys: [name] (the top level where name is empty), its struct in RunConfig,
/// and what the docs say of it.
template <class S>
struct Section {
    const char* name;     ///< "particles"; "" for the top level
    const char* heading;  ///< the docs' heading
    const char* intro;    ///< the docs' text before the table (may be empty)
    S& (*of)(RunConfig&);
    const std::vector<Key<S>>& keys;
    /// The tables and arrays of tables this one may hold besides its keys.
    std::vector<const char*> subtables = {};
};

const Section<RunConfig>& topLevelSection();
const Section<MaterialConfig>& materialSection();  ///< [materials.NAME], for every NAME
const Section<ParticlesConfig>& particlesSection();
const Section<DieConfig>& dieSection();
const Section<FillConfig>& fillSection();
const Section<CompressionConfig>& compressionSection();
const Section<EjectionConfig>& ejectionSection();
const Section<BreakingTestConfig>& breakingTestSection();
const Section<BondConfig>& bondsSection();
const Section<TimeConfig>& timeSection();
const Section<OutputConfig>& outputSection();
const Section<SeriesConfig>& seriesSection();
const Section<FreeConfig>& freeSection();
const Section<FreeParticle>& freeParticleSection();  ///< [[free.particle]], one per particle
const Section<FreePlane>& freePlaneSection();        ///< [[free.plane]], one per plane

/// Calls visit(section) for each plain section, in the order of the docs and config.resolved.toml:
/// the top level, particles, die, fill, compression, ejection, breaking_test, bonds, time, output,
/// series, free. (The named and repeated tables — materials, free.particle, free.plane — are their
/// own.)
template <class Visit>
void forEachSection(Visit&& visit) {
    visit(topLevelSection());
    visit(particlesSection());
    visit(dieSection());
    visit(fillSection());
    visit(compressionSection());
    visit(ejectionSection());
    visit(breakingTestSection());
    visit(bondsSection());
    visit(timeSection());
    visit(outputSection());
    visit(seriesSection());
    visit(freeSection());
}

/// "[particles] keys are count, fill_mode, …": the names a section's unknown-key message lists.
template <class S>
std::string keyNames(const Section<S>& section) {
    std::string names;
    for (const Key<S>& key : section.keys)
        names += (names.empty() ? "" : ", ") + std::string(key.name);
    return names;
}

/// The full name of a key: "particles.count", "free.particle[0].radius", "seed".
std::string fullKey(const std::string& prefix, const char* name);

/// A number as messages print it (six significant digits, or `significant`).
std::string messageNumber(double v, int significant = 6);

/// Range checks of every key of `section` in `target`, keys named after `prefix`: one problem per
/// value out of its range ("key = value: expected …; fix; default …", the default read from
/// `defaults`).
template <class S>
void checkRanges(const Section<S>& section, const std::string& prefix, S& target, S& defaults,
                 const RunConfig& config, std::vector<ConfigProblem>& problems) {
    for (const Key<S>& key : section.keys) {
        if (key.checkedWhen && !key.checkedWhen(config)) continue;
        const std::string name = fullKey(prefix, key.name);
        auto check = [&](double v, double fallback) {
            if (key.range.contains(v)) return;
            problems.push_back({name, name + " = " + messageNumber(v) + ": expected " +
                                          key.range.expected() + "; " + key.fix + "; default " +
                                          messageNumber(fallback)});
        };
        if (auto* number = std::get_if<double& (*)(S&)>(&key.value))
            check((*number)(target), (*number)(defaults));
        if (auto* integer = std::get_if<int& (*)(S&)>(&key.value))
            check((*integer)(target), (*integer)(defaults));
    }
}

/// docs/config.md: every section's keys with their defaults, units, ranges and meanings.
std::string configReference();

/// Whether a config section ("particles", "free", …) belongs to a run of scenario s: the die's
/// sections (particles, die, fill, compression, series) to die runs, [free] to free runs, the
/// rest to both.
bool sectionApplies(const std::string& section, Scenario s);

}  // namespace tabletsim
