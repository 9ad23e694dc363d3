// io/series_table.h — the table of a series (series_table.csv and .md): per thickness, the mean ±
// sd over packings beside the paper's simulated and measured tables.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scenario/run_config.h"

namespace tabletsim {

/// One tablet of a series: its packing, its thickness and its summary.json.
struct SeriesTablet {
    std::uint64_t seed = 0;
    double thickness = 0.0;  ///< h_min [m]
    nlohmann::json summary;
};

/// Writes series_table.csv and series_table.md into dir: per thickness (thickest first) the max
/// force (press-equivalent), bonds, S_t and S_t scaled so the series mean is 10, Heckel P_y and
/// the plasticity, each mean ± sd over packings, beside the config's paper and measured tables.
/// Returns the Markdown.
std::string writeSeriesTable(const std::string& dir, const RunConfig& base,
                             const std::vector<SeriesTablet>& tablets, double wallTime,
                             int runsAtATime);

}  // namespace tabletsim
