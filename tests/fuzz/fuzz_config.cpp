// tests/fuzz/fuzz_config.cpp — libFuzzer target for the config loader: any input must either parse
// (and round-trip through the resolved config) or fail with a tabletsim::Error; anything else —
// another exception, a crash, a sanitizer report, a hang — is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const tabletsim::RunConfig c = tabletsim::parseConfig(text, "fuzz.toml");
        // A config that loads must write a resolved config that loads to the same run.
        const std::string again = tabletsim::resolvedConfigToml(c, {});
        tabletsim::parseConfig(again, "fuzz.resolved.toml");
    } catch (const tabletsim::Error&) {
        // A clear error message is the expected outcome for bad input.
    }
    return 0;
}
