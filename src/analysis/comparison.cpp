// analysis/comparison.cpp — tolerance tables and the differences they judge.
#include "analysis/comparison.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace tabletsim {

bool matchesPattern(const std::string& pattern, const std::string& name) {
    // Iterative glob: on a mismatch after `*`, the star takes one more character.
    std::size_t p = 0, n = 0, star = std::string::npos, mark = 0;
    while (n < name.size()) {
        if (p < pattern.size() && (pattern[p] == '?' || pattern[p] == name[n])) {
            ++p;
            ++n;
        } else if (p < pattern.size() && pattern[p] == '*') {
            star = p++;
            mark = n;
        } else if (star != std::string::npos) {
            p = star + 1;
            n = ++mark;
        } else {
            return false;
        }
    }
    while (p < pattern.size() && pattern[p] == '*') ++p;
    return p == pattern.size();
}

const Tolerance& ToleranceTable::of(const std::string& name) const {
    const Tolerance* best = &mDefault;
    std::size_t bestLength = 0;
    bool exact = false;
    for (const auto& [pattern, t] : mRules) {
        if (!matchesPattern(pattern, name)) continue;
        const bool isExact = pattern == name;
        if ((isExact && !exact) || (isExact == exact && pattern.size() >= bestLength)) {
            best = &t;
            bestLength = pattern.size();
            exact = isExact;
        }
    }
    return *best;
}

double Difference::excess() const {
    if (note.empty() && std::isnan(a) && std::isnan(b)) return 0.0;  // (both null)
    if (!note.empty() && (std::isnan(a) || std::isnan(b)))
        return std::numeric_limits<double>::infinity();  // missing, or a text that differs
    const double gap = std::abs(b - a);
    if (gap == 0.0) return 0.0;
    const double allowance = tolerance.atol + tolerance.rtol * scale;
    return allowance > 0.0 ? gap / allowance : std::numeric_limits<double>::infinity();
}

Difference compareNumbers(const ToleranceTable& table, const std::string& quantity, double a,
                          double b, double scale, std::string note) {
    Difference d;
    d.quantity = quantity;
    d.a = a;
    d.b = b;
    d.scale = scale;
    d.tolerance = table.of(quantity);
    d.note = std::move(note);
    if (std::isnan(a) != std::isnan(b) && d.note.empty()) d.note = "a number on one side only";
    return d;
}

Difference compareTexts(const ToleranceTable& table, const std::string& quantity,
                        const std::string& a, const std::string& b) {
    Difference d;
    d.quantity = quantity;
    d.tolerance = table.of(quantity);
    if (a != b) {
        d.a = d.b = std::numeric_limits<double>::quiet_NaN();
        d.note = "\"" + a + "\" vs \"" + b + "\"";
    }
    return d;
}

Difference missingQuantity(const ToleranceTable& table, const std::string& quantity,
                           const std::string& presentIn) {
    Difference d;
    d.quantity = quantity;
    d.tolerance = table.of(quantity);
    d.a = d.b = std::numeric_limits<double>::quiet_NaN();
    d.note = "only in " + presentIn;
    return d;
}

std::string describeDifference(const Difference& d) {
    char text[512];
    std::snprintf(text, sizeof text, "%s: A %.9g, B %.9g (rtol %g, atol %g: excess %.3g)%s%s",
                  d.quantity.c_str(), d.a, d.b, d.tolerance.rtol, d.tolerance.atol, d.excess(),
                  d.note.empty() ? "" : "; ", d.note.c_str());
    return text;
}

std::string differenceTable(std::vector<Difference> differences, int rows) {
    std::stable_sort(differences.begin(), differences.end(),
                     [](const Difference& x, const Difference& y) {
                         const bool fx = !x.passes(), fy = !y.passes();
                         if (fx != fy) return fx;
                         const double ex = x.tolerance.ignore ? -1.0 : x.excess(),
                                      ey = y.tolerance.ignore ? -1.0 : y.excess();
                         if (ex != ey) return ex > ey;
                         // (ties, such as any difference under a zero tolerance: the larger
                         // relative difference first)
                         auto relative = [](const Difference& d) {
                             const double gap = std::abs(d.b - d.a);
                             return std::isnan(gap) ? std::numeric_limits<double>::infinity()
                                                    : gap / std::max(std::abs(d.a), 1e-300);
                         };
                         return relative(x) > relative(y);
                     });
    std::size_t width = 8;
    for (int k = 0; k < rows && k < static_cast<int>(differences.size()); ++k)
        width = std::max(width, differences[k].quantity.size());
    auto line = [](const char* format, auto... args) {
        char text[512];
        std::snprintf(text, sizeof text, format, args...);
        return std::string(text);
    };
    std::string out = line("%-*s %14s %14s %11s %9s %9s %8s  %s\n", static_cast<int>(width),
                           "quantity", "A", "B", "|B - A|", "rtol", "atol", "excess", "");
    int failing = 0, ignored = 0;
    for (const Difference& d : differences) {
        failing += !d.passes();
        ignored += d.tolerance.ignore;
    }
    for (int k = 0; k < rows && k < static_cast<int>(differences.size()); ++k) {
        const Difference& d = differences[k];
        const double ex = d.excess();
        const std::string verdict = d.tolerance.ignore ? "ignored" : d.passes() ? "ok" : "OUTSIDE";
        out +=
            line("%-*s %14.7g %14.7g %11.3g %9.3g %9.3g %8.3g  %s%s%s\n", static_cast<int>(width),
                 d.quantity.c_str(), d.a, d.b, std::abs(d.b - d.a), d.tolerance.rtol,
                 d.tolerance.atol, ex, verdict.c_str(), d.note.empty() ? "" : ": ", d.note.c_str());
    }
    out += line("%zu quantities compared, %d outside their tolerance, %d ignored\n",
                differences.size(), failing, ignored);
    return out;
}

}  // namespace tabletsim
