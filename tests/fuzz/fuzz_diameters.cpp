// tests/fuzz/fuzz_diameters.cpp — libFuzzer target for the diameter CSV (particles.diameter_file):
// any file must either give a config that loads or fail with a tabletsim::Error; anything else —
// another exception, a crash, a sanitizer report, a hang — is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "io/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string path = "/tmp/tabletsim_fuzz_diameters_" + std::to_string(getpid());
    std::ofstream(path, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    const std::string config =
        "[particles]\ncount = 60\nsize_distribution = \"file\"\n"
        "diameter_file = \"" +
        path + "\"\n";
    try {
        tabletsim::parseConfig(config, "fuzz.toml");
    } catch (const tabletsim::Error&) {
        // A clear error message is the expected outcome for bad input.
    }
    return 0;
}
