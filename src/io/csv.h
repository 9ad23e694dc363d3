// io/csv.h — trajectories of the free scenario as CSV (one row per particle per output instant).
#pragma once

#include <string>

#include "io/output_file.h"
#include "scenario/frame.h"

namespace tabletsim {

/// Columns: t, id, x, y, z, vx, vy, vz, wx, wy, wz (SI units). Rows in id order.
class TrajectoryCsvWriter : public FrameSink {
  public:
    explicit TrajectoryCsvWriter(const std::string& path);
    void write(const Frame& frame) override;
    void finish() override;

  private:
    StreamedFile mOut;
};

}  // namespace tabletsim
