// tests/io/test_state_file.cpp — fill_state.h5 round trip (bitwise continuation), damaged files,
// series.h5.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>

#include "analysis/statistics.h"
#include "core/errors.h"
#include "io/checkpoint.h"
#include "io/h5_memory_file.h"
#include "io/series_writer.h"
#include "io/state_file.h"
#include "scenario/die.h"

using namespace tabletsim;
namespace fs = std::filesystem;

namespace {

RunConfig smallCase() {
    RunConfig c;
    c.seed = 11;
    c.particles.count = 120;
    c.die.diameter = 5e-3;
    c.die.depth = 4.5e-3;
    c.compression.minSeparation = 2.6e-3;
    c.compression.halfPeriod = 0.02;
    return c;
}

std::vector<double> finalState(const DieSimulation& sim) {
    const State& s = sim.state();
    std::vector<double> v;
    for (int i : indexById(s.particles)) {
        if (i < 0) continue;
        for (int c = 0; c < 3; ++c)
            v.insert(v.end(), {s.particles.position(c, i), s.particles.velocity(c, i)});
    }
    v.push_back(s.time);
    v.push_back(static_cast<double>(s.bonds.aliveCount()));
    v.push_back(s.bonds.totalBreakForce());
    return v;
}

}  // namespace

TEST(StateFile, CompressingTheSavedFillIsBitwiseTheSameAsCompressingItInMemory) {
    const fs::path path = fs::temp_directory_path() / "tabletsim_state_test.h5";
    DieSimulation filler(smallCase());
    filler.fill({});
    writeStateFile(path.string(), filler.state(), "t");

    DieSimulation fromMemory(smallCase());
    fromMemory.adoptFill(filler.state());
    const CompressionReport a = fromMemory.compress({});
    DieSimulation fromFile(smallCase());
    fromFile.adoptFill(readStateFile(path.string()));
    const CompressionReport b = fromFile.compress({});

    ASSERT_GT(a.bondsAtMax, 0);
    EXPECT_EQ(a.maxUpperForce, b.maxUpperForce);
    EXPECT_EQ(a.bondsFinal, b.bondsFinal);
    const std::vector<double> x = finalState(fromMemory), y = finalState(fromFile);
    ASSERT_EQ(x.size(), y.size());
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(double)), 0);

    // A state with bonds and contact history survives the round trip too.
    const fs::path path2 = fs::temp_directory_path() / "tabletsim_state_test2.h5";
    writeStateFile(path2.string(), fromMemory.state(), "t");
    const State back = readStateFile(path2.string());
    EXPECT_EQ(back.bonds.aliveCount(), fromMemory.state().bonds.aliveCount());
    EXPECT_EQ(back.bonds.totalBreakForce(), fromMemory.state().bonds.totalBreakForce());
    EXPECT_EQ(back.bonds.formed, fromMemory.state().bonds.formed);
    EXPECT_EQ(back.time, fromMemory.state().time);
    fs::remove(path);
    fs::remove(path2);
}

// Adopting a saved state is not a step of the run: the neighbour-build counter stays the file's,
// so a resumed run counts as the uninterrupted one does.
TEST(StateFile, AdoptingASavedFillLeavesItsNeighbourBuildCount) {
    const fs::path path = fs::temp_directory_path() / "tabletsim_state_builds.h5";
    DieSimulation filler(smallCase());
    filler.fill({});
    writeStateFile(path.string(), filler.state(), "t");
    const State saved = readStateFile(path.string());
    ASSERT_GT(saved.neighborBuilds, 0);
    EXPECT_EQ(saved.neighborBuilds, filler.state().neighborBuilds);
    DieSimulation adopter(smallCase());
    adopter.adoptFill(saved);
    EXPECT_EQ(adopter.state().neighborBuilds, saved.neighborBuilds);
    fs::remove(path);
}

// A saved state that is broken before any step (here a NaN position, as an edited file would
// have) is blamed on the file, not on the time step.
TEST(StateFile, ABrokenSavedStateIsBlamedOnTheFile) {
    DieSimulation filler(smallCase());
    filler.fill({});
    State broken = filler.state();
    broken.particles.position(2, 5) = std::numeric_limits<double>::quiet_NaN();
    DieSimulation adopter(smallCase());
    try {
        adopter.adoptFill(broken);
        FAIL() << "a state with a NaN position was adopted";
    } catch (const ConfigError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("as read, before any step"), std::string::npos) << m;
        EXPECT_EQ(m.find("time.stiffness_factor"), std::string::npos) << m;
    }
}

