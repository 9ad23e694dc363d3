// io/run_comparison.cpp — reading two result directories into compared quantities.
#include "io/run_comparison.h"

#include <toml++/toml.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>

#include "analysis/statistics.h"
#include "core/errors.h"
#include "io/tables.h"
#include "io/vdb_file.h"

namespace tabletsim {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Differences = std::vector<Difference>;

nlohmann::json readJson(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw IoError(path + ": cannot open it");
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw IoError(path + ": not JSON (" + e.what() + ")");
    }
}

/// Every leaf of two JSON values, by dotted name (arrays by [index]).
void compareJson(const ToleranceTable& t, const std::string& name, const nlohmann::json* a,
                 const nlohmann::json* b, Differences& out) {
    if (!a || !b) {
        out.push_back(missingQuantity(t, name, a ? "A" : "B"));
        return;
    }
    if (a->is_object() && b->is_object()) {
        std::set<std::string> keys;
        for (const auto& [k, v] : a->items()) keys.insert(k);
        for (const auto& [k, v] : b->items()) keys.insert(k);
        for (const std::string& k : keys)
            compareJson(t, name + "." + k, a->contains(k) ? &(*a)[k] : nullptr,
                        b->contains(k) ? &(*b)[k] : nullptr, out);
        return;
    }
    if (a->is_array() && b->is_array()) {
        const std::size_t n = std::max(a->size(), b->size());
        for (std::size_t i = 0; i < n; ++i)
            compareJson(t, name + "[" + std::to_string(i) + "]", i < a->size() ? &(*a)[i] : nullptr,
                        i < b->size() ? &(*b)[i] : nullptr, out);
        return;
    }
    auto number = [](const nlohmann::json& j) { return j.is_null() ? kNaN : j.get<double>(); };
    const bool numeric = (a->is_number() || a->is_null()) && (b->is_number() || b->is_null());
    if (numeric) {
        out.push_back(compareNumbers(t, name, number(*a), number(*b), std::abs(number(*a))));
        return;
    }
    out.push_back(compareTexts(t, name, a->is_string() ? a->get<std::string>() : a->dump(),
                               b->is_string() ? b->get<std::string>() : b->dump()));
}

/// Linear interpolation of column y at x on rows sorted by x (ascending), or NaN outside.
double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
    if (xs.empty() || x < xs.front() || x > xs.back()) return kNaN;
    const auto it = std::lower_bound(xs.begin(), xs.end(), x);
    const std::size_t k = static_cast<std::size_t>(it - xs.begin());
    if (k == 0 || xs[k] == x) return ys[k];
    const double w = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    return ys[k - 1] + w * (ys[k] - ys[k - 1]);
}

/// A curve's rows as (key, columns), sorted by key: all rows by time, or the loading branch
/// (up to the smallest punch position) by position.
struct Curve {
    std::vector<double> key;
    std::map<std::string, std::vector<double>> columns;
};

Curve readCurve(const std::string& path, const CompareOptions& options) {
    const NumericTable table = readNumericTableWithLines(path);
    const std::string keyName =
        options.align == CompareOptions::Align::kTime ? "t" : "upper_punch_z";
    Curve c;
    std::vector<const TableRow*> rows;
    for (const TableRow& r : table.rows)
        if (r.count(keyName)) rows.push_back(&r);
    if (options.align == CompareOptions::Align::kPosition) {
        // The loading branch: rows up to the first smallest position, sorted by position.
        std::size_t last = 0;
        for (std::size_t k = 0; k < rows.size(); ++k)
            if (rows[k]->at(keyName) < rows[last]->at(keyName)) last = k;
        rows.resize(rows.empty() ? 0 : last + 1);
        std::stable_sort(rows.begin(), rows.end(), [&](const TableRow* x, const TableRow* y) {
            return x->at(keyName) < y->at(keyName);
        });
        // (equal positions while the punch rests: the stable sort keeps them in time order, and
        // the first of each stays)
        rows.erase(std::unique(rows.begin(), rows.end(),
                               [&](const TableRow* x, const TableRow* y) {
                                   return x->at(keyName) == y->at(keyName);
                               }),
                   rows.end());
    }
    for (const TableRow* r : rows) {
        c.key.push_back(r->at(keyName));
        for (const std::string& col : table.columns)
            if (col != keyName) c.columns[col].push_back(r->count(col) ? r->at(col) : kNaN);
    }
    return c;
}

