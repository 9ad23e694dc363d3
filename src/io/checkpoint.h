// io/checkpoint.h — checkpoint.h5: everything a run needs to continue bitwise where it stopped.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "scenario/die.h"
#include "state/state.h"

namespace tabletsim {

/// Where a run stands when it is checkpointed: a die run after its fill, in its compaction, at the
/// end of its cycle with the ejection and tests to come (kCycled), or done; a free run on its way
/// (kRunning) or done.
enum class RunPhase { kFilled, kCompressing, kDone, kRunning, kCycled };

/// One checkpoint: the state file of State (fill_state.h5 layout) plus the run's position in it.
struct Checkpoint {
    RunPhase phase = RunPhase::kFilled;
    std::string configToml;  ///< the resolved config the run uses
    State state;
    CompressionProgress progress;  ///< kCompressing: the cycle's loop variables
    CompressionReport report;      ///< kCompressing: the partial report, series rows included
    nlohmann::json summary;        ///< summary keys known so far (fill, run)
    nlohmann::json outputs;        ///< the writers' counters and indexes (frames, events, …)
    std::array<std::uint64_t, 4> rng{};  ///< the scenario's generator state
};

/// Writes checkpoint.h5 atomically (temp file + rename): an interrupted write leaves the previous
/// checkpoint intact. Throws IoError.
void writeCheckpoint(const std::string& path, const Checkpoint& c, const std::string& runName);

/// Reads a checkpoint; throws IoError naming the file and what is missing or inconsistent, never
/// returns a half-loaded one.
Checkpoint readCheckpoint(const std::string& path);

const char* phaseName(RunPhase p);

}  // namespace tabletsim
