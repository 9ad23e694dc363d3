// tests/io/test_config_and_frames.cpp — config parsing and round trip; VTK frames read back with
// VTK.
#include <gtest/gtest.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "io/config.h"
#include "io/csv.h"
#include "io/vtk_writer.h"
#include "scenario/build.h"
#include "scenario/config_keys.h"
#include "scenario/die.h"
#include "scenario/free_run.h"

using namespace tabletsim;
namespace fs = std::filesystem;

namespace {

/// Every key of both configs, as config.resolved.toml writes it, the same.
void expectSameRun(const RunConfig& a, const RunConfig& b) {
    const std::string text = configToml(a);
    EXPECT_EQ(text, configToml(b));
    // (a free config writes no die sections: particles, die, fill, compression, series)
    const std::ptrdiff_t atLeast = a.scenario == Scenario::kFree ? 50 : 70;
    EXPECT_GT(std::count(text.begin(), text.end(), '\n'), atLeast) << "every key, one a line";
    for (const char* section : {"[particles]", "[die]", "[fill]", "[compression]"})
        EXPECT_EQ(text.find(section) != std::string::npos, a.scenario == Scenario::kDie) << section;
}

}  // namespace

// README and docs promise that `tabletsim run` with no config runs examples/paper/tablet.toml.
TEST(Config, PaperExampleEqualsTheBuiltInDefault) {
    const RunConfig example = loadConfig(TABLETSIM_SOURCE_DIR "/examples/paper/tablet.toml");
    expectSameRun(example, RunConfig{});
}

TEST(Config, ResolvedConfigReproducesTheRun) {
    const RunConfig original = loadConfig(TABLETSIM_SOURCE_DIR "/examples/free/drop.toml");
    const std::string text = resolvedConfigToml(original, ResolvedValues{6e-7, 0.1, 8e-5});
    const RunConfig again = parseConfig(text, "resolved.toml");
    // Every key as the run had it, the automatic ones as it resolved them.
    RunConfig resolved = original;
    resolved.time.rule.maxStep = 6e-7;
    resolved.time.rule.stiffnessFactor = 0.1;
    resolved.skin = 8e-5;
    expectSameRun(resolved, again);
    EXPECT_EQ(again.time.rule.maxStep, 6e-7);
    EXPECT_EQ(again.skin, 8e-5);
    ASSERT_EQ(again.free.particles.size(), original.free.particles.size());
    EXPECT_EQ(again.free.particles[0].position, original.free.particles[0].position);
    EXPECT_EQ(again.free.duration, original.free.duration);
}

TEST(Config, WallConstantsDefaultToThePellets) {
    const RunConfig c = parseConfig(
        "[materials.pellet]\nk = 500.0\nB = 0.5\n[materials.wall]\nB = 0.2\n", "t.toml");
    const MaterialConfig* wall = c.material("wall");
    ASSERT_NE(wall, nullptr);
    EXPECT_EQ(wall->material.law.k, 500.0);           // inherited
    EXPECT_EQ(wall->material.law.B, 0.2);             // given
    EXPECT_EQ(wall->material.density, kWallDensity);  // its own
}

// docs/config.md is the key tables as configReference() writes them: a key added, renamed or given
// another default, unit or range in the code and not in the docs fails here.
TEST(Config, TheReferenceDocIsTheKeyTables) {
    std::ifstream in(TABLETSIM_SOURCE_DIR "/docs/config.md");
    std::stringstream doc;
    doc << in.rdbuf();
    EXPECT_EQ(doc.str(), configReference())
        << "docs/config.md differs from the key tables: regenerate it with "
           "`build/src/tabletsim config-reference > docs/config.md`";
    for (const Key<ParticlesConfig>& key : particlesSection().keys)
        EXPECT_NE(doc.str().find(std::string("| `") + key.name + "` |"), std::string::npos)
            << key.name;
}

// A config written out reads back to every key's value, for each scenario's sections.
TEST(Config, EveryKeyWrittenReadsBack) {
    RunConfig c;
    c.particles.count = 700;
    c.bonds.law.coefficient = 2.5e5;
    c.time.rule.growthLimit = 1.07;
    c.output.voxelSize = 1.5e-4;
    c.materials[1].material.law.k = 33.0;
    const std::string text = configToml(c);
    EXPECT_EQ(configToml(parseConfig(text, "written.toml")), text);
    const RunConfig free = loadConfig(TABLETSIM_SOURCE_DIR "/examples/free/drop.toml");
    EXPECT_EQ(configToml(parseConfig(configToml(free), "free.toml")), configToml(free));
    EXPECT_NE(configToml(free).find("[[free.particle]]"), std::string::npos);
}

TEST(Config, UnknownKeyNamesLineAndKey) {
    try {
        parseConfig("name = \"x\"\n[die]\ndiamter = 9e-3\n", "typo.toml");
        FAIL();
    } catch (const ConfigProblems& e) {
        ASSERT_EQ(e.problems().size(), 1u);
        EXPECT_EQ(e.problems()[0].key, "die.diamter");
        EXPECT_NE(std::string(e.what()).find("line 3: unknown key die.diamter"), std::string::npos)
            << e.what();
    }
}

