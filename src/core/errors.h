// core/errors.h — typed exceptions thrown at the edges; only app/main maps them to exit codes.
#pragma once

#include <stdexcept>
#include <string>

namespace tabletsim {

/// Base of every tabletsim error; the message names the place, the value, what was expected and a
/// fix.
class Error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// Bad configuration or setup (exit code 2).
class ConfigError : public Error {
  public:
    using Error::Error;
};

/// A file could not be read or written (exit code 3).
class IoError : public Error {
  public:
    using Error::Error;
};

/// The model was asked for something it cannot do, e.g. placing particles that do not fit (exit
/// code 2).
class ModelError : public Error {
  public:
    using Error::Error;
};

/// The simulation blew up (non-finite values, impossible overlaps, particles through walls,
/// exploding energy); the message names the particle, the time, the quantity and a likely cause
/// (exit code 4).
class Diverged : public Error {
  public:
    using Error::Error;
};

/// A stop request (SIGINT/SIGTERM) ended the run early; the message says how to resume (exit
/// code 5).
class Interrupted : public Error {
  public:
    using Error::Error;
};

/// Process exit codes, documented in docs/cli.md.
enum ExitCode : int {
    kExitOk = 0,
    kExitInternal = 1,
    kExitDifferent = 1,  ///< `compare`: a quantity outside its tolerance (as diff(1) exits 1)
    kExitConfig = 2,
    kExitIo = 3,
    kExitDiverged = 4,
    kExitInterrupted = 5,
};

/// The exit code of an exception: the one place that maps error types to codes.
inline ExitCode exitCodeFor(const std::exception& e) {
    if (dynamic_cast<const Diverged*>(&e)) return kExitDiverged;
    if (dynamic_cast<const Interrupted*>(&e)) return kExitInterrupted;
    if (dynamic_cast<const ConfigError*>(&e) || dynamic_cast<const ModelError*>(&e))
        return kExitConfig;
    if (dynamic_cast<const IoError*>(&e)) return kExitIo;
    return kExitInternal;
}

/// Throws an error of the type that exitCodeFor maps to `code` (an error passed between processes
/// as its code and message).
[[noreturn]] inline void throwWithExitCode(int code, const std::string& message) {
    switch (code) {
        case kExitDiverged:
            throw Diverged(message);
        case kExitInterrupted:
            throw Interrupted(message);
        case kExitConfig:
            throw ConfigError(message);
        case kExitIo:
            throw IoError(message);
        default:
            throw std::runtime_error(message);
    }
}

}  // namespace tabletsim
