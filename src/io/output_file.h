// io/output_file.h — how every output reaches its final name: complete, or not at all.
#pragma once

#include <string>
#include <string_view>

namespace tabletsim {

/// Writes bytes to path through path.tmp (each write checked, then a rename), so a full disk or
/// a crash never leaves a truncated file under the final name; on failure the temporary file is
/// removed and IoError names the file and the system's reason. The file is recorded in its run
/// directory's manifest (io/run_directory.h).
void writeFileAtomically(const std::string& path, std::string_view bytes);

/// The whole of a file (IoError when it cannot be read).
std::string readTextFile(const std::string& path);

/// A file that grows while a run goes (series.csv, trajectories.csv): appended to path.partial,
/// renamed to path by commit() once complete. Every failed write throws IoError naming the file.
class StreamedFile {
  public:
    /// A new path.partial; or, with keptBytes ≥ 0, the existing one cut back to its first
    /// keptBytes (a run resumed from a checkpoint taken at that size).
    explicit StreamedFile(std::string path, long long keptBytes = -1);
    ~StreamedFile();
    StreamedFile(const StreamedFile&) = delete;
    StreamedFile& operator=(const StreamedFile&) = delete;

    void append(std::string_view text);
    /// Hands what was appended to the system (a reader sees it; a later failure cannot lose it).
    void flush();
    /// Bytes appended so far (what a checkpoint records to continue the file).
    long long size() const { return mSize; }
    /// Flushes, closes and renames path.partial to path.
    void commit();

  private:
    void writeOut(std::string_view bytes);
    std::string mPath, mPartialPath;
    std::string mBuffer;
    int mFd = -1;
    long long mSize = 0;
};

}  // namespace tabletsim