// A checkpoint whose series dataset is short of a whole row says how long it should be.
TEST(Checkpoint, AShortSeriesDatasetIsReportedWithTheRowLength) {
    const fs::path path = fs::temp_directory_path() / "tabletsim_short_series.h5";
    DieSimulation filler(smallCase());
    filler.startFill();
    StateFileExtras x;
    x.doubles["phase"] = {1.0};
    x.doubles["progress"] = std::vector<double>(9, 0.0);
    x.doubles["report"] = std::vector<double>(13, 0.0);
    x.doubles["series"] = std::vector<double>(7, 0.0);
    for (const char* t : {"config_toml", "summary_json", "outputs_json", "rng"}) x.texts[t] = "";
    writeStateFile(path.string(), filler.state(), "t", &x);
    try {
        readCheckpoint(path.string());
        FAIL() << "a short series dataset was accepted";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("has 7 values, expected a multiple of 15"),
                  std::string::npos)
            << e.what();
    }
    fs::remove(path);
}

TEST(StateFile, TruncatedOrForeignFilesAreReportedNeverHalfLoaded) {
    const fs::path path = fs::temp_directory_path() / "tabletsim_state_bad.h5";
    DieSimulation filler(smallCase());
    filler.startFill();
    writeStateFile(path.string(), filler.state(), "t");
    const auto size = fs::file_size(path);
    fs::resize_file(path, size / 2);
    try {
        readStateFile(path.string());
        FAIL() << "a truncated file was accepted";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
    std::ofstream(path) << "not hdf5 at all";
    EXPECT_THROW(readStateFile(path.string()), IoError);
    fs::remove(path);
    EXPECT_THROW(readStateFile(path.string()), IoError);  // missing
}

namespace {

/// Where each dataset's data lie in an HDF5 file: name → (byte offset, bytes), for the datasets
/// stored as one chunk; `unchecked` collects the non-empty datasets stored any other way or
/// without a Fletcher-32 filter.
std::map<std::string, std::pair<haddr_t, hsize_t>> dataChunks(const std::string& path,
                                                              std::vector<std::string>& unchecked) {
    struct Visit {
        std::map<std::string, std::pair<haddr_t, hsize_t>> chunks;
        std::vector<std::string>* unchecked;
    } visit{{}, &unchecked};
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    H5Ovisit(
        file, H5_INDEX_NAME, H5_ITER_NATIVE,
        [](hid_t root, const char* name, const H5O_info_t* info, void* data) -> herr_t {
            if (info->type != H5O_TYPE_DATASET) return 0;
            auto& v = *static_cast<Visit*>(data);
            const hid_t set = H5Dopen2(root, name, H5P_DEFAULT);
            const hid_t space = H5Dget_space(set);
            const hid_t dcpl = H5Dget_create_plist(set);
            const bool empty = H5Sget_simple_extent_npoints(space) == 0;
            bool fletcher = false;
            for (int k = 0; k < H5Pget_nfilters(dcpl); ++k) {
                unsigned flags = 0;
                size_t nValues = 0;
                fletcher = fletcher ||
                           H5Pget_filter2(dcpl, static_cast<unsigned>(k), &flags, &nValues, nullptr,
                                          0, nullptr, nullptr) == H5Z_FILTER_FLETCHER32;
            }
            hsize_t offset[2] = {0, 0}, size = 0;
            haddr_t addr = 0;
            unsigned mask = 0;
            if (!empty && fletcher && H5Pget_layout(dcpl) == H5D_CHUNKED &&
                H5Dget_chunk_info(set, space, 0, offset, &mask, &addr, &size) >= 0)
                v.chunks[name] = {addr, size};
            else if (!empty)
                v.unchecked->push_back(name);
            H5Pclose(dcpl);
            H5Sclose(space);
            H5Dclose(set);
            return 0;
        },
        &visit);
    H5Fclose(file);
    return visit.chunks;
}

}  // namespace

// A state file (a checkpoint is one, with extras) carries a checksum of the whole file in its
// header and one of every dataset: one byte changed inside any dataset's data fails the file's
// check before HDF5 reads it; with the header made to match again (the file rewritten by another
// program), the dataset's own checksum fails the read, naming it. Never a state loaded with the
// changed value.
TEST(StateFile, AChangedByteInAnyDatasetIsReportedByItsChecksum) {
    const fs::path path = fs::temp_directory_path() / "tabletsim_state_checksums.h5";
    const fs::path damaged = fs::temp_directory_path() / "tabletsim_state_damaged.h5";
    DieSimulation sim(smallCase());
    sim.fill({});
    sim.compress({});
    State state = sim.state();
    ASSERT_GT(state.bonds.aliveCount(), 0);
    state.bonds.brokenLog.push_back({0.01, 3, 7, Vec3(1e-3, 2e-3, 3e-3), 0.2});  // (none here)
    StateFileExtras extras;
    extras.doubles["progress"] = {1.0, 2.0, 3.0};
    extras.texts["config"] = "name = \"x\"\n";
    writeStateFile(path.string(), state, "t", &extras);
    std::vector<std::string> unchecked;
    const auto chunks = dataChunks(path.string(), unchecked);
    EXPECT_TRUE(unchecked.empty()) << unchecked.size() << " datasets without a checksum, e.g. "
                                   << (unchecked.empty() ? "" : unchecked.front());
    for (const char* name :
         {"particles/position", "bonds/data", "bonds/broken_log", "pairs/history", "walls/history",
          "clock/counters", "extra/progress", "extra/config"})
        EXPECT_EQ(chunks.count(name), 1u) << name;
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (const auto& [name, where] : chunks) {
        for (const bool resealed : {false, true}) {
            std::string copy = bytes;
            // (HDF5's addresses start after the user block)
            copy[kUserBlockBytes + where.first + where.second / 2] ^= 0x10;
            if (resealed) sealImage(copy);
            std::ofstream(damaged, std::ios::binary | std::ios::trunc) << copy;
            StateFileExtras back;
            back.doubles["progress"];
            back.texts["config"];
            try {
                readStateFile(damaged.string(), &back);
                ADD_FAILURE() << "a changed byte in " << name << " was read without an error";
            } catch (const IoError& e) {
                const std::string m = e.what();
                EXPECT_NE(m.find("checksum does not match"), std::string::npos) << m;
                if (resealed) EXPECT_NE(m.find("dataset " + name), std::string::npos) << m;
            }
        }
    }
    fs::remove(path);
    fs::remove(damaged);
}

// A checkpoint made by the checkpoint fuzzer (its header resealed to match, one dataset's chunk
// index claiming ~4 GB): HDF5 would allocate the claimed size before the chunk's checksum is
// tested; the reader refuses it first, naming the dataset.
TEST(Checkpoint, AChunkStoredLargerThanTheFileIsRefusedBeforeHdf5AllocatesIt) {
    try {
        readCheckpoint(TABLETSIM_SOURCE_DIR "/tests/io/data/checkpoint_oversized_chunk.h5");
        ADD_FAILURE() << "the damaged checkpoint was read";
    } catch (const IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("dataset extra/series is stored larger than the file"), std::string::npos)
            << m;
    }
}

