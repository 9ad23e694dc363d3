// tests/io/test_die_outputs.cpp — a small die run's bonds, particles, OpenVDB fields and (r, h)
// maps read back and checked against the state that wrote them.
#include <gtest/gtest.h>
#include <unistd.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "analysis/compaction.h"
#include "core/errors.h"
#include "io/config.h"
#include "io/field_writer.h"
#include "io/vdb_file.h"
#include "io/vtk_writer.h"
#include "scenario/die.h"

using namespace tabletsim;
namespace fs = std::filesystem;

namespace {

std::string readText(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

/// Files a .pvd lists, in order, each checked to exist.
std::vector<std::string> pvdFiles(const fs::path& pvd) {
    const std::string text = readText(pvd);
    const std::regex entry("file=\"([^\"]+)\"");
    std::vector<std::string> files;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), entry);
         it != std::sregex_iterator(); ++it)
        files.push_back((*it)[1]);
    return files;
}

/// One small die run with every writer, shared by the tests below (60 pellets, a 20 ms stroke).
struct SmallDieRun {
    // One directory per process: ctest runs each test of this file as its own process, in
    // parallel.
    fs::path dir =
        fs::temp_directory_path() / ("tabletsim_die_outputs_" + std::to_string(::getpid()));
    RunConfig config;
    std::unique_ptr<DieSimulation> sim;
    int vtkFrames = 0, fieldFrames = 0;

    SmallDieRun() {
        fs::remove_all(dir);
        fs::create_directories(dir);
        config = parseConfig(
            "name = \"small_die\"\n[particles]\ncount = 60\n[die]\ndiameter = 4.0e-3\n"
            "depth = 4.0e-3\n[compression]\nhalf_period = 0.01\nmin_separation = 1.9e-3\n"
            "[output]\ninterval = 0.004\n",
            "small_die.toml");
        sim = std::make_unique<DieSimulation>(config);
        VtkFrameWriter vtk(dir.string(), FrameFileInfo{config.name, config.output.forceScale});
        FieldFrameWriter fields(dir.string(), FrameFileInfo{config.name, config.output.forceScale},
                                {}, 0.008);
        sim->fill({&vtk, &fields});
        sim->compress({&vtk, &fields});
        vtkFrames = vtk.framesWritten();
        fieldFrames = fields.framesWritten();
    }
    ~SmallDieRun() { fs::remove_all(dir); }
    static SmallDieRun& get() {
        static SmallDieRun run;
        return run;
    }
    std::string frame(const char* kind, int k, const char* ext) const {
        char name[128];
        std::snprintf(name, sizeof name, "%s_%06d.%s", kind, k, ext);
        return name;
    }
};

}  // namespace

TEST(DieOutputs, EveryIndexListsEveryFrame) {
    const SmallDieRun& run = SmallDieRun::get();
    for (const char* series : {"particles", "bonds", "walls"}) {
        const std::vector<std::string> files = pvdFiles(run.dir / (std::string(series) + ".pvd"));
        EXPECT_EQ(static_cast<int>(files.size()), run.vtkFrames) << series;
        for (const std::string& f : files) EXPECT_TRUE(fs::exists(run.dir / f)) << f;
        // One frame per instant: no two entries share a time.
        const std::string text = readText(run.dir / (std::string(series) + ".pvd"));
        const std::regex ts("timestep=\"([^\"]+)\"");
        double last = -1.0;
        for (auto it = std::sregex_iterator(text.begin(), text.end(), ts);
             it != std::sregex_iterator(); ++it) {
            const double t = std::stod((*it)[1]);
            EXPECT_GT(t, last) << series;
            last = t;
        }
    }
    const std::vector<std::string> maps = pvdFiles(run.dir / "rh_maps.pvd");
    EXPECT_EQ(static_cast<int>(maps.size()), run.fieldFrames);
    // Events (end of fill, start, max compression, end) plus periodic frames every 8 ms of 20.
    EXPECT_GE(run.fieldFrames, 6);
    const std::string series = readText(run.dir / "fields.vdbseries");
    for (int k = 0; k < run.fieldFrames; ++k) {
        const std::string vdb = "fields/" + run.frame("bond_strength", k, "vdb");
        EXPECT_NE(series.find("\"" + vdb + "\""), std::string::npos) << vdb;
        EXPECT_TRUE(fs::exists(run.dir / vdb));
    }
}