/// Each column of two curves: B at A's keys inside B's range; the worst row against the
/// column's largest magnitude in A.
void compareCurves(const ToleranceTable& t, const std::string& prefix, const Curve& a,
                   const Curve& b, const CompareOptions& options, Differences& out) {
    const char* keyName = options.align == CompareOptions::Align::kTime ? "t" : "upper_punch_z";
    std::set<std::string> names;
    for (const auto& [n, v] : a.columns) names.insert(n);
    for (const auto& [n, v] : b.columns) names.insert(n);
    for (const std::string& n : names) {
        const std::string quantity = prefix + n;
        if (!a.columns.count(n) || !b.columns.count(n)) {
            out.push_back(missingQuantity(t, quantity, a.columns.count(n) ? "A" : "B"));
            continue;
        }
        const std::vector<double>& ya = a.columns.at(n);
        double scale = 0.0;
        for (double v : ya)
            if (!std::isnan(v)) scale = std::max(scale, std::abs(v));
        Difference worst = compareNumbers(t, quantity, 0.0, 0.0, scale);
        int compared = 0;
        for (std::size_t k = 0; k < a.key.size(); ++k) {
            const double yb = interpolate(b.key, b.columns.at(n), a.key[k]);
            if (std::isnan(yb) || std::isnan(ya[k])) continue;
            ++compared;
            char where[64];
            std::snprintf(where, sizeof where, "worst at %s = %.6g", keyName, a.key[k]);
            Difference d = compareNumbers(t, quantity, ya[k], yb, scale, where);
            if (d.excess() > worst.excess() || compared == 1) worst = d;
        }
        if (compared == 0) {
            worst = missingQuantity(t, quantity, "");
            worst.note = std::string("no common ") + keyName +
                         ": the curves do not overlap (--align position matches the loading "
                         "branches)";
        }
        out.push_back(worst);
    }
}

/// The live bonds of a run's last bond frame and its broken-bond log as statistics.
std::map<std::string, double> bondStatistics(const std::string& dir) {
    std::map<std::string, double> s;
    const std::string log = dir + "/broken_bonds.csv";
    if (fs::exists(log)) {
        const std::vector<TableRow> rows = readNumericTable(log);
        double sum = 0.0;
        for (const TableRow& r : rows) sum += r.count("F_BMax_N") ? r.at("F_BMax_N") : 0.0;
        s["broken_count"] = static_cast<double>(rows.size());
        s["broken_strength_sum_N"] = sum;
    }
    // The last frame the index lists.
    std::ifstream index(dir + "/bonds.pvd");
    std::string text((std::istreambuf_iterator<char>(index)), std::istreambuf_iterator<char>());
    std::string last;
    const std::regex file("file=\"([^\"]+)\"");
    for (auto it = std::sregex_iterator(text.begin(), text.end(), file);
         it != std::sregex_iterator(); ++it)
        last = (*it)[1];
    if (last.empty()) return s;
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName((dir + "/" + last).c_str());
    reader->Update();
    vtkPolyData* pd = reader->GetOutput();
    vtkDataArray* strength = pd ? pd->GetCellData()->GetArray("F_BMax") : nullptr;
    vtkDataArray* broken = pd ? pd->GetCellData()->GetArray("broken") : nullptr;
    if (!strength || !broken) throw IoError(dir + "/" + last + ": no F_BMax and broken arrays");
    std::vector<double> live;
    for (vtkIdType c = 0; c < pd->GetNumberOfCells(); ++c)
        if (broken->GetTuple1(c) == 0.0) live.push_back(strength->GetTuple1(c));
    std::sort(live.begin(), live.end());
    const MeanSd m = meanSd(live);
    double sum = 0.0;
    for (double v : live) sum += v;
    auto quantile = [&](double q) {
        return live.empty()
                   ? kNaN
                   : live[static_cast<std::size_t>(q * static_cast<double>(live.size() - 1) + 0.5)];
    };
    s["final_count"] = static_cast<double>(live.size());
    s["final_strength_sum_N"] = sum;
    s["final_strength_mean_N"] = m.mean;
    s["final_strength_sd_N"] = m.sd;
    s["final_strength_p10_N"] = quantile(0.1);
    s["final_strength_median_N"] = quantile(0.5);
    s["final_strength_p90_N"] = quantile(0.9);
    return s;
}

/// The field file of each event a run's field series records (the first file naming it).
std::map<std::string, std::string> fieldFilesByEvent(const std::string& dir) {
    std::map<std::string, std::string> files;
    const std::string index = dir + "/fields.vdbseries";
    if (!fs::exists(index)) return files;
    const nlohmann::json series = readJson(index);  // (alive through the loop)
    for (const auto& entry : series.at("files")) {
        const std::string path = dir + "/" + entry.at("name").get<std::string>();
        std::stringstream events(readFieldsVdb(path).metadata["event"]);
        for (std::string e; std::getline(events, e, ',');)
            if (!e.empty()) files.emplace(e, path);
    }
    return files;
}

