// io/field_writer.cpp — field frames: OpenVDB grids, (r, h) maps as .vti and .csv, and indexes.
#include "io/field_writer.h"

#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkStringArray.h>
#include <vtkXMLImageDataWriter.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "core/errors.h"
#include "io/output_file.h"
#include "io/vdb_file.h"
#include "io/vtk_xml.h"
#include "scenario/die.h"

namespace tabletsim {

namespace fs = std::filesystem;

void writeRhMapVti(const std::string& path, const RhMap& map, double time,
                   const FrameFileInfo& info) {
    vtkNew<vtkImageData> image;
    // Columns at x = ±r_i: index c = 0 … 2·nr−1 maps to x = (c − nr + ½)·Δ.
    image->SetDimensions(2 * map.nr, map.nh, 1);
    image->SetSpacing(map.spacing, map.spacing, map.spacing);
    image->SetOrigin((-map.nr + 0.5) * map.spacing, 0.5 * map.spacing, 0.0);
    for (std::size_t m = 0; m < map.names.size(); ++m) {
        vtkNew<vtkDoubleArray> a;
        a->SetName(map.names[m].c_str());
        a->SetNumberOfTuples(static_cast<vtkIdType>(2 * map.nr) * map.nh);
        for (int j = 0; j < map.nh; ++j)
            for (int c = 0; c < 2 * map.nr; ++c) {
                const int i = c < map.nr ? map.nr - 1 - c : c - map.nr;
                a->SetValue(static_cast<vtkIdType>(j) * 2 * map.nr + c,
                            map.values[m][j * map.nr + i]);
            }
        image->GetPointData()->AddArray(a);
    }
    image->GetPointData()->SetActiveScalars("mean_bond_strength");
    vtkNew<vtkDoubleArray> t;
    t->SetName("TimeValue");
    t->InsertNextValue(time);
    image->GetFieldData()->AddArray(t);
    vtkNew<vtkStringArray> name;
    name->SetName("RunName");
    name->InsertNextValue(info.runName);
    image->GetFieldData()->AddArray(name);
    ArrayUnits units;
    for (const std::string& n : map.names)
        units.push_back({n, n == "bond_strength_density" ? "N/m^3 (simulated N)"
                            : n == "bond_density"        ? "1/m^3"
                            : n == "solid_fraction"      ? "-"
                                                         : kSimulatedNewton});
    addUnits(image, units, info.forceScale);

    writeVtkXmlAtomically<vtkXMLImageDataWriter>(image, path);
}

void writeRhMapCsv(const std::string& path, const RhMap& map) {
    std::ostringstream o;
    o << "r_m,h_m";
    for (const std::string& n : map.names) o << ',' << n;
    o << '\n' << std::setprecision(10);
    for (int j = 0; j < map.nh; ++j)
        for (int i = 0; i < map.nr; ++i) {
            o << map.r(i) << ',' << map.h(j);
            for (const auto& v : map.values) o << ',' << v[j * map.nr + i];
            o << '\n';
        }
    writeFileAtomically(path, o.str());
}

FieldFrameWriter::FieldFrameWriter(std::string runDirectory, FrameFileInfo info,
                                   FieldSettings settings, double interval)
    : mDir(std::move(runDirectory)),
      mInfo(std::move(info)),
      mSettings(settings),
      mInterval(interval),
      mMaps(mDir, "rh_maps.pvd") {
    fs::create_directories(mDir + "/fields");
}

void FieldFrameWriter::write(const Frame& frame) {
    const double t = frame.state.time;
    if (frame.event.empty()) {
        if (frame.phase == "fill") return;  // periodic field frames only while pressing
        if (mInterval <= 0.0 || t + 1e-9 * mInterval < mNext) return;
        while (mNext <= t + 1e-9 * mInterval) mNext += mInterval;
    }
    const auto start = std::chrono::steady_clock::now();
    const State& s = frame.state;
    const Wall& die = s.walls[kDieWall];
    const double floorZ = s.walls[kLowerPunch].point.z();
    double topZ = floorZ;
    for (int i = 0; i < s.particles.size(); ++i)
        topZ = std::max(topZ, s.particles.position(2, i) + s.particles.radius[i]);
    if (s.walls[kUpperPunch].enabled) topZ = std::min(topZ, s.walls[kUpperPunch].point.z());
    // The tablet of this frame: the fields lie inside it alone (docs/model.md §8).
    const TabletRegion tablet{die.point.x(), die.point.y(), die.radius, floorZ, topZ};
    const BondFields fields = coarseGrain(s, mSettings, &tablet);
    const RhMap map =
        azimuthalMap(fields, s, die.point.x(), die.point.y(), die.radius, floorZ, topZ);

    // An event at the instant of the previous field frame replaces it (one frame per time), and
    // the frame records every event of that instant (end_of_fill,start_of_compression).
    const bool sameInstant = !mVdbFiles.empty() && mVdbFiles.back().first == t;
    std::string events = frame.event;
    if (sameInstant && !mLastEvents.empty())
        events = events.empty() ? mLastEvents : mLastEvents + "," + events;
    mLastEvents = events;
    char number[32];
    std::snprintf(number, sizeof number, "%06d", sameInstant ? mFrame - 1 : mFrame);
    const std::string vdb = std::string("fields/bond_strength_") + number + ".vdb";
    const std::string vti = std::string("fields/rh_map_") + number + ".vti";
    const std::string csv = std::string("fields/rh_map_") + number + ".csv";
    writeFieldsVdb(mDir + "/" + vdb, fields, {mInfo.runName, t, frame.phase, events});
    writeRhMapVti(mDir + "/" + vti, map, t, mInfo);
    writeRhMapCsv(mDir + "/" + csv, map);
    mSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (sameInstant) return;
    mMaps.add(t, vti);
    mVdbFiles.emplace_back(t, vdb);
    writeSeriesIndex();
    ++mFrame;
}

nlohmann::json FieldFrameWriter::save() const {
    return {{"frame", mFrame},       {"next", mNext},           {"seconds", mSeconds},
            {"events", mLastEvents}, {"maps", mMaps.entries()}, {"vdb", mVdbFiles}};
}

void FieldFrameWriter::restore(const nlohmann::json& j) {
    mFrame = j.at("frame").get<int>();
    mNext = j.at("next").get<double>();
    mSeconds = j.at("seconds").get<double>();
    mLastEvents = j.value("events", "");
    mMaps.setEntries(j.at("maps").get<PvdEntries>());
    mVdbFiles = j.at("vdb").get<PvdEntries>();
    writeSeriesIndex();
}

void FieldFrameWriter::writeSeriesIndex() const {
    // ParaView's JSON file-series layout.
    nlohmann::json files = nlohmann::json::array();
    for (const auto& [time, name] : mVdbFiles) files.push_back({{"name", name}, {"time", time}});
    const nlohmann::json index{{"file-series-version", "1.0"}, {"files", files}};
    writeFileAtomically(mDir + "/fields.vdbseries", index.dump(2) + "\n");
}

}  // namespace tabletsim
