// io/field_writer.h — field frames: OpenVDB grids, (r, h) maps as .vti and .csv, and their indexes.
#pragma once

#include <string>

#include "analysis/fields.h"
#include "io/vtk_writer.h"
#include "scenario/frame.h"

namespace tabletsim {

/// Writes the (r, h) map as VTK ImageData mirrored about the axis (x from −R to R, y = h, like the
/// paper's Fig. 9), one point array per map.
void writeRhMapVti(const std::string& path, const RhMap& map, double time,
                   const FrameFileInfo& info);

/// Writes the (r, h) map as CSV: r_m, h_m, then one column per map (r ≥ 0 only).
void writeRhMapCsv(const std::string& path, const RhMap& map);

/// Writes fields/bond_strength_NNNNNN.vdb and fields/rh_map_NNNNNN.{vti,csv} at every event frame
/// and every `interval` of simulated time (0 = events only), with rh_maps.pvd and
/// fields.vdbseries (ParaView's JSON file-series format, read by viz/plugins) as indexes. Only
/// for die runs: it reads the die, lower and upper punch from State::walls.
class FieldFrameWriter : public FrameSink {
  public:
    FieldFrameWriter(std::string runDirectory, FrameFileInfo info, FieldSettings settings,
                     double interval);
    void write(const Frame& frame) override;
    int framesWritten() const { return mFrame; }
    /// Wall time spent computing and writing fields so far [s].
    double seconds() const { return mSeconds; }
    /// Counters and indexes, for a checkpoint (see VtkFrameWriter::save).
    nlohmann::json save() const;
    void restore(const nlohmann::json& saved);

  private:
    void writeSeriesIndex() const;

    std::string mDir;
    FrameFileInfo mInfo;
    FieldSettings mSettings;
    double mInterval, mNext = 0.0;
    PvdIndex mMaps;
    PvdEntries mVdbFiles;
    int mFrame = 0;
    double mSeconds = 0.0;
    std::string mLastEvents;  ///< the events of the last field frame, comma-separated
};

}  // namespace tabletsim
