// io/run_directory.cpp — the run directory: where it is, who writes it, which files in it are
// tabletsim's, and summary.json.
#include "io/run_directory.h"

#include <fcntl.h>
#include <limits.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <vector>

#include "core/errors.h"

namespace tabletsim {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLockFile = ".tabletsim.lock";
constexpr const char* kManifestFile = ".tabletsim_manifest";

/// The run directories this process has open, as absolute paths ending in '/'.
std::mutex gOpenLock;
std::vector<std::string> gOpen;

std::string asPrefix(const std::string& dir) {
    std::string p = fs::absolute(dir).lexically_normal().string();
    if (p.empty() || p.back() != '/') p += '/';
    return p;
}

/// Whether a manifest line names a file inside its directory (no absolute path, no `..`).
bool staysInside(const fs::path& relative) {
    if (relative.empty() || relative.is_absolute()) return false;
    for (const fs::path& part : relative)
        if (part == "..") return false;
    return true;
}

/// Removes the files listed in the manifest at `manifest` (inside its directory only), then
/// their directories that this left empty, then the manifest.
void removeListedFiles(const fs::path& manifest) {
    const fs::path dir = manifest.parent_path();
    std::string text;
    try {
        text = readTextFile(manifest.string());
    } catch (const IoError&) {
        return;
    }
    std::set<fs::path> parents;
    std::size_t start = 0;
    while (start < text.size()) {
        std::size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        const fs::path relative(text.substr(start, end - start));
        start = end + 1;
        if (!staysInside(relative)) continue;
        const fs::path file = dir / relative;
        std::error_code ec;
        if (fs::is_regular_file(fs::symlink_status(file, ec))) fs::remove(file, ec);
        for (fs::path p = relative.parent_path(); !p.empty(); p = p.parent_path())
            parents.insert(p);
    }
    // Deepest first, so a directory is empty once its subdirectories are gone.
    for (auto it = parents.rbegin(); it != parents.rend(); ++it) {
        std::error_code ec;
        if (fs::is_empty(dir / *it, ec)) fs::remove(dir / *it, ec);
    }
    std::error_code ec;
    fs::remove(manifest, ec);
}

/// --overwrite: every manifest in dir and below (a series' tablets have their own).
void removeTabletsimFiles(const fs::path& dir) {
    std::vector<fs::path> manifests;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
         it.increment(ec))
        if (it->path().filename() == kManifestFile && it->is_regular_file(ec))
            manifests.push_back(it->path());
    for (const fs::path& m : manifests) removeListedFiles(m);
}

/// Whether dir holds anything but a lock file.
bool holdsAnything(const fs::path& dir) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec))
        if (entry.path().filename() != kLockFile) return true;
    return false;
}

}  // namespace

std::string resolveRunDirectory(const std::string& given, const std::string& what) {
    const auto refuse = [&](const std::string& why) {
        const std::string shown = given.size() > 80 ? given.substr(0, 80) + "…" : given;
        return ConfigError(what + " \"" + shown + "\": " + why);
    };
    if (given.empty()) throw refuse("expected a directory path, e.g. runs/my_tablet");
    if (given.find('\0') != std::string::npos)
        throw refuse("contains a NUL character; expected a directory path");
    for (const fs::path& part : fs::path(given))
        if (part.string().size() > NAME_MAX)
            throw refuse("the name \"" + part.string().substr(0, 40) + "…\" has " +
                         std::to_string(part.string().size()) + " characters, the system allows " +
                         std::to_string(NAME_MAX) + "; choose a shorter name");
    std::error_code ec;
    fs::path resolved = fs::weakly_canonical(fs::absolute(given), ec);
    if (ec) throw refuse("cannot be resolved (" + ec.message() + "); check the path");
    if (!resolved.has_filename() && resolved.has_parent_path() && resolved != resolved.root_path())
        resolved = resolved.parent_path();  // "RUN/" → "RUN"
    if (resolved.string().size() >= PATH_MAX)
        throw refuse("resolves to a path of " + std::to_string(resolved.string().size()) +
                     " characters, the system allows " + std::to_string(PATH_MAX - 1) +
                     "; choose a shorter path");
    return resolved.string();
}

