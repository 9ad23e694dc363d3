// io/checkpoint.cpp — checkpoint.h5: a state file plus the run's phase, loop variables, partial
// report, config and output counters.
#include "io/checkpoint.h"

#include <sstream>

#include "core/errors.h"
#include "io/state_file.h"

namespace tabletsim {

namespace {

constexpr int kSeriesColumns = 15;

std::vector<double> rowValues(const SeriesRow& r) {
    return {r.time,
            r.upperPunchZ,
            r.upperForce,
            r.lowerForce,
            r.dieRadialForce,
            r.dieAxialForce,
            static_cast<double>(r.bonds),
            static_cast<double>(r.bondsFormed),
            static_cast<double>(r.bondsReformed),
            static_cast<double>(r.bondsBroken),
            r.strength,
            r.dt,
            r.kineticEnergy,
            r.relativeDensity,
            0.0};
}

SeriesRow rowFrom(const double* v) {
    SeriesRow r;
    r.time = v[0];
    r.upperPunchZ = v[1];
    r.upperForce = v[2];
    r.lowerForce = v[3];
    r.dieRadialForce = v[4];
    r.dieAxialForce = v[5];
    r.bonds = static_cast<int>(v[6]);
    r.bondsFormed = static_cast<std::int64_t>(v[7]);
    r.bondsReformed = static_cast<std::int64_t>(v[8]);
    r.bondsBroken = static_cast<std::int64_t>(v[9]);
    r.strength = v[10];
    r.dt = v[11];
    r.kineticEnergy = v[12];
    r.relativeDensity = v[13];
    return r;
}

}  // namespace

const char* phaseName(RunPhase p) {
    switch (p) {
        case RunPhase::kFilled:
            return "filled";
        case RunPhase::kCompressing:
            return "compressing";
        case RunPhase::kDone:
            return "done";
        case RunPhase::kRunning:
            return "running";
        case RunPhase::kCycled:
            return "end of cycle";
    }
    return "?";
}

void writeCheckpoint(const std::string& path, const Checkpoint& c, const std::string& runName) {
    StateFileExtras x;
    const CompressionProgress& g = c.progress;
    x.doubles["phase"] = {static_cast<double>(c.phase)};
    x.doubles["progress"] = {g.t0,
                             g.tTurn,
                             g.tEnd,
                             static_cast<double>(g.steps0),
                             g.nextRow,
                             g.nextFrame,
                             g.lastUnrest,
                             g.turned ? 1.0 : 0.0,
                             g.wallTimeBefore};
    const CompressionReport& r = c.report;
    x.doubles["report"] = {r.startZ,
                           r.minSeparation,
                           r.maxUpperForce,
                           r.maxLowerForce,
                           r.maxDieRadialForce,
                           r.timeOfMaxForce,
                           r.upperZAtMaxForce,
                           static_cast<double>(r.bondsAtMax),
                           r.strengthAtMax,
                           r.releaseTime,
                           r.wallTime,
                           r.minStep,
                           r.maxStep};
    std::vector<double>& rows = x.doubles["series"];
    for (const SeriesRow& row : r.series) {
        const std::vector<double> v = rowValues(row);
        rows.insert(rows.end(), v.begin(), v.end());
    }
    x.texts["config_toml"] = c.configToml;
    // 64-bit words as text: doubles would lose bits.
    std::string rng;
    for (std::uint64_t w : c.rng) rng += std::to_string(w) + " ";
    x.texts["rng"] = rng;
    x.texts["summary_json"] = c.summary.dump();
    x.texts["outputs_json"] = c.outputs.dump();
    writeStateFile(path, c.state, runName, &x);
}

Checkpoint readCheckpoint(const std::string& path) {
    StateFileExtras x;
    for (const char* name : {"phase", "progress", "report", "series"}) x.doubles[name];
    for (const char* name : {"config_toml", "summary_json", "outputs_json", "rng"}) x.texts[name];
    Checkpoint c;
    c.state = readStateFile(path, &x);
    auto need = [&](const char* name, std::size_t n) -> const std::vector<double>& {
        const std::vector<double>& v = x.doubles.at(name);
        const bool rows = std::string(name) == "series";
        if (v.size() < n || (rows && v.size() % kSeriesColumns != 0))
            throw IoError(path + ": checkpoint dataset extra/" + name + " has " +
                          std::to_string(v.size()) + " values, expected " +
                          (rows ? "a multiple of " + std::to_string(kSeriesColumns)
                                : "at least " + std::to_string(n)) +
                          "; the file is damaged or from another tabletsim version");
        return v;
    };
    const double phase = need("phase", 1)[0];
    if (!(phase == 0 || phase == 1 || phase == 2 || phase == 3 || phase == 4))
        throw IoError(path + ": checkpoint phase " + std::to_string(phase) +
                      ", expected 0 to 4; the file is damaged or from another tabletsim version");
    c.phase = static_cast<RunPhase>(static_cast<int>(phase));
    const std::vector<double>& g = need("progress", 9);
    c.progress = {g[0], g[1],        g[2], static_cast<std::int64_t>(g[3]), g[4], g[5],
                  g[6], g[7] != 0.0, g[8]};
    const std::vector<double>& r = need("report", 13);
    CompressionReport& rep = c.report;
    rep.startZ = r[0];
    rep.minSeparation = r[1];
    rep.maxUpperForce = r[2];
    rep.maxLowerForce = r[3];
    rep.maxDieRadialForce = r[4];
    rep.timeOfMaxForce = r[5];
    rep.upperZAtMaxForce = r[6];
    rep.bondsAtMax = static_cast<int>(r[7]);
    rep.strengthAtMax = r[8];
    rep.releaseTime = r[9];
    rep.wallTime = r[10];
    rep.minStep = r[11];
    rep.maxStep = r[12];
    const std::vector<double>& rows = need("series", 0);
    for (std::size_t k = 0; k + kSeriesColumns <= rows.size(); k += kSeriesColumns)
        rep.series.push_back(rowFrom(&rows[k]));
    c.configToml = x.texts.at("config_toml");
    std::istringstream words(x.texts.at("rng"));
    for (std::uint64_t& w : c.rng)
        if (!(words >> w))
            throw IoError(path + ": checkpoint dataset extra/rng is damaged (expected 4 words)");
    try {
        c.summary = nlohmann::json::parse(x.texts.at("summary_json"));
        c.outputs = nlohmann::json::parse(x.texts.at("outputs_json"));
    } catch (const nlohmann::json::exception& e) {
        throw IoError(path + ": checkpoint text is damaged (" + e.what() + ")");
    }
    return c;
}

}  // namespace tabletsim
