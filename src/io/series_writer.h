// io/series_writer.h — the compaction time series as series.csv (streamed) and series.h5.
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "scenario/die.h"

namespace tabletsim {

/// Streams rows to series.csv (flushed per row, so an interrupted run keeps what it had) and
/// writes series.h5 at the end. Columns in docs/outputs.md; forces both in N and press kN.
class SeriesWriter {
  public:
    SeriesWriter(const std::string& runDirectory, double forceScale, const std::string& runName);
    void add(const SeriesRow& row);
    /// Writes series.h5 from the rows added, atomically. Throws IoError.
    void finish();

  private:
    std::string mDir, mRunName;
    double mForceScale;
    std::ofstream mCsv;
    std::vector<SeriesRow> mRows;
};

/// Reads series.h5 back (tests, reports): column name → values.
std::vector<std::pair<std::string, std::vector<double>>> readSeriesH5(const std::string& path);

}  // namespace tabletsim
