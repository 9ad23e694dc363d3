// tests/fuzz/fuzz_checkpoint.cpp — libFuzzer target for the checkpoint reader (readCheckpoint, and
// with it the state-file reader): any file must either load or fail with a tabletsim::Error;
// anything else — another exception, a crash, a sanitizer report, a hang — is a bug. (A damaged
// file fails its header's checksum before HDF5 parses it; a file crafted with a matching header
// reaches HDF5's own parser.)
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/errors.h"
#include "io/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string path = "/tmp/tabletsim_fuzz_checkpoint_" + std::to_string(getpid());
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    try {
        tabletsim::readCheckpoint(path);
    } catch (const tabletsim::Error&) {
        // A clear error message is the expected outcome for a damaged file.
    }
    return 0;
}