TEST(DieOutputs, BondFrameHoldsEveryLiveBondWithItsValues) {
    const SmallDieRun& run = SmallDieRun::get();
    const State& s = run.sim->state();
    ASSERT_GT(s.bonds.aliveCount(), 20);
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName((run.dir / "bonds" / run.frame("bonds", run.vtkFrames - 1, "vtp")).c_str());
    reader->Update();
    vtkPolyData* pd = reader->GetOutput();
    vtkCellData* cd = pd->GetCellData();
    for (const char* a : {"F_BMax", "A_s", "R_f", "R_r", "force", "formation_time", "reformings",
                          "broken", "id_a", "id_b"})
        ASSERT_NE(cd->GetArray(a), nullptr) << a;
    const std::vector<int> live = s.bonds.byKey();
    int liveCells = 0;
    for (vtkIdType c = 0; c < pd->GetNumberOfCells(); ++c) {
        if (cd->GetArray("broken")->GetTuple1(c) != 0) continue;
        ASSERT_LT(liveCells, static_cast<int>(live.size()));
        const int b = live[liveCells++];
        EXPECT_EQ(cd->GetArray("id_a")->GetTuple1(c), s.bonds.idA[b]);
        EXPECT_EQ(cd->GetArray("id_b")->GetTuple1(c), s.bonds.idB[b]);
        EXPECT_EQ(cd->GetArray("F_BMax")->GetTuple1(c), s.bonds.breakForce[b]);
        EXPECT_EQ(cd->GetArray("A_s")->GetTuple1(c), s.bonds.area[b]);
        EXPECT_EQ(cd->GetArray("R_r")->GetTuple1(c), s.bonds.relaxedDistance[b]);
        EXPECT_EQ(cd->GetArray("reformings")->GetTuple1(c), s.bonds.reformCount[b]);
        // The line joins the two centres.
        const vtkIdType* ends;
        vtkIdType n;
        pd->GetCellPoints(c, n, ends);
        ASSERT_EQ(n, 2);
        double xa[3];
        pd->GetPoint(ends[0], xa);
        const int ia = indexById(s.particles)[s.bonds.idA[b]];
        for (int k = 0; k < 3; ++k) EXPECT_EQ(xa[k], s.particles.position(k, ia));
    }
    EXPECT_EQ(liveCells, static_cast<int>(live.size()));
    EXPECT_EQ(pd->GetFieldData()->GetArray("TimeValue")->GetTuple1(0), s.time);
}

TEST(DieOutputs, BrokenBondsOfEachIntervalAppearOnce) {
    const SmallDieRun& run = SmallDieRun::get();
    const State& s = run.sim->state();
    int flagged = 0;
    for (int k = 0; k < run.vtkFrames; ++k) {
        vtkNew<vtkXMLPolyDataReader> reader;
        reader->SetFileName((run.dir / "bonds" / run.frame("bonds", k, "vtp")).c_str());
        reader->Update();
        vtkDataArray* broken = reader->GetOutput()->GetCellData()->GetArray("broken");
        for (vtkIdType c = 0; c < broken->GetNumberOfTuples(); ++c)
            flagged += broken->GetTuple1(c) != 0;
    }
    // Every logged break is drawn in exactly one frame (bonds that broke before the first frame
    // after them are drawn in that frame).
    EXPECT_EQ(flagged, static_cast<int>(s.bonds.brokenLog.size()));
}

