// io/press_data.cpp — a press's measurements read and checked for calibration.
#include "io/press_data.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/errors.h"
#include "io/tables.h"
#include "scenario/config_keys.h"

namespace tabletsim {

namespace {

std::string joined(const std::vector<std::string>& names) {
    std::string s;
    for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
    return s.empty() ? "none" : s;
}

}  // namespace

CalibrationData readMaxForceTable(const std::string& path) {
    const NumericTable table = readNumericTableWithLines(path);
    CalibrationData data;
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
        const TableRow& row = table.rows[i];
        if (!row.count("thickness_mm") || !row.count("max_force_kN"))
            throw ConfigError(path + ": line " + std::to_string(table.lines[i]) +
                              ": needs columns thickness_mm and max_force_kN (e.g. "
                              "examples/paper/table1_measured.csv)");
        const double h = row.at("thickness_mm"), f = row.at("max_force_kN");
        if (!(h > 0.0) || !std::isfinite(h) || !(f > 0.0) || !std::isfinite(f))
            throw ConfigError(path + ": line " + std::to_string(table.lines[i]) +
                              ": thickness_mm = " + messageNumber(h) + ", max_force_kN = " +
                              messageNumber(f) + ": expected positive numbers (mm, kN)");
        data.maxForces.push_back({1e-3 * h, 1e3 * f});
    }
    if (data.maxForces.size() < 2)
        throw ConfigError(path +
                          ": fewer than 2 measured tablets (needs columns thickness_mm and "
                          "max_force_kN); the fit needs at least 2 thicknesses");
    return data;
}

