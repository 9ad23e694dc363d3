// io/press_data.h — a press's measurements read and checked for calibration: max force against
// thickness, and force against punch position (docs/calibration.md).
#pragma once

#include <string>

#include "scenario/calibration.h"

namespace tabletsim {

/// A max-force table: columns thickness_mm and max_force_kN, one tablet (or mean) per row.
CalibrationData readMaxForceTable(const std::string& path);

/// A press curve: columns punch_position_mm (the punch separation) and upper_force_kN, optionally
/// lower_force_kN and tablet; rows in time order, one tablet after another. Loading and unloading
/// are told apart by the direction of travel (before and after the tablet's smallest position).
/// Every tablet must reach `hMin` [m], the config's compression.min_separation. ConfigError naming
/// the column, the line and a fix for anything else.
CalibrationData readPressCurve(const std::string& path, double hMin);

}  // namespace tabletsim