TEST(Config, DiameterFileIsReadAndUsedInOrder) {
    const fs::path dir = fs::temp_directory_path() / "tabletsim_diameters";
    fs::create_directories(dir);
    std::ofstream(dir / "sizes.csv") << "diameter_m\n0.8e-3\n# a comment\n0.9e-3\n0.75e-3\n";
    std::ofstream(dir / "c.toml")
        << "[particles]\ncount = 3\nsize_distribution = \"file\"\ndiameter_file = \"sizes.csv\"\n";
    const RunConfig c = loadConfig((dir / "c.toml").string());
    ASSERT_EQ(c.particles.diameterList.size(), 3u);
    Rng rng(1);
    const std::vector<double> d = drawDiameters(c.particles, 3, rng);
    EXPECT_EQ(d,
              (std::vector<double>{0.8e-3, 0.9e-3, 0.75e-3}));  // the list itself when counts agree
    const std::vector<double> sample = drawDiameters(c.particles, 50, rng);
    for (double x : sample) EXPECT_TRUE(x == 0.8e-3 || x == 0.9e-3 || x == 0.75e-3);
    std::ofstream(dir / "bad.csv") << "0.8e-3\nabc\n";
    std::ofstream(dir / "b.toml")
        << "[particles]\nsize_distribution = \"file\"\ndiameter_file = \"bad.csv\"\n";
    EXPECT_THROW(loadConfig((dir / "b.toml").string()), ConfigError);
    fs::remove_all(dir);
}

// The free drop test: frames read back with VTK's reader match the state that wrote them, and the
// .pvd index lists every frame with relative paths.
TEST(Frames, ParticleFramesReadBackWithVtk) {
    const fs::path dir = fs::temp_directory_path() / "tabletsim_frames_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    RunConfig c = loadConfig(TABLETSIM_SOURCE_DIR "/examples/free/drop.toml");
    c.free.duration = 0.02;
    c.free.particles.push_back(c.free.particles[0]);
    c.free.particles[1].position = {2e-3, 0.0, 3e-3};
    c.free.particles[1].angularVelocity = {0.0, 10.0, 0.0};
    State state = buildFreeState(c);
    Workspace ws;
    VtkFrameWriter writer(dir.string(), FrameFileInfo{c.name, c.output.forceScale});
    IntervalSink every(writer, 0.005);
    FreeRunProgress progress;
    runFree(freeRunModel(c, state), c, state, ws, {&every}, progress);

    // The last frame is the final state.
    const int frames = writer.framesWritten();
    ASSERT_GE(frames, 5);
    char name[64];
    std::snprintf(name, sizeof name, "particles/particles_%06d.vtp", frames - 1);
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName((dir / name).c_str());
    reader->Update();
    vtkPolyData* pd = reader->GetOutput();
    ASSERT_EQ(pd->GetNumberOfPoints(), 2);
    for (const char* array :
         {"id", "radius", "velocity", "angular_velocity", "force", "coordination"})
        EXPECT_NE(pd->GetPointData()->GetArray(array), nullptr) << array;
    const std::vector<int> byId = indexById(state.particles);
    for (int id = 0; id < 2; ++id) {
        const int i = byId[id];
        EXPECT_EQ(pd->GetPointData()->GetArray("id")->GetTuple1(id), id);
        EXPECT_EQ(pd->GetPointData()->GetArray("radius")->GetTuple1(id), state.particles.radius[i]);
        double x[3];
        pd->GetPoint(id, x);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(x[k], state.particles.position(k, i));
        EXPECT_EQ(pd->GetPointData()->GetArray("angular_velocity")->GetComponent(id, 1),
                  state.particles.angularVelocity(1, i));
    }
    EXPECT_DOUBLE_EQ(pd->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), state.time);

    // Every frame is listed in the .pvd, relative paths, increasing times.
    std::ifstream in(dir / "particles.pvd");
    std::stringstream text;
    text << in.rdbuf();
    const std::string pvd = text.str();
    const std::regex entry(
        "timestep=\"([^\"]+)\" part=\"0\" file=\"(particles/particles_[0-9]{6}\\.vtp)\"");
    int listed = 0;
    double lastT = -1;
    for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), entry);
         it != std::sregex_iterator(); ++it) {
        const double t = std::stod((*it)[1]);
        EXPECT_GE(t, lastT);
        lastT = t;
        EXPECT_TRUE(fs::exists(dir / (*it)[2].str())) << (*it)[2];
        ++listed;
    }
    EXPECT_EQ(listed, frames);
    EXPECT_TRUE(fs::exists(dir / "walls.pvd"));
    fs::remove_all(dir);
}

// trajectories.csv: header, one row per particle per instant in id order, and the final state
// exact.
TEST(Frames, TrajectoriesCsvHoldsEveryInstant) {
    const fs::path path = fs::temp_directory_path() / "tabletsim_traj.csv";
    RunConfig c = loadConfig(TABLETSIM_SOURCE_DIR "/examples/free/drop.toml");
    c.free.duration = 0.01;
    c.free.trajectoryInterval = 0.001;
    State state = buildFreeState(c);
    Workspace ws;
    TrajectoryCsvWriter writer(path.string());
    FreeRunProgress progress;
    runFree(freeRunModel(c, state), c, state, ws, {&writer}, progress);
    std::ifstream in(path);
    std::string line, last;
    std::getline(in, line);
    EXPECT_EQ(line, "t,id,x,y,z,vx,vy,vz,wx,wy,wz");
    int rows = 0;
    while (std::getline(in, line)) {
        ++rows;
        last = line;
    }
    EXPECT_GE(rows, 11);  // t = 0, every 1 ms, and the end
    EXPECT_LE(rows, 12);
    std::stringstream ss(last);
    std::vector<double> v;
    for (std::string cell; std::getline(ss, cell, ',');) v.push_back(std::stod(cell));
    EXPECT_EQ(v[0], state.time);
    EXPECT_EQ(v[4], state.particles.position(2, 0));
    EXPECT_EQ(v[7], state.particles.velocity(2, 0));
    std::filesystem::remove(path);
}