CalibrationData readPressCurve(const std::string& path, double hMin) {
    const NumericTable table = readNumericTableWithLines(path);
    auto has = [&](const char* c) {
        return std::find(table.columns.begin(), table.columns.end(), c) != table.columns.end();
    };
    if (!has("punch_position_mm") || !has("upper_force_kN"))
        throw ConfigError(path + ": needs columns punch_position_mm and upper_force_kN (found: " +
                          joined(table.columns) +
                          "); export the press record with the punch separation in mm and the "
                          "upper punch force in kN (optionally lower_force_kN and tablet)");
    CalibrationData data;
    data.curveHasLower = has("lower_force_kN");
    const bool tablets = has("tablet");
    const double hMinMm = 1e3 * hMin;
    auto where = [&](std::size_t i) { return path + ": line " + std::to_string(table.lines[i]); };
    std::vector<int> seen;
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
        const TableRow& row = table.rows[i];
        auto value = [&](const char* column) {
            if (!row.count(column))
                throw ConfigError(where(i) + ": no value in column " + column +
                                  "; every row needs one");
            const double v = row.at(column);
            if (!std::isfinite(v))
                throw ConfigError(where(i) + ": " + column + " = " + messageNumber(v) +
                                  ": expected a finite number; remove the row or fill it in");
            return v;
        };
        CurvePoint p;
        p.row = table.lines[i];
        p.position = value("punch_position_mm");
        p.upperForce = value("upper_force_kN");
        if (data.curveHasLower) p.lowerForce = value("lower_force_kN");
        if (tablets) {
            const double t = value("tablet");
            if (t != std::floor(t))
                throw ConfigError(where(i) + ": tablet = " + messageNumber(t) +
                                  ": expected a whole number naming the tablet");
            p.tablet = static_cast<int>(t);
        }
        if (p.position <= 0.0)
            throw ConfigError(where(i) + ": punch_position_mm = " + messageNumber(p.position) +
                              ": the punch separation is positive (mm)");
        if (seen.empty() || seen.back() != p.tablet) {
            if (std::find(seen.begin(), seen.end(), p.tablet) != seen.end())
                throw ConfigError(where(i) + ": tablet " + std::to_string(p.tablet) +
                                  " again after other tablets; give each tablet's rows together, "
                                  "in time order");
            seen.push_back(p.tablet);
        }
        p.position *= 1e-3;
        p.upperForce *= 1e3;
        p.lowerForce *= 1e3;
        data.curve.push_back(p);
    }
    if (data.curve.empty())
        throw ConfigError(path +
                          ": no data rows below the header; give the press record, one "
                          "row per sample");
    // Units: a separation in metres read as millimetres is a thousand times too small.
    double largest = 0.0;
    for (const CurvePoint& p : data.curve) largest = std::max(largest, p.position);
    if (1e3 * largest < 0.05 * hMinMm)
        throw ConfigError(path + ": column punch_position_mm: the largest value is " +
                          messageNumber(1e3 * largest) + ", far below the config's h_min of " +
                          messageNumber(hMinMm) +
                          " mm: metres given as millimetres? Multiply the column by 1000");
    for (const char* column : {"upper_force_kN", "lower_force_kN"}) {
        const bool upper = column[0] == 'u';
        if (!upper && !data.curveHasLower) continue;
        double most = 0.0, least = 0.0;
        std::size_t leastAt = 0;
        for (std::size_t i = 0; i < data.curve.size(); ++i) {
            const double f = upper ? data.curve[i].upperForce : data.curve[i].lowerForce;
            most = std::max(most, f);
            if (f < least) least = f, leastAt = i;
        }
        if (most <= 0.0 && least < 0.0)
            throw ConfigError(path + ": column " + column + ": every force is ≤ 0 (" +
                              messageNumber(1e-3 * least) + " at line " +
                              std::to_string(table.lines[leastAt]) +
                              "): compression is positive here; flip the column's sign");
        if (least < -0.02 * most)
            throw ConfigError(where(leastAt) + ": " + column + " = " + messageNumber(1e-3 * least) +
                              " against a maximum of " + messageNumber(1e-3 * most) +
                              " kN: compression is positive, so this is a sign error or a "
                              "tensile spike; fix its sign or remove the row");
        if (upper && most <= 0.0)
            throw ConfigError(path +
                              ": column upper_force_kN: no force above 0; the curve must "
                              "load the tablet");
    }
    // Branches, tablet by tablet: loading down to the smallest separation, unloading after it.
    const double jitter = 1e-3 * hMin, reach = std::max(5e-6, 5e-3 * hMin);
    for (std::size_t begin = 0; begin < data.curve.size();) {
        std::size_t end = begin;
        while (end < data.curve.size() && data.curve[end].tablet == data.curve[begin].tablet) ++end;
        std::size_t turn = begin;
        for (std::size_t i = begin; i < end; ++i)
            if (data.curve[i].position < data.curve[turn].position) turn = i;
        const std::string tablet =
            tablets ? "tablet " + std::to_string(data.curve[begin].tablet) : "the curve";
        const double smallest = data.curve[turn].position;
        const std::string at = " (line " + std::to_string(data.curve[turn].row) + ")";
        if (smallest > hMin + reach)
            throw ConfigError(path + ": " + tablet +
                              " never reaches the config's h_min: its "
                              "smallest punch_position_mm is " +
                              messageNumber(1e3 * smallest) + at +
                              ", compression.min_separation is " + messageNumber(hMinMm) +
                              " mm; set [compression] min_separation = " + messageNumber(smallest) +
                              " in the config, or give the curve down to " + messageNumber(hMinMm) +
                              " mm");
        if (smallest < hMin - reach)
            throw ConfigError(path + ": " + tablet +
                              " goes below the config's h_min: its "
                              "smallest punch_position_mm is " +
                              messageNumber(1e3 * smallest) + at +
                              ", compression.min_separation is " + messageNumber(hMinMm) +
                              " mm (the simulation stops there); set [compression] "
                              "min_separation = " +
                              messageNumber(smallest) + " in the config");
        for (std::size_t i = begin + 1; i < end; ++i) {
            CurvePoint& p = data.curve[i];
            const double before = data.curve[i - 1].position;
            p.branch = i <= turn ? Branch::kLoading : Branch::kUnloading;
            const bool wrongWay = p.branch == Branch::kLoading ? p.position > before + jitter
                                                               : p.position < before - jitter;
            if (wrongWay)
                throw ConfigError(
                    path + ": line " + std::to_string(p.row) + ": punch_position_mm " +
                    (p.branch == Branch::kLoading ? "rises" : "falls") + " from " +
                    messageNumber(1e3 * before) + " to " + messageNumber(1e3 * p.position) + " " +
                    (p.branch == Branch::kLoading ? "before" : "after") + " " + tablet +
                    "'s smallest position" + at +
                    ": positions must fall while loading and rise while unloading; sort the "
                    "rows by time, or give each stroke its own tablet number");
        }
        double maxForce = 0.0;
        int loadingRows = 0;
        for (std::size_t i = begin; i < end; ++i)
            maxForce = std::max(maxForce, data.curve[i].upperForce);
        for (std::size_t i = begin; i <= turn; ++i)
            if (data.curve[i].upperForce >= 0.05 * maxForce) ++loadingRows;
        if (loadingRows < 3)
            throw ConfigError(path + ": " + tablet + " has " + std::to_string(loadingRows) +
                              " loading rows above 5 % of its max force; the fit needs at least "
                              "3: give the record of the whole stroke");
        begin = end;
    }
    return data;
}

}  // namespace tabletsim
