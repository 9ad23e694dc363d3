// tests/support/golden.h — golden-file comparison: each quantity carries its own rtol/atol in the
// file, judged by the rule `tabletsim compare` uses (analysis/comparison.h).
#pragma once

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "analysis/comparison.h"

namespace tabletsim::testing {

/// The one comparison rule: |actual − expected| ≤ atol + rtol·|expected| (compareNumbers).
inline bool withinTolerance(double actual, double expected, double rtol, double atol) {
    ToleranceTable table({rtol, atol, false});
    return compareNumbers(table, "value", expected, actual, std::abs(expected)).passes();
}

/// A measured quantity and the tolerance it is held to when it becomes a golden value.
struct GoldenQuantity {
    std::string name;
    std::vector<double> values;
    double rtol = 0.0;
    double atol = 0.0;
};

/// Set TABLETSIM_REGENERATE_GOLDEN=1 to rewrite golden files from the current code (then review the
/// diff like code, as LAMMPS does with -g/-u).
inline bool regenerateGolden() {
    const char* v = std::getenv("TABLETSIM_REGENERATE_GOLDEN");
    return v && std::string(v) == "1";
}

/// Compares quantities against the golden file; returns one line per mismatch (empty = pass).
/// With regeneration on, writes the file instead (keeping the tolerances given here).
inline std::vector<std::string> compareGolden(const std::string& path,
                                              const std::vector<GoldenQuantity>& actual) {
    std::vector<std::string> problems;
    if (regenerateGolden()) {
        nlohmann::json j = nlohmann::json::object();
        for (const GoldenQuantity& q : actual)
            j[q.name] = {{"values", q.values}, {"rtol", q.rtol}, {"atol", q.atol}};
        std::ofstream(path) << j.dump(2) << "\n";
        return problems;
    }
    std::ifstream in(path);
    if (!in)
        return {path +
                ": missing golden file; run with TABLETSIM_REGENERATE_GOLDEN=1 to create it"};
    const nlohmann::json golden = nlohmann::json::parse(in);
    for (const GoldenQuantity& q : actual) {
        if (!golden.contains(q.name)) {
            problems.push_back(q.name + ": not in the golden file");
            continue;
        }
        const auto& g = golden[q.name];
        const std::vector<double> expected = g["values"].get<std::vector<double>>();
        const ToleranceTable table({g["rtol"].get<double>(), g["atol"].get<double>(), false});
        if (expected.size() != q.values.size()) {
            problems.push_back(q.name + ": " + std::to_string(q.values.size()) +
                               " values, golden has " + std::to_string(expected.size()));
            continue;
        }
        // A is the golden value, B the measured one, as `tabletsim compare GOLDEN NEW` reads.
        for (size_t i = 0; i < expected.size(); ++i) {
            const Difference d = compareNumbers(table, q.name + "[" + std::to_string(i) + "]",
                                                expected[i], q.values[i], std::abs(expected[i]));
            if (!d.passes()) problems.push_back(describeDifference(d));
        }
    }
    return problems;
}

}  // namespace tabletsim::testing
