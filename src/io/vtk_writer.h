// io/vtk_writer.h — particle and wall frames as VTK PolyData (.vtp) with .pvd time-series indexes.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "scenario/frame.h"

namespace tabletsim {

/// (time, file relative to the index) of each frame of a time series.
using PvdEntries = std::vector<std::pair<double, std::string>>;

/// A .pvd collection written next to its frames with relative paths; rewritten (atomically) after
/// each frame so an interrupted run still opens in ParaView.
class PvdIndex {
  public:
    PvdIndex(std::string directory, std::string name);
    void add(double time, const std::string& relativeFile);
    void write() const;
    const PvdEntries& entries() const { return mEntries; }
    /// Replaces the entries (a resumed run continues the index it had at its checkpoint).
    void setEntries(PvdEntries entries) {
        mEntries = std::move(entries);
        write();
    }

  private:
    std::string mDirectory, mName;
    PvdEntries mEntries;
};

/// What every frame file records besides its arrays (field data).
struct FrameFileInfo {
    std::string runName;
    double forceScale = 0.001;  ///< simulated / press force (docs/model.md §7) [-]
};

/// Writes particles/, bonds/, walls/ and contacts/ frames (_NNNNNN.vtp) and, while the die is in
/// place, punch_pressure/ images (_NNNNNN.vti) for every frame, with a .pvd index of each
/// (docs/outputs.md lists the arrays), and events.json: the time and frame number of each event
/// (end_of_fill, max_compression, …) for scripts.
class VtkFrameWriter : public FrameSink {
  public:
    VtkFrameWriter(std::string runDirectory, FrameFileInfo info);
    void write(const Frame& frame) override;
    bool wantsContacts() const override { return true; }
    int framesWritten() const { return mFrame; }
    /// Wall time spent writing frames so far [s].
    double seconds() const { return mSeconds; }
    /// Counters and indexes, for a checkpoint; restore() continues from them (rewriting the
    /// indexes, so frames written after the checkpoint are dropped from them and rewritten).
    nlohmann::json save() const;
    void restore(const nlohmann::json& saved);

  private:
    struct Event {
        std::string name;
        double time;
        int frame;
    };
    void writeEventIndex() const;

    std::string mDir;
    FrameFileInfo mInfo;
    std::vector<Event> mEvents;  ///< written to events.json: event, time, frame number
    PvdIndex mParticles, mBonds, mWalls, mContacts;
    PvdIndex mPunchPressure;  ///< only frames with the die in place
    int mFrame = 0;
    std::size_t mBrokenSeen = 0;  ///< broken-bond log entries drawn up to the last frame
    std::size_t mBrokenFrom = 0;  ///< first log entry of the last frame's interval
    double mSeconds = 0.0;
};

/// Writes one particle frame (points with arrays) to path.
void writeParticlesVtp(const std::string& path, const Frame& frame, const FrameFileInfo& info);
/// Writes the live bonds as line cells between the two centres, and the bonds broken since the
/// previous frame flagged broken = 1 (docs/outputs.md lists the arrays).
void writeBondsVtp(const std::string& path, const Frame& frame, const FrameFileInfo& info,
                   const std::vector<BrokenBond>& brokenSinceLastFrame);
/// Writes the contact-force network: one line per contact (centre to centre, or centre to the
/// contact point on a wall) with its normal and tangential force.
void writeContactsVtp(const std::string& path, const Frame& frame, const FrameFileInfo& info);
/// Writes the punch faces' pressure as an image over the die's face (a map per punch) with each
/// punch's ring profile as field data; writes nothing and returns false without the die.
bool writePunchPressureVti(const std::string& path, const Frame& frame, const FrameFileInfo& info);
/// Integer code of a phase in the particles' "phase" array: fill 0, compress 1, free 2, else −1.
int phaseCode(const std::string& phase);
/// Writes the walls (die cylinder surface, punch discs) at their current positions to path.
void writeWallsVtp(const std::string& path, const Frame& frame, const FrameFileInfo& info);

}  // namespace tabletsim