TEST(DieOutputs, ParticleBondArraysSumToTheBondStore) {
    const SmallDieRun& run = SmallDieRun::get();
    const State& s = run.sim->state();
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(
        (run.dir / "particles" / run.frame("particles", run.vtkFrames - 1, "vtp")).c_str());
    reader->Update();
    vtkPointData* pd = reader->GetOutput()->GetPointData();
    double bonds = 0.0, strength = 0.0;
    for (vtkIdType i = 0; i < pd->GetNumberOfTuples(); ++i) {
        bonds += pd->GetArray("bonds")->GetTuple1(i);
        strength += pd->GetArray("bond_strength_sum")->GetTuple1(i);
        EXPECT_EQ(pd->GetArray("phase")->GetTuple1(i), 1);  // compress
    }
    EXPECT_EQ(bonds, 2.0 * s.bonds.aliveCount());
    EXPECT_NEAR(strength, 2.0 * s.bonds.totalBreakForce(), 1e-12 * strength);
}

TEST(DieOutputs, AFieldFrameRecordsEveryEventOfItsInstant) {
    // The fill ends and the compression starts at one instant: one field frame, both events.
    const SmallDieRun& run = SmallDieRun::get();
    std::vector<std::string> events;
    for (int k = 0; k < run.fieldFrames; ++k)
        events.push_back(
            readFieldsVdb((run.dir / "fields" / run.frame("bond_strength", k, "vdb")).string())
                .metadata.at("event"));
    EXPECT_EQ(std::count(events.begin(), events.end(), "end_of_fill,start_of_compression"), 1)
        << ::testing::PrintToString(events);
    EXPECT_EQ(std::count(events.begin(), events.end(), "start_of_compression"), 0);
    EXPECT_EQ(events.back(), "end_of_cycle");
}

TEST(DieOutputs, FieldFileReadsBackWithUnitsMetadataAndConservedIntegrals) {
    const SmallDieRun& run = SmallDieRun::get();
    const State& s = run.sim->state();
    const VdbFileSummary f = readFieldsVdb(
        (run.dir / "fields" / run.frame("bond_strength", run.fieldFrames - 1, "vdb")).string());
    EXPECT_EQ(f.metadata.at("run_name"), "small_die");
    EXPECT_EQ(f.metadata.at("event"), "end_of_cycle");
    EXPECT_NEAR(std::stod(f.metadata.at("time_s")), s.time, 1e-6 * s.time);
    double d = 0.0, volume = 0.0;
    for (double r : s.particles.radius) {
        d += 2.0 * r / s.particles.size();
        volume += sphereVolume(r);
    }
    EXPECT_NEAR(std::stod(f.metadata.at("kernel_fwhm_m")), d, 1e-6 * d);
    const std::map<std::string, std::string> units = {{"bond_strength_density", "N/m^3"},
                                                      {"bond_density", "1/m^3"},
                                                      {"mean_bond_strength", "N"},
                                                      {"solid_fraction", "1"},
                                                      {"tablet_mask", "1"}};
    ASSERT_EQ(f.grids.size(), 5u);
    std::map<std::string, VdbGridSummary> byName;
    for (const VdbGridSummary& g : f.grids) {
        EXPECT_EQ(g.units, units.at(g.name)) << g.name;
        EXPECT_FALSE(g.quantity.empty()) << g.name;
        EXPECT_NE(g.kernel.find("renormalized"), std::string::npos) << g.name;
        EXPECT_NEAR(g.voxelSize, 0.25 * d, 1e-9 * d) << g.name;
        byName[g.name] = g;
    }
    // Conservation: ΣF_BMax and the bond count to the float32 voxels' rounding; the solid volume
    // in the die (the lens-corrected sum of docs/model.md §9, which the sampled union of the
    // spheres exceeds by their triple overlaps) and the die's volume under the top within 0.5 %.
    EXPECT_NEAR(byName.at("bond_strength_density").integral / s.bonds.totalBreakForce(), 1.0, 1e-4);
    EXPECT_NEAR(byName.at("bond_density").integral / s.bonds.aliveCount(), 1.0, 1e-4);
    const double floorZ = s.walls[kLowerPunch].point.z(), radius = s.walls[kDieWall].radius;
    double topZ = floorZ;
    for (int i = 0; i < s.particles.size(); ++i)
        topZ = std::max(topZ, s.particles.position(2, i) + s.particles.radius[i]);
    if (s.walls[kUpperPunch].enabled) topZ = std::min(topZ, s.walls[kUpperPunch].point.z());
    EXPECT_NEAR(byName.at("solid_fraction").integral / solidVolumeInDie(s, radius, floorZ, topZ),
                1.0, 5e-3);
    EXPECT_NEAR(byName.at("tablet_mask").integral / (kPi * radius * radius * (topZ - floorZ)), 1.0,
                5e-3);
    EXPECT_LT(byName.at("solid_fraction").integral, volume);  // the overlaps count once
    // The mean bond strength never exceeds the strongest bond.
    double strongest = 0.0;
    for (int b : s.bonds.byKey()) strongest = std::max(strongest, s.bonds.breakForce[b]);
    EXPECT_LE(byName.at("mean_bond_strength").maxValue, strongest * (1.0 + 1e-6));
}

