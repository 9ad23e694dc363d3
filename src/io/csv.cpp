// io/csv.cpp — trajectories of the free scenario as CSV (one row per particle per output instant).
#include "io/csv.h"

#include <cstdio>
#include <filesystem>

#include "core/errors.h"

namespace tabletsim {

TrajectoryCsvWriter::TrajectoryCsvWriter(const std::string& path)
    : mPath(path), mTmpPath(path + ".tmp"), mOut(mTmpPath) {
    if (!mOut) throw IoError(path + ": cannot write; check permissions");
    mOut << "t,id,x,y,z,vx,vy,vz,wx,wy,wz\n";
}

void TrajectoryCsvWriter::write(const Frame& frame) {
    const ParticleStore& p = frame.state.particles;
    const std::vector<int> order = indexById(p);
    char line[512];
    for (int i : order) {
        if (i < 0) continue;
        std::snprintf(line, sizeof line,
                      "%.17g,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                      frame.state.time, p.id[i], p.position(0, i), p.position(1, i),
                      p.position(2, i), p.velocity(0, i), p.velocity(1, i), p.velocity(2, i),
                      p.angularVelocity(0, i), p.angularVelocity(1, i), p.angularVelocity(2, i));
        mOut << line;
    }
}

void TrajectoryCsvWriter::finish() {
    mOut.close();
    std::error_code ec;
    std::filesystem::rename(mTmpPath, mPath, ec);
    if (ec)
        throw IoError(mPath + ": cannot move the finished file into place (" + ec.message() + ")");
}

}  // namespace tabletsim
