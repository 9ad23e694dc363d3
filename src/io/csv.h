// io/csv.h — trajectories of the free scenario as CSV (one row per particle per output instant).
#pragma once

#include <string>

#include "io/output_file.h"
#include "scenario/frame.h"

namespace tabletsim {

/// Columns: t, id, x, y, z, vx, vy, vz, wx, wy, wz (SI units). Rows in id order.
class TrajectoryCsvWriter : public FrameSink {
  public:
    /// A new file; or, with keptBytes ≥ 0, the partial file of a checkpointed run continued.
    explicit TrajectoryCsvWriter(const std::string& path, long long keptBytes = -1);
    void write(const Frame& frame) override;
    void finish() override;
    /// Hands the rows so far to the system and returns the file's size (for a checkpoint).
    long long flushedSize();

  private:
    StreamedFile mOut;
};

}  // namespace tabletsim
