// io/output_file.cpp — how every output reaches its final name: complete, or not at all.
#include "io/output_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/errors.h"
#include "io/run_directory.h"

namespace tabletsim {

namespace {

/// The IoError of a failed system call on path: the file, the system's reason and the fix.
IoError writeFailed(const std::string& path, int error) {
    return IoError(path + ": cannot write (" + std::strerror(error) +
                   "); free disk space or fix the permissions, or choose another --out");
}

/// Writes all of bytes to fd (write() may take part of them at a time); errno on failure.
int writeAll(int fd, std::string_view bytes) {
    while (!bytes.empty()) {
        const ssize_t n = ::write(fd, bytes.data(), bytes.size());
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return 0;
}

}  // namespace

void writeFileAtomically(const std::string& path, std::string_view bytes) {
    const std::string tmp = path + ".tmp";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw writeFailed(path, errno);
    int error = writeAll(fd, bytes);
    if (::close(fd) != 0 && error == 0) error = errno;
    if (error == 0 && std::rename(tmp.c_str(), path.c_str()) != 0) error = errno;
    if (error != 0) {
        ::unlink(tmp.c_str());
        throw writeFailed(path, error);
    }
    recordInManifest(path);
}

std::string readTextFile(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw IoError(path +
                      ": cannot open it for reading; check that it exists and its permissions");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw IoError(path + ": read failed");
    return text;
}

StreamedFile::StreamedFile(std::string path, long long keptBytes)
    : mPath(std::move(path)), mPartialPath(mPath + ".partial") {
    const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (keptBytes < 0 ? O_TRUNC : 0);
    mFd = ::open(mPartialPath.c_str(), flags, 0644);
    if (mFd < 0) throw writeFailed(mPartialPath, errno);
    if (keptBytes >= 0) {
        const off_t end = ::lseek(mFd, 0, SEEK_END);
        if (end < keptBytes) {
            ::close(mFd);
            throw IoError(mPartialPath + ": has " + std::to_string(end) +
                          " bytes, the checkpoint " + "expects at least " +
                          std::to_string(keptBytes) +
                          "; the run directory was changed since it stopped");
        }
        if (::ftruncate(mFd, keptBytes) != 0 || ::lseek(mFd, keptBytes, SEEK_SET) < 0) {
            const int error = errno;
            ::close(mFd);
            throw writeFailed(mPartialPath, error);
        }
        mSize = keptBytes;
    }
    recordInManifest(mPartialPath);
}

StreamedFile::~StreamedFile() {
    if (mFd >= 0) ::close(mFd);
}

void StreamedFile::writeOut(std::string_view bytes) {
    if (const int error = writeAll(mFd, bytes)) throw writeFailed(mPartialPath, error);
}

void StreamedFile::append(std::string_view text) {
    mBuffer.append(text);
    mSize += static_cast<long long>(text.size());
    if (mBuffer.size() >= (1u << 16)) flush();
}

void StreamedFile::flush() {
    if (mBuffer.empty()) return;
    const std::string bytes = std::move(mBuffer);
    mBuffer.clear();
    writeOut(bytes);
}

void StreamedFile::commit() {
    flush();
    const int fd = mFd;
    mFd = -1;
    if (::close(fd) != 0) throw writeFailed(mPartialPath, errno);
    if (std::rename(mPartialPath.c_str(), mPath.c_str()) != 0) throw writeFailed(mPath, errno);
    recordInManifest(mPath);
}

}  // namespace tabletsim
