// io/vtk_writer.cpp — particle and wall frames as VTK PolyData (.vtp) with .pvd time-series
// indexes.
#include "io/vtk_writer.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "core/errors.h"
#include "io/output_file.h"
#include "io/vtk_xml.h"

namespace tabletsim {

namespace fs = std::filesystem;

PvdIndex::PvdIndex(std::string directory, std::string name)
    : mDirectory(std::move(directory)), mName(std::move(name)) {}

void PvdIndex::add(double time, const std::string& relativeFile) {
    mEntries.emplace_back(time, relativeFile);
    write();
}

void PvdIndex::write() const {
    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n"
      << "  <Collection>\n";
    for (const auto& [t, file] : mEntries)
        o << "    <DataSet timestep=\"" << std::setprecision(17) << t << "\" part=\"0\" file=\""
          << file << "\"/>\n";
    o << "  </Collection>\n</VTKFile>\n";
    writeFileAtomically(mDirectory + "/" + mName, o.str());
}

namespace {

void addFieldData(vtkPolyData* pd, const Frame& frame, const std::string& runName) {
    vtkNew<vtkDoubleArray> time;
    time->SetName("TimeValue");
    time->InsertNextValue(frame.state.time);
    pd->GetFieldData()->AddArray(time);
    vtkNew<vtkStringArray> name;
    name->SetName("RunName");
    name->InsertNextValue(runName);
    pd->GetFieldData()->AddArray(name);
    vtkNew<vtkStringArray> phase;
    phase->SetName("Phase");
    phase->InsertNextValue(frame.phase);
    pd->GetFieldData()->AddArray(phase);
}

void writePolyData(vtkPolyData* pd, const std::string& path) {
    writeVtkXmlAtomically<vtkXMLPolyDataWriter>(pd, path);
}

vtkNew<vtkDoubleArray> vectorArray(const char* name, const Matrix3X& m) {
    vtkNew<vtkDoubleArray> a;
    a->SetName(name);
    a->SetNumberOfComponents(3);
    a->SetNumberOfTuples(m.cols());
    for (Eigen::Index i = 0; i < m.cols(); ++i) a->SetTuple3(i, m(0, i), m(1, i), m(2, i));
    return a;
}

}  // namespace

int phaseCode(const std::string& phase) {
    if (phase == "fill") return 0;
    if (phase == "compress") return 1;
    if (phase == "free") return 2;
    return -1;
}

void writeParticlesVtp(const std::string& path, const Frame& frame, const std::string& runName) {
    const ParticleStore& p = frame.state.particles;
    const int n = p.size();
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(n);
    vtkNew<vtkCellArray> verts;
    for (int i = 0; i < n; ++i) {
        points->SetPoint(i, p.position(0, i), p.position(1, i), p.position(2, i));
        const vtkIdType id = i;
        verts->InsertNextCell(1, &id);
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(points);
    pd->SetVerts(verts);
    vtkNew<vtkIntArray> ids;
    ids->SetName("id");
    vtkNew<vtkDoubleArray> radius;
    radius->SetName("radius");
    vtkNew<vtkIntArray> coordination;
    coordination->SetName("coordination");
    for (int i = 0; i < n; ++i) {
        ids->InsertNextValue(p.id[i]);
        radius->InsertNextValue(p.radius[i]);
        const auto& c = frame.coordination;
        coordination->InsertNextValue(static_cast<size_t>(i) < c.size() ? c[i] : 0);
    }
    pd->GetPointData()->AddArray(ids);
    pd->GetPointData()->AddArray(radius);
    pd->GetPointData()->AddArray(vectorArray("velocity", p.velocity));
    pd->GetPointData()->AddArray(vectorArray("angular_velocity", p.angularVelocity));
    pd->GetPointData()->AddArray(vectorArray("force", p.force));
    pd->GetPointData()->AddArray(coordination);
    if (frame.fragment) {
        // Breaking tests: the piece of the bond graph each particle belongs to, 0 = the heaviest.
        vtkNew<vtkIntArray> fragment;
        fragment->SetName("fragment");
        for (int i = 0; i < n; ++i) fragment->InsertNextValue((*frame.fragment)[i]);
        pd->GetPointData()->AddArray(fragment);
    }

    // Bonds per particle and the sum of their F_BMax, accumulated in key order.
    vtkNew<vtkIntArray> bondCount;
    bondCount->SetName("bonds");
    bondCount->SetNumberOfTuples(n);
    bondCount->Fill(0);
    vtkNew<vtkDoubleArray> bondStrength;
    bondStrength->SetName("bond_strength_sum");
    bondStrength->SetNumberOfTuples(n);
    bondStrength->Fill(0.0);
    const BondStore& bonds = frame.state.bonds;
    const std::vector<int> indexOfId = indexById(p);
    for (int b : bonds.byKey())
        for (ParticleId id : {bonds.idA[b], bonds.idB[b]}) {
            const int i = indexOfId[id];
            bondCount->SetValue(i, bondCount->GetValue(i) + 1);
            bondStrength->SetValue(i, bondStrength->GetValue(i) + bonds.breakForce[b]);
        }
    pd->GetPointData()->AddArray(bondCount);
    pd->GetPointData()->AddArray(bondStrength);
    vtkNew<vtkIntArray> phase;
    phase->SetName("phase");
    phase->SetNumberOfTuples(n);
    phase->Fill(phaseCode(frame.phase));
    pd->GetPointData()->AddArray(phase);
    pd->GetPointData()->SetActiveScalars("radius");
    addFieldData(pd, frame, runName);
    writePolyData(pd, path);
}

void writeWallsVtp(const std::string& path, const Frame& frame, const std::string& runName) {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> polys;
    vtkNew<vtkIntArray> wallIndex;
    wallIndex->SetName("wall");
    vtkNew<vtkDoubleArray> normalForce;
    normalForce->SetName("normal_force");
    constexpr int kSegments = 64;
    // Extent for drawing: the punches' span and the particles' height range.
    double zLo = 0.0, zHi = 0.0, radius = 0.0;
    const ParticleStore& p = frame.state.particles;
    for (int i = 0; i < p.size(); ++i) zHi = std::max(zHi, p.position(2, i) + p.radius[i]);
    for (const Wall& w : frame.state.walls)
        if (w.kind == Wall::Kind::kCylinder) radius = std::max(radius, w.radius);
    if (radius == 0.0) radius = std::max(1e-3, zHi);
    for (size_t wi = 0; wi < frame.state.walls.size(); ++wi) {
        const Wall& w = frame.state.walls[wi];
        if (w.kind == Wall::Kind::kPlane && w.enabled) {
            zLo = std::min(zLo, w.point.z());
            zHi = std::max(zHi, w.point.z());
        }
    }
    for (size_t wi = 0; wi < frame.state.walls.size(); ++wi) {
        const Wall& w = frame.state.walls[wi];
        if (!w.enabled) continue;
        const vtkIdType base = points->GetNumberOfPoints();
        if (w.kind == Wall::Kind::kCylinder) {
            const double z0 = std::isfinite(w.zMin) ? w.zMin : zLo;
            const double z1 = std::isfinite(w.zMax) ? w.zMax : zHi;
            for (int s = 0; s < kSegments; ++s) {
                const double phi = 2.0 * kPi * s / kSegments;
                const double x = w.point.x() + w.radius * std::cos(phi),
                             y = w.point.y() + w.radius * std::sin(phi);
                points->InsertNextPoint(x, y, z0);
                points->InsertNextPoint(x, y, z1);
            }
            for (int s = 0; s < kSegments; ++s) {
                const vtkIdType a = base + 2 * s, b = base + 2 * ((s + 1) % kSegments);
                const vtkIdType quad[4] = {a, b, b + 1, a + 1};
                polys->InsertNextCell(4, quad);
                wallIndex->InsertNextValue(static_cast<int>(wi));
                normalForce->InsertNextValue(w.normalForce);
            }
        } else {
            // A disc of the die's radius (or a square patch for free planes) on the plane.
            const Vec3 nrm = w.normal;
            const Vec3 u =
                (std::abs(nrm.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(nrm).normalized();
            const Vec3 v = nrm.cross(u);
            const Vec3 centre = w.point;
            std::vector<vtkIdType> ring;
            for (int s = 0; s < kSegments; ++s) {
                const double phi = 2.0 * kPi * s / kSegments;
                const Vec3 x = centre + radius * (std::cos(phi) * u + std::sin(phi) * v);
                ring.push_back(points->InsertNextPoint(x.x(), x.y(), x.z()));
            }
            polys->InsertNextCell(static_cast<vtkIdType>(ring.size()), ring.data());
            wallIndex->InsertNextValue(static_cast<int>(wi));
            normalForce->InsertNextValue(w.normalForce);
        }
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(points);
    pd->SetPolys(polys);
    pd->GetCellData()->AddArray(wallIndex);
    pd->GetCellData()->AddArray(normalForce);
    addFieldData(pd, frame, runName);
    writePolyData(pd, path);
}

void writeBondsVtp(const std::string& path, const Frame& frame, const std::string& runName,
                   const std::vector<BrokenBond>& brokenSinceLastFrame) {
    const ParticleStore& p = frame.state.particles;
    const BondStore& bonds = frame.state.bonds;
    const std::vector<int> indexOfId = indexById(p);
    const std::vector<int> live = bonds.byKey();
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    vtkNew<vtkCellArray> lines;
    auto array = [](const char* name) {
        vtkNew<vtkDoubleArray> a;
        a->SetName(name);
        return a;
    };
    auto fBMax = array("F_BMax"), area = array("A_s"), rf = array("R_f"), rr = array("R_r"),
         force = array("force"), formed = array("formation_time");
    vtkNew<vtkIntArray> reformings, broken, idA, idB;
    reformings->SetName("reformings");
    broken->SetName("broken");
    idA->SetName("id_a");
    idB->SetName("id_b");
    auto addLine = [&](ParticleId a, ParticleId b) {
        const Vec3 xa = p.position.col(indexOfId[a]), xb = p.position.col(indexOfId[b]);
        const vtkIdType ends[2] = {points->InsertNextPoint(xa.x(), xa.y(), xa.z()),
                                   points->InsertNextPoint(xb.x(), xb.y(), xb.z())};
        lines->InsertNextCell(2, ends);
        idA->InsertNextValue(a);
        idB->InsertNextValue(b);
    };
    for (int b : live) {
        addLine(bonds.idA[b], bonds.idB[b]);
        fBMax->InsertNextValue(bonds.breakForce[b]);
        area->InsertNextValue(bonds.area[b]);
        rf->InsertNextValue(bonds.formDistance[b]);
        rr->InsertNextValue(bonds.relaxedDistance[b]);
        force->InsertNextValue(bonds.force[b]);
        formed->InsertNextValue(bonds.formTime[b]);
        reformings->InsertNextValue(bonds.reformCount[b]);
        broken->InsertNextValue(0);
    }
    // Bonds that broke since the previous frame: drawn between the particles' current centres,
    // flagged broken = 1, with the F_BMax they had; their other arrays are 0.
    for (const BrokenBond& bb : brokenSinceLastFrame) {
        if (indexOfId[bb.idA] < 0 || indexOfId[bb.idB] < 0) continue;
        addLine(bb.idA, bb.idB);
        fBMax->InsertNextValue(bb.breakForce);
        for (vtkDoubleArray* a : {area.Get(), rf.Get(), rr.Get(), force.Get()})
            a->InsertNextValue(0.0);
        formed->InsertNextValue(0.0);
        reformings->InsertNextValue(0);
        broken->InsertNextValue(1);
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(points);
    pd->SetLines(lines);
    for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{fBMax, area, rf, rr, force, formed,
                                                                reformings, broken, idA, idB})
        pd->GetCellData()->AddArray(a);
    pd->GetCellData()->SetActiveScalars("F_BMax");
    addFieldData(pd, frame, runName);
    writePolyData(pd, path);
}

VtkFrameWriter::VtkFrameWriter(std::string runDirectory, std::string runName)
    : mDir(std::move(runDirectory)),
      mRunName(std::move(runName)),
      mParticles(mDir, "particles.pvd"),
      mBonds(mDir, "bonds.pvd"),
      mWalls(mDir, "walls.pvd") {
    fs::create_directories(mDir + "/particles");
    fs::create_directories(mDir + "/bonds");
    fs::create_directories(mDir + "/walls");
}

void VtkFrameWriter::write(const Frame& frame) {
    const auto start = std::chrono::steady_clock::now();
    struct AddElapsed {
        std::chrono::steady_clock::time_point start;
        double& total;
        ~AddElapsed() {
            total +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        }
    } timer{start, mSeconds};
    // An event frame at the instant of the previous frame replaces it (one frame per time).
    const bool sameInstant = mFrame > 0 && mParticles.entries().back().first == frame.state.time;
    const int number = sameInstant ? mFrame - 1 : mFrame;
    char name[64];
    std::snprintf(name, sizeof name, "%06d.vtp", number);
    const std::string particleFile = std::string("particles/particles_") + name;
    const std::string bondFile = std::string("bonds/bonds_") + name;
    const std::string wallFile = std::string("walls/walls_") + name;
    const auto& log = frame.state.bonds.brokenLog;
    if (!sameInstant) mBrokenFrom = mBrokenSeen;
    mBrokenFrom = std::min(mBrokenFrom, log.size());
    const std::vector<BrokenBond> brokenSince(
        log.begin() + static_cast<std::ptrdiff_t>(mBrokenFrom), log.end());
    mBrokenSeen = log.size();
    writeParticlesVtp(mDir + "/" + particleFile, frame, mRunName);
    writeBondsVtp(mDir + "/" + bondFile, frame, mRunName, brokenSince);
    writeWallsVtp(mDir + "/" + wallFile, frame, mRunName);
    if (!frame.event.empty()) {
        mEvents.push_back({frame.event, frame.state.time, number});
        writeEventIndex();
    }
    if (sameInstant) return;
    mParticles.add(frame.state.time, particleFile);
    mBonds.add(frame.state.time, bondFile);
    mWalls.add(frame.state.time, wallFile);
    ++mFrame;
}

nlohmann::json VtkFrameWriter::save() const {
    nlohmann::json events = nlohmann::json::array();
    for (const Event& e : mEvents) events.push_back({e.name, e.time, e.frame});
    return {{"frame", mFrame},
            {"broken_seen", mBrokenSeen},
            {"broken_from", mBrokenFrom},
            {"seconds", mSeconds},
            {"events", events},
            {"particles", mParticles.entries()},
            {"bonds", mBonds.entries()},
            {"walls", mWalls.entries()}};
}

void VtkFrameWriter::restore(const nlohmann::json& j) {
    mFrame = j.at("frame").get<int>();
    mBrokenSeen = j.at("broken_seen").get<std::size_t>();
    mBrokenFrom = j.at("broken_from").get<std::size_t>();
    mSeconds = j.at("seconds").get<double>();
    mEvents.clear();
    for (const auto& e : j.at("events"))
        mEvents.push_back({e.at(0).get<std::string>(), e.at(1).get<double>(), e.at(2).get<int>()});
    mParticles.setEntries(j.at("particles").get<PvdEntries>());
    mBonds.setEntries(j.at("bonds").get<PvdEntries>());
    mWalls.setEntries(j.at("walls").get<PvdEntries>());
    writeEventIndex();
}

void VtkFrameWriter::writeEventIndex() const {
    nlohmann::json events = nlohmann::json::array();
    for (const Event& e : mEvents)
        events.push_back({{"event", e.name}, {"time", e.time}, {"frame", e.frame}});
    writeFileAtomically(mDir + "/events.json", nlohmann::json{{"events", events}}.dump(2) + "\n");
}

}  // namespace tabletsim
