// io/run_directory.h — the run directory: where it is, who writes it, which files in it are
// tabletsim's, and summary.json.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "io/output_file.h"

namespace tabletsim {

/// The directory a path names once `.`, `..` and symbolic links are resolved (so that
/// `RUN/new/..` is RUN). ConfigError naming `what` (e.g. "--out") for an empty path, one with
/// a NUL, a name longer than the system allows, or a path that would not fit.
std::string resolveRunDirectory(const std::string& given, const std::string& what);

/// The directory a command writes: `out` (--out) resolved when given, else `fallback` (the
/// default under runs/, named by the config's name).
std::string outputDirectory(const std::string& out, const std::string& fallback);

/// How a run directory is opened.
enum class DirectoryUse {
    kNew,        ///< absent or empty, else refused
    kOverwrite,  ///< the files its manifest lists are removed first; anything else stays
    kContinue,   ///< kept as it is (resume)
    kJoin,       ///< written beside the process that holds the lock (another MPI rank of a series):
                 ///< files recorded in the manifest, no lock taken, nothing checked
};

/// While it lives, this process is the directory's only writer: it holds an exclusive lock on
/// DIR/.tabletsim.lock (which names its pid), and every file written under DIR through
/// writeFileAtomically or StreamedFile is listed in DIR/.tabletsim_manifest, so that --overwrite
/// removes only tabletsim's own files. Throws IoError when another process holds the lock, and
/// for kNew when the directory is not empty.
class RunDirectory {
  public:
    RunDirectory(const std::string& dir, DirectoryUse use);
    ~RunDirectory();
    RunDirectory(const RunDirectory&) = delete;
    RunDirectory& operator=(const RunDirectory&) = delete;
    const std::string& path() const { return mDir; }

  private:
    std::string mDir;
    int mLockFd = -1;
};

/// Adds a finished file to the manifest of the open run directory that holds it (none: nothing).
void recordInManifest(const std::string& path);

/// Writes summary.json (keys in docs/outputs.md), pretty-printed.
void writeSummary(const std::string& dir, const nlohmann::json& summary);

}  // namespace tabletsim
