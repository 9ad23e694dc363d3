// io/series_table.cpp — series_table.csv and series_table.md from the tablets' summaries.
#include "io/series_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "analysis/statistics.h"
#include "io/output_file.h"
#include "io/tables.h"

namespace tabletsim {

namespace {

std::string pm(double mean, double sd, int digits) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f ± %.*f", digits, mean, digits, sd);
    return buf;
}

std::string thicknessMm(double h) {
    char text[16];
    std::snprintf(text, sizeof text, "%.2f", 1e3 * h);
    return text;
}

/// The paper's and the press's values at a thickness, as the Markdown row's last five cells.
std::string referenceCells(const std::vector<TableRow>& paper,
                           const std::vector<TableRow>& measured, double h) {
    std::ostringstream md;
    if (const TableRow* p = rowAtThickness(paper, 1e3 * h))
        md << pm(p->at("max_force_rel"), p->at("max_force_rel_sd"), 2) << " | "
           << pm(p->at("bonds"), p->at("bonds_sd"), 0) << " | "
           << pm(p->at("strength_rel"), p->at("strength_rel_sd"), 1) << " | ";
    else
        md << " | | | ";
    if (const TableRow* m = rowAtThickness(measured, 1e3 * h))
        md << pm(m->at("max_force_kN"), m->at("max_force_sd_kN"), 2) << " | "
           << pm(m->at("strength_rel"), m->at("strength_rel_sd"), 1) << " |\n";
    else
        md << " | |\n";
    return md.str();
}

/// Each diametral test's press-equivalent breaking force and σ_t of the tablets at thickness h,
/// over packings and orientations (docs/model.md §13).
struct BreakingSample {
    std::vector<double> force, strength;  ///< [N], [MPa]
    int tests = 0, broke = 0;
};
BreakingSample breakingAt(const std::vector<SeriesTablet>& tablets, double h) {
    BreakingSample b;
    for (const SeriesTablet& t : tablets) {
        if (t.thickness != h || !t.summary.contains("breaking_tests")) continue;
        for (const nlohmann::json& test : t.summary["breaking_tests"]) {
            b.force.push_back(test["breaking_force_N"].get<double>());
            b.strength.push_back(test["tensile_strength_MPa"].get<double>());
            ++b.tests;
            b.broke += test["broke"].get<bool>() ? 1 : 0;
        }
    }
    return b;
}

/// The Markdown table of the breaking tests beside Table I's measured breaking forces.
std::string breakingCells(const std::vector<SeriesTablet>& tablets,
                          const std::vector<TableRow>& measured,
                          const std::vector<double>& thicknesses) {
    std::ostringstream md;
    md << "\n| thickness mm | breaking F N | σ_t MPa | tests broken | measured breaking F N |\n"
          "|---|---|---|---|---|\n";
    for (double h : thicknesses) {
        const BreakingSample b = breakingAt(tablets, h);
        const MeanSd f = meanSd(b.force), st = meanSd(b.strength);
        md << "| " << thicknessMm(h) << " | " << pm(f.mean, f.sd, 1) << " | "
           << pm(st.mean, st.sd, 3) << " | " << b.broke << " of " << b.tests << " | ";
        const TableRow* m = rowAtThickness(measured, 1e3 * h);
        if (m && m->count("breaking_force_N"))
            md << pm(m->at("breaking_force_N"), m->at("breaking_force_sd_N"), 0);
        md << " |\n";
    }
    md << "\nBreaking force: press-equivalent peak platen force of each diametral test, mean ± sd "
          "over packings and orientations.\n";
    return md.str();
}

}  // namespace