TEST(SeriesFile, H5ColumnsMatchTheRowsWritten) {
    const fs::path dir = fs::temp_directory_path() / "tabletsim_series_test";
    fs::create_directories(dir);
    SeriesWriter w(dir.string(), 0.001, "t");
    for (int k = 0; k < 5; ++k) {
        SeriesRow r;
        r.time = 0.1 * k;
        r.upperForce = 2.0 * k;
        r.bonds = 10 * k;
        w.add(r);
    }
    w.finish();
    const auto columns = readSeriesH5((dir / "series.h5").string());
    bool sawForce = false, sawPress = false;
    for (const auto& [name, values] : columns) {
        ASSERT_EQ(values.size(), 5u) << name;
        if (name == "upper_force") {
            sawForce = true;
            EXPECT_EQ(values[3], 6.0);
        }
        if (name == "upper_force_press") {
            sawPress = true;
            EXPECT_DOUBLE_EQ(values[3], 6.0 / 0.001 / 1e3);  // N → press kN
        }
    }
    EXPECT_TRUE(sawForce && sawPress);
    fs::remove_all(dir);
}

TEST(Statistics, MeanSampleSdAndScaledToTen) {
    const MeanSd m = meanSd({1.0, 2.0, 3.0, 4.0});
    EXPECT_DOUBLE_EQ(m.mean, 2.5);
    EXPECT_DOUBLE_EQ(m.sd, std::sqrt(5.0 / 3.0));
    const std::vector<double> s = scaledToMean10({1.0, 3.0});
    EXPECT_DOUBLE_EQ(s[0], 5.0);
    EXPECT_DOUBLE_EQ(s[1], 15.0);
    EXPECT_EQ(meanSd({7.0}).sd, 0.0);
}
