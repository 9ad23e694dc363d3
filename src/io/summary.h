// io/summary.h — summary.json's schema: the keys of a run's header, its fill, its compaction, the
// compaction analysis, the ejection and the breaking tests (docs/outputs.md).
#pragma once

#include <nlohmann/json.hpp>

#include "analysis/compaction.h"
#include "scenario/after_cycle.h"
#include "scenario/die.h"
#include "scenario/run_config.h"

namespace tabletsim {

/// name, seed, threads, scenario, unloading.
nlohmann::json runSummary(const RunConfig& config, int threads);

/// The fill's keys: particles, bed height, packing fractions, coordination, its time and steps.
nlohmann::json fillSummary(const FillReport& report);

/// The compaction's keys: punch forces (simulated and press-equivalent), bonds, S_t, its time and
/// steps.
nlohmann::json compressionSummary(const CompressionReport& report, double forceScale);

/// The compaction analysis' keys: Heckel, Kawakita, works, elastic recovery, transmission, bonds.
nlohmann::json compactionAnalysisSummary(const CompactionAnalysis& analysis);

/// The ejection's and relaxation's keys: the peak ejection force (press-equivalent and
/// simulated), the ejected tablet's thickness, diameter and recoveries, bonds lost.
nlohmann::json ejectionSummary(const AfterCycleReport& report, const RunConfig& config,
                               double forceScale);

/// The breaking tests' keys: the breaking force (press-equivalent, mean and sd over the
/// orientations), σ_t (Eq. 7), bonds broken, fragments, and each test.
nlohmann::json breakingSummary(const AfterCycleReport& report, double forceScale);

}  // namespace tabletsim
