// io/after_cycle_tables.h — the tables the phases after the cycle leave: ejection.csv,
// breaking.csv and breaking_bonds.csv (docs/outputs.md).
#pragma once

#include <string>
#include <vector>

#include "scenario/after_cycle.h"

namespace tabletsim {

/// ejection.csv: the lower punch's position and force and the die wall's forces along the stroke,
/// simulated and press-equivalent (simulated / forceScale).
void writeEjectionTable(const std::string& path, const EjectionReport& report, double forceScale);

/// breaking.csv: each test's rows (orientation, time, platen travel, force simulated and
/// press-equivalent, bonds).
void writeBreakingTable(const std::string& path, const std::vector<BreakingTest>& tests,
                        double forceScale);

/// breaking_bonds.csv: the bonds each test broke (orientation, time, ids, midpoint in the test's
/// frame, F_BMax).
void writeTestBrokenBonds(const std::string& path, const std::vector<BreakingTest>& tests);

}  // namespace tabletsim