TEST(DieOutputs, RhMapIsMirroredAboutTheAxis) {
    const SmallDieRun& run = SmallDieRun::get();
    vtkNew<vtkXMLImageDataReader> reader;
    reader->SetFileName(
        (run.dir / "fields" / run.frame("rh_map", run.fieldFrames - 1, "vti")).c_str());
    reader->Update();
    vtkImageData* im = reader->GetOutput();
    int dims[3];
    im->GetDimensions(dims);
    const double radius = 0.5 * run.config.die.diameter;
    const double spacing = im->GetSpacing()[0];
    EXPECT_EQ(dims[0], 2 * static_cast<int>(std::ceil(radius / spacing)));
    EXPECT_EQ(dims[2], 1);
    EXPECT_NEAR(im->GetOrigin()[0], -(0.5 * dims[0] - 0.5) * spacing, 1e-12);
    for (const char* name : {"bond_strength_density", "bond_density", "mean_bond_strength",
                             "solid_fraction", "nearest_bonds_strength"}) {
        vtkDataArray* a = im->GetPointData()->GetArray(name);
        ASSERT_NE(a, nullptr) << name;
        double total = 0.0;
        for (int j = 0; j < dims[1]; ++j)
            for (int c = 0; c < dims[0] / 2; ++c) {
                EXPECT_EQ(a->GetTuple1(j * dims[0] + c),
                          a->GetTuple1(j * dims[0] + dims[0] - 1 - c));
                total += a->GetTuple1(j * dims[0] + c);
            }
        EXPECT_GT(total, 0.0) << name;
    }
    // The CSV holds the r ≥ 0 half: one row per (r, h) point plus the header.
    const std::string csv =
        readText(run.dir / "fields" / run.frame("rh_map", run.fieldFrames - 1, "csv"));
    EXPECT_EQ(csv.substr(0, csv.find('\n')),
              "r_m,h_m,bond_strength_density,bond_density,mean_bond_strength,solid_fraction,"
              "nearest_bonds_strength");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + dims[0] / 2 * dims[1]);
}

TEST(DieOutputs, TruncatedFieldFileIsReportedNotHalfRead) {
    const SmallDieRun& run = SmallDieRun::get();
    const fs::path good = run.dir / "fields" / run.frame("bond_strength", 0, "vdb");
    const fs::path bad = run.dir / "truncated.vdb";
    fs::copy_file(good, bad, fs::copy_options::overwrite_existing);
    fs::resize_file(bad, fs::file_size(good) / 2);
    try {
        readFieldsVdb(bad.string());
        FAIL() << "a truncated file was read";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated.vdb"), std::string::npos) << e.what();
    }
}
