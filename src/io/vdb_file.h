// io/vdb_file.h — coarse-grained fields to and from OpenVDB files (FloatGrids with units and run
// metadata). The only place OpenVDB is included.
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "analysis/fields.h"

namespace tabletsim {

/// What a field file says about where it came from (stored as file metadata).
struct FieldFileInfo {
    std::string runName;
    double time = 0.0;  ///< simulated time [s]
    std::string phase, event;
};

/// One grid as read back from a .vdb file.
struct VdbGridSummary {
    std::string name, units, quantity, kernel;  ///< the name and the metadata describing it
    double voxelSize = 0.0;                     ///< [m]
    long long activeVoxels = 0;                 ///< voxels stored
    double integral = 0.0;                      ///< Σ value · voxel volume [unit · m³]
    double maxValue = 0.0;
    std::array<int, 3> indexMin{}, indexMax{};  ///< active bounding box in index space
};

struct VdbFileSummary {
    std::map<std::string, std::string> metadata;  ///< file metadata, every value as text
    std::vector<VdbGridSummary> grids;
};

/// Writes the fields of f as FloatGrids named bond_strength_density, bond_density,
/// mean_bond_strength, solid_fraction and, where f has a tablet region, tablet_mask (fog volumes,
/// background 0, only non-zero voxels stored; a linear transform of the voxel size, index (0,0,0)
/// at the world origin; each grid's metadata `units`, `quantity` and `kernel`) via a temporary
/// file. Throws IoError.
void writeFieldsVdb(const std::string& path, const BondFields& f, const FieldFileInfo& info);

/// One grid of two field files compared voxel by voxel, over the union of their voxels (the
/// grids of a run share index space: io/vdb_file.cpp).
struct VdbGridDifference {
    std::string name;
    double integralA = 0.0, integralB = 0.0;  ///< Σ value · voxel volume [unit · m³]
    double normA = 0.0;                       ///< ‖A‖₂ over the voxels
    double normDifference = 0.0;              ///< ‖B − A‖₂
    double maxA = 0.0;                        ///< max |A|
    double maxDifference = 0.0;               ///< max |B − A|
    bool inA = true, inB = true;              ///< whether each file has the grid
};

/// The grids of two field files compared (a grid only one file has is listed with in… false).
/// Throws IoError naming a file that is missing or not a complete OpenVDB file.
std::vector<VdbGridDifference> compareFieldFiles(const std::string& pathA,
                                                 const std::string& pathB);

/// Reads a field file back (for tests and tools). Throws IoError naming the file when it is
/// missing, truncated or not OpenVDB.
VdbFileSummary readFieldsVdb(const std::string& path);

}  // namespace tabletsim
