// io/csv.cpp — trajectories of the free scenario as CSV (one row per particle per output instant).
#include "io/csv.h"

#include <cstdio>

namespace tabletsim {

TrajectoryCsvWriter::TrajectoryCsvWriter(const std::string& path, long long keptBytes)
    : mOut(path, keptBytes) {
    if (keptBytes < 0) mOut.append("t,id,x,y,z,vx,vy,vz,wx,wy,wz\n");
}

long long TrajectoryCsvWriter::flushedSize() {
    mOut.flush();
    return mOut.size();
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
        mOut.append(line);
    }
}

void TrajectoryCsvWriter::finish() {
    mOut.commit();
}

}  // namespace tabletsim