std::string writeSeriesTable(const std::string& dir, const RunConfig& base,
                             const std::vector<SeriesTablet>& tablets, double wallTime,
                             int runsAtATime) {
    std::vector<double> allStrength;
    for (const SeriesTablet& t : tablets) allStrength.push_back(t.summary["S_t"].get<double>());
    const std::vector<double> scaled = scaledToMean10(allStrength);
    const std::vector<TableRow> paper = readNumericTable(base.series.paperTable);
    const std::vector<TableRow> measured = readNumericTable(base.series.measuredTable);
    std::ostringstream csv;
    csv << "thickness_mm,n,max_force_kN,max_force_sd_kN,bonds,bonds_sd,S_t_N,S_t_sd_N,S_t_rel,S_t_"
           "rel_sd,heckel_yield_pressure_MPa,heckel_yield_pressure_sd_MPa,plasticity,"
           "plasticity_sd"
        << (base.breakingTest.enabled
                ? ",breaking_force_N,breaking_force_sd_N,tensile_strength_MPa,"
                  "tensile_strength_sd_MPa,tests,tests_broken"
                : "")
        << "\n";
    std::ostringstream md;
    md << "# " << base.name << ": " << base.series.seeds.size() << " packings × "
       << base.series.thicknesses.size()
       << " thicknesses\n\nMean ± sd over packings. Force: max upper punch force, press-equivalent "
       << "(simulated / force_scale = " << base.output.forceScale
       << "). S_t (rel.): scaled so the series mean is 10.\n\n"
       << "| thickness mm | max F kN | bonds | S_t N | S_t (rel.) | paper max F | paper bonds | "
          "paper S_t (rel.) | measured max F kN | measured strength (rel.) |\n"
       << "|---|---|---|---|---|---|---|---|---|---|\n";
    std::vector<double> thicknesses = base.series.thicknesses;
    std::sort(thicknesses.rbegin(), thicknesses.rend());
    std::ostringstream analysis;  // compaction analysis per thickness (docs/model.md §9)
    analysis << "\n| thickness mm | Heckel P_y MPa | plasticity |\n|---|---|---|\n";
    for (double h : thicknesses) {
        std::vector<double> force, bonds, strength, rel, yield, plasticity;
        for (size_t j = 0; j < tablets.size(); ++j) {
            if (tablets[j].thickness != h) continue;
            const nlohmann::json& s = tablets[j].summary;
            yield.push_back(s.value("heckel_yield_pressure_MPa", 0.0));
            plasticity.push_back(s.value("plasticity", 0.0));
            force.push_back(s["max_upper_force_press_kN"].get<double>());
            bonds.push_back(s["bonds_final"].get<double>());
            strength.push_back(s["S_t"].get<double>());
            rel.push_back(scaled[j]);
        }
        const MeanSd f = meanSd(force), b = meanSd(bonds), st = meanSd(strength), sr = meanSd(rel);
        const MeanSd py = meanSd(yield), pl = meanSd(plasticity);
        csv << 1e3 * h << "," << f.n << "," << f.mean << "," << f.sd << "," << b.mean << "," << b.sd
            << "," << st.mean << "," << st.sd << "," << sr.mean << "," << sr.sd << "," << py.mean
            << "," << py.sd << "," << pl.mean << "," << pl.sd;
        if (base.breakingTest.enabled) {
            const BreakingSample bs = breakingAt(tablets, h);
            const MeanSd bf = meanSd(bs.force), bt = meanSd(bs.strength);
            csv << "," << bf.mean << "," << bf.sd << "," << bt.mean << "," << bt.sd << ","
                << bs.tests << "," << bs.broke;
        }
        csv << "\n";
        analysis << "| " << thicknessMm(h) << " | " << pm(py.mean, py.sd, 0) << " | "
                 << pm(pl.mean, pl.sd, 3) << " |\n";
        md << "| " << thicknessMm(h) << " | " << pm(f.mean, f.sd, 2) << " | " << pm(b.mean, b.sd, 0)
           << " | " << pm(st.mean, st.sd, 4) << " | " << pm(sr.mean, sr.sd, 1) << " | "
           << referenceCells(paper, measured, h);
    }
    md << analysis.str();
    if (base.breakingTest.enabled) md << breakingCells(tablets, measured, thicknesses);
    md << "\nWall time of the series: " << std::lround(wallTime) << " s with " << runsAtATime
       << " runs at a time.\n";
    writeFileAtomically(dir + "/series_table.csv", csv.str());
    writeFileAtomically(dir + "/series_table.md", md.str());
    return md.str();
}

}  // namespace tabletsim