void compareRun(const ToleranceTable& t, const std::string& prefix, const std::string& a,
                const std::string& b, const CompareOptions& options, Differences& out) {
    const nlohmann::json sa = readJson(a + "/summary.json"), sb = readJson(b + "/summary.json");
    compareJson(t, prefix + "summary", &sa, &sb, out);
    for (const char* table : {"series.csv", "ejection.csv", "breaking.csv"}) {
        const bool inA = fs::exists(a + "/" + table), inB = fs::exists(b + "/" + table);
        const std::string name = std::string(table).substr(0, std::string(table).find('.'));
        if (!inA && !inB) continue;
        if (inA != inB) {
            out.push_back(missingQuantity(t, prefix + name, inA ? "A" : "B"));
            continue;
        }
        // The after-cycle tables are matched row by row (their own clocks), series.csv by the key.
        CompareOptions o = options;
        if (name != "series") o.align = CompareOptions::Align::kTime;
        compareCurves(t, prefix + name + ".", readCurve(a + "/" + table, o),
                      readCurve(b + "/" + table, o), o, out);
    }
    const auto ba = bondStatistics(a), bb = bondStatistics(b);
    std::set<std::string> keys;
    for (const auto& [k, v] : ba) keys.insert(k);
    for (const auto& [k, v] : bb) keys.insert(k);
    for (const std::string& k : keys) {
        const std::string q = prefix + "bonds." + k;
        if (!ba.count(k) || !bb.count(k))
            out.push_back(missingQuantity(t, q, ba.count(k) ? "A" : "B"));
        else
            out.push_back(compareNumbers(t, q, ba.at(k), bb.at(k), std::abs(ba.at(k))));
    }
    const auto fa = fieldFilesByEvent(a), fb = fieldFilesByEvent(b);
    for (const auto& [event, fileA] : fa) {
        const std::string q = prefix + "fields." + event;
        if (!fb.count(event)) {
            out.push_back(missingQuantity(t, q, "A"));
            continue;
        }
        for (const VdbGridDifference& g : compareFieldFiles(fileA, fb.at(event))) {
            const std::string grid = q + "." + g.name;
            if (!g.inA || !g.inB) {
                out.push_back(missingQuantity(t, grid, g.inA ? "A" : "B"));
                continue;
            }
            out.push_back(compareNumbers(t, grid + ".integral", g.integralA, g.integralB,
                                         std::abs(g.integralA)));
            // Per-voxel norms relative to A's, judged against atol + rtol (scale 1).
            out.push_back(
                compareNumbers(t, grid + ".l2_difference", 0.0,
                               g.normA > 0.0 ? g.normDifference / g.normA : g.normDifference, 1.0,
                               "‖B − A‖₂ / ‖A‖₂ over the voxels"));
            out.push_back(compareNumbers(t, grid + ".max_difference", 0.0,
                                         g.maxA > 0.0 ? g.maxDifference / g.maxA : g.maxDifference,
                                         1.0, "max |B − A| / max |A|"));
        }
    }
    for (const auto& [event, fileB] : fb)
        if (!fa.count(event)) out.push_back(missingQuantity(t, prefix + "fields." + event, "B"));
}

enum class Kind { kRun, kSeries };

Kind kindOf(const std::string& dir) {
    if (fs::exists(dir + "/series_summary.json")) return Kind::kSeries;
    if (fs::exists(dir + "/summary.json")) return Kind::kRun;
    throw ConfigError("compare: " + dir +
                      " is neither a run directory (with summary.json) nor a series directory "
                      "(with series_summary.json); give the directory a finished `tabletsim run` "
                      "or `tabletsim series` wrote");
}

/// The tablets of a series directory: its subdirectories with a summary.json.
std::vector<std::string> tabletsOf(const std::string& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_directory() && fs::exists(e.path() / "summary.json"))
            names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

