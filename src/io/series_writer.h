// io/series_writer.h — the compaction time series as series.csv (streamed) and series.h5.
#pragma once

#include <string>
#include <vector>

#include "io/output_file.h"
#include "scenario/die.h"

namespace tabletsim {

/// Streams rows to series.csv.partial (flushed per row, so a reader follows the run and an
/// interrupted run keeps what it had), renamed to series.csv at the end, and writes series.h5 at
/// the end. Columns in docs/outputs.md; forces both in N and press kN.
class SeriesWriter {
  public:
    SeriesWriter(const std::string& runDirectory, double forceScale, const std::string& runName);
    void add(const SeriesRow& row);
    /// Completes series.csv and writes series.h5 from the rows added. Throws IoError.
    void finish();

  private:
    std::string mDir, mRunName;
    double mForceScale;
    StreamedFile mCsv;
    std::vector<SeriesRow> mRows;
};

/// Reads series.h5 back (tests, reports): column name → values.
std::vector<std::pair<std::string, std::vector<double>>> readSeriesH5(const std::string& path);

}  // namespace tabletsim