std::string outputDirectory(const std::string& out, const std::string& fallback) {
    return out.empty() ? resolveRunDirectory(fallback, "name") : resolveRunDirectory(out, "--out");
}

RunDirectory::RunDirectory(const std::string& dir, DirectoryUse use) : mDir(dir) {
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw IoError("output directory " + dir +
                      ": exists and is not a directory; choose another --out");
    fs::create_directories(dir, ec);
    if (ec)
        throw IoError("output directory " + dir + ": cannot create it (" + ec.message() +
                      "); check the path and permissions");
    if (use != DirectoryUse::kJoin) {
        const std::string lockPath = dir + "/" + kLockFile;
        mLockFd = ::open(lockPath.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
        if (mLockFd < 0)
            throw IoError("output directory " + dir + ": not writable (" + std::strerror(errno) +
                          "); choose another --out or fix its permissions");
        if (::flock(mLockFd, LOCK_EX | LOCK_NB) != 0) {
            char pid[32] = {};
            const ssize_t n = ::pread(mLockFd, pid, sizeof pid - 1, 0);
            ::close(mLockFd);
            mLockFd = -1;
            throw IoError("output directory " + dir + ": another tabletsim (pid " +
                          (n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : "unknown") +
                          ") is writing it; wait for it to finish, or choose another --out");
        }
        if (use == DirectoryUse::kNew && holdsAnything(dir)) {
            ::close(mLockFd);
            mLockFd = -1;
            throw IoError("output directory " + dir +
                          ": not empty; choose another --out, or pass --overwrite to replace "
                          "tabletsim's outputs in it");
        }
        if (use == DirectoryUse::kOverwrite) removeTabletsimFiles(dir);
        const std::string pid = std::to_string(::getpid());
        if (::ftruncate(mLockFd, 0) != 0 || ::pwrite(mLockFd, pid.data(), pid.size(), 0) < 0) {
            const int error = errno;
            ::close(mLockFd);
            mLockFd = -1;
            throw IoError(lockPath + ": cannot write (" + std::strerror(error) +
                          "); free disk space or choose another --out");
        }
    }
    std::lock_guard<std::mutex> guard(gOpenLock);
    gOpen.push_back(asPrefix(dir));
}

RunDirectory::~RunDirectory() {
    {
        std::lock_guard<std::mutex> guard(gOpenLock);
        const auto it = std::find(gOpen.begin(), gOpen.end(), asPrefix(mDir));
        if (it != gOpen.end()) gOpen.erase(it);
    }
    if (mLockFd >= 0) ::close(mLockFd);
}

void recordInManifest(const std::string& path) {
    const std::string file = fs::absolute(path).lexically_normal().string();
    std::string dir;
    {
        std::lock_guard<std::mutex> guard(gOpenLock);
        for (const std::string& open : gOpen)
            if (open.size() > dir.size() && file.compare(0, open.size(), open) == 0) dir = open;
    }
    if (dir.empty()) return;
    // One short O_APPEND write per file: whole lines, also with other ranks appending.
    const std::string line = file.substr(dir.size()) + "\n";
    const int fd =
        ::open((dir + kManifestFile).c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    const bool ok =
        fd >= 0 && ::write(fd, line.data(), line.size()) == static_cast<ssize_t>(line.size());
    const int error = errno;
    if (fd >= 0) ::close(fd);
    if (!ok)
        throw IoError(dir + kManifestFile + ": cannot write (" + std::strerror(error) +
                      "); free disk space or choose another --out");
}

void writeSummary(const std::string& dir, const nlohmann::json& summary) {
    writeFileAtomically(dir + "/summary.json", summary.dump(2) + "\n");
}

}  // namespace tabletsim