void compareSeries(const ToleranceTable& t, const std::string& a, const std::string& b,
                   const CompareOptions& options, Differences& out) {
    const nlohmann::json sa = readJson(a + "/series_summary.json"),
                         sb = readJson(b + "/series_summary.json");
    compareJson(t, "series_summary", &sa, &sb, out);
    if (fs::exists(a + "/series_table.csv") && fs::exists(b + "/series_table.csv")) {
        const std::vector<TableRow> ra = readNumericTable(a + "/series_table.csv"),
                                    rb = readNumericTable(b + "/series_table.csv");
        const std::size_t n = std::max(ra.size(), rb.size());
        for (std::size_t k = 0; k < n; ++k) {
            const std::string row = "series_table[" + std::to_string(k) + "].";
            if (k >= ra.size() || k >= rb.size()) {
                out.push_back(missingQuantity(t, "series_table[" + std::to_string(k) + "]",
                                              k < ra.size() ? "A" : "B"));
                continue;
            }
            for (const auto& [col, va] : ra[k]) {
                if (!rb[k].count(col)) {
                    out.push_back(missingQuantity(t, row + col, "A"));
                    continue;
                }
                out.push_back(compareNumbers(t, row + col, va, rb[k].at(col), std::abs(va)));
            }
        }
    }
    const std::vector<std::string> ta = tabletsOf(a), tb = tabletsOf(b);
    for (const std::string& tablet : ta) {
        if (std::find(tb.begin(), tb.end(), tablet) == tb.end()) {
            out.push_back(missingQuantity(t, tablet, "A"));
            continue;
        }
        compareRun(t, tablet + "/", a + "/" + tablet, b + "/" + tablet, options, out);
    }
    for (const std::string& tablet : tb)
        if (std::find(ta.begin(), ta.end(), tablet) == ta.end())
            out.push_back(missingQuantity(t, tablet, "B"));
}

}  // namespace

const std::vector<std::string>& describingQuantities() {
    static const std::vector<std::string> patterns = {
        "*summary.*wall_time_s",  "*summary.threads*",          "*summary.name",
        "*summary.fill_from",     "series_summary.ranks",       "series_summary.tablets_per_rank*",
        "series_summary.resumed", "series_summary.tablets_kept"};
    return patterns;
}

ToleranceTable defaultTolerances(const Tolerance& fallback) {
    ToleranceTable t(fallback);
    for (const std::string& p : describingQuantities()) t.add(p, {0.0, 0.0, true});
    return t;
}

ToleranceTable readToleranceFile(const std::string& path, const Tolerance& fallback) {
    ToleranceTable t = defaultTolerances(fallback);
    toml::table root;
    try {
        root = toml::parse_file(path);
    } catch (const toml::parse_error& e) {
        throw ConfigError(path + ": not a TOML tolerance file (" + std::string(e.description()) +
                          ", line " + std::to_string(e.source().begin.line) + ")");
    }
    for (const auto& [key, node] : root) {
        const std::string pattern(key.str());
        const toml::table* table = node.as_table();
        if (!table)
            throw ConfigError(path + ": `" + pattern +
                              "` is not a table; write each quantity (or pattern) as a table, "
                              "e.g. [\"" +
                              pattern + "\"] with rtol = 0.01");
        Tolerance tol = pattern == "default" ? fallback : Tolerance{};
        for (const auto& [field, value] : *table) {
            const std::string name(field.str());
            if (name == "ignore") {
                const auto b = value.value<bool>();
                if (!b)
                    throw ConfigError(path + ": [" + pattern +
                                      "] ignore is not a boolean; write ignore = true or "
                                      "ignore = false");
                tol.ignore = *b;
            } else if (name == "rtol" || name == "atol") {
                const auto v = value.value<double>();
                if (!v || !(*v >= 0.0) || !std::isfinite(*v))
                    throw ConfigError(path + ": [" + pattern + "] " + name + " = " +
                                      (v ? std::to_string(*v) : std::string("not a number")) +
                                      ": expected a number ≥ 0; e.g. " + name + " = 0.01");
                (name == "rtol" ? tol.rtol : tol.atol) = *v;
            } else {
                throw ConfigError(path + ": [" + pattern + "] has an unknown key `" + name +
                                  "`; expected rtol, atol or ignore");
            }
        }
        if (pattern == "default")
            t.setDefault(tol);
        else
            t.add(pattern, tol);
    }
    return t;
}

std::vector<Difference> compareResults(const std::string& dirA, const std::string& dirB,
                                       const ToleranceTable& tolerances,
                                       const CompareOptions& options) {
    const Kind ka = kindOf(dirA), kb = kindOf(dirB);
    if (ka != kb)
        throw ConfigError("compare: " + dirA + " is a " + (ka == Kind::kRun ? "run" : "series") +
                          " directory and " + dirB + " a " + (kb == Kind::kRun ? "run" : "series") +
                          " directory; compare two runs or two series (or a series' tablet "
                          "directory with a run)");
    Differences out;
    if (ka == Kind::kRun)
        compareRun(tolerances, "", dirA, dirB, options, out);
    else
        compareSeries(tolerances, dirA, dirB, options, out);
    return out;
}

}  // namespace tabletsim
