// io/run_directory.cpp — the run directory: creation rules, atomic file writes, summary.json.
#include "io/run_directory.h"

#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/errors.h"

namespace tabletsim {

namespace fs = std::filesystem;

void writeFileAtomically(const std::string& path, const std::string& text) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out)
            throw IoError(path + ": cannot write (cannot create " + tmp +
                          "); check permissions and disk space");
        out << text;
        out.flush();
        if (!out) throw IoError(path + ": write failed; check disk space");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec)
        throw IoError(path + ": cannot move the finished file into place (" + ec.message() + ")");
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

void prepareRunDirectory(const std::string& dir, bool overwrite) {
    std::error_code ec;
    if (fs::exists(dir, ec)) {
        if (!fs::is_directory(dir, ec))
            throw IoError("output directory " + dir +
                          ": exists and is not a directory; choose another --out");
        const bool empty = fs::is_empty(dir, ec);
        if (!empty && !overwrite)
            throw IoError("output directory " + dir +
                          ": not empty; choose another --out, or pass --overwrite to replace "
                          "tabletsim's outputs in it");
        if (!empty) {
            // Only our own outputs are removed; anything else in the directory stays.
            for (const char* name : {"particles", "walls", "bonds", "fields"})
                fs::remove_all(fs::path(dir) / name, ec);
            for (const char* name :
                 {"particles.pvd", "walls.pvd", "bonds.pvd", "summary.json", "config.resolved.toml",
                  "series.csv", "series.h5", "trajectories.csv", "fill_state.h5", "checkpoint.h5",
                  "broken_bonds.csv"})
                fs::remove(fs::path(dir) / name, ec);
        }
    }
    fs::create_directories(dir, ec);
    if (ec)
        throw IoError("output directory " + dir + ": cannot create it (" + ec.message() +
                      "); check the path and permissions");
    const std::string probe = (fs::path(dir) / ".write_test").string();
    {
        std::ofstream out(probe);
        if (!out)
            throw IoError("output directory " + dir +
                          ": not writable; choose another --out or fix its permissions");
    }
    fs::remove(probe, ec);
}

void writeSummary(const std::string& dir, const nlohmann::json& summary) {
    writeFileAtomically(dir + "/summary.json", summary.dump(2) + "\n");
}

}  // namespace tabletsim
