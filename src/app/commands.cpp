// app/commands.cpp — the small commands: check a config, print the config reference, write a
// report (the others each have a file: run_command, series_command, calibrate_command).
#include "app/commands.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>

#include "core/errors.h"
#include "io/config.h"
#include "scenario/config_keys.h"

namespace tabletsim {

int reportCommand(const std::string& directory, const std::string& measuredCurve) {
    const std::string python = "/usr/bin/python3";
    const std::string script = std::string(TABLETSIM_SOURCE_DIR) + "/viz/report.py";
    if (!std::filesystem::exists(python) || !std::filesystem::exists(script))
        throw ConfigError("report: needs " + python + " (Debian's, with python3-matplotlib) and " +
                          script + "; run scripts/setup");
    std::vector<std::string> args{python, script, directory};
    if (!measuredCurve.empty()) args.insert(args.end(), {"--measured-curve", measuredCurve});
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::fflush(stdout);
    execv(python.c_str(), argv.data());
    throw IoError("report: cannot start " + python + " (" + std::strerror(errno) + ")");
}

int checkCommand(const std::string& configPath) {
    const RunConfig c = loadConfig(configPath);
    std::printf("%s: OK (%s scenario, %s unloading)\n", configPath.c_str(),
                c.scenario == Scenario::kDie ? "die" : "free",
                c.unloading == Unloading::kPaper ? "paper" : "plastic");
    return kExitOk;
}

int configReferenceCommand() {
    std::fputs(configReference().c_str(), stdout);
    return kExitOk;
}

}  // namespace tabletsim
