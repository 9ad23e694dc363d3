// tests/io/test_state_file.cpp — fill_state.h5 round trip (bitwise continuation), damaged files,
// series.h5.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "analysis/statistics.h"
#include "core/errors.h"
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
