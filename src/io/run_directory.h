// io/run_directory.h — the run directory: creation rules, atomic file writes, summary.json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace tabletsim {

/// Writes text to path via a temporary file and a rename, so a crash never leaves a truncated
/// file that looks complete. Throws IoError.
void writeFileAtomically(const std::string& path, const std::string& text);

/// The whole of a text file (IoError when it cannot be read).
std::string readTextFile(const std::string& path);

/// Creates the run directory. A non-empty directory is refused (IoError naming it and the fix)
/// unless overwrite is set, in which case only tabletsim's own outputs in it are replaced.
void prepareRunDirectory(const std::string& dir, bool overwrite);

/// Writes summary.json (keys in docs/outputs.md), pretty-printed.
void writeSummary(const std::string& dir, const nlohmann::json& summary);

}  // namespace tabletsim
