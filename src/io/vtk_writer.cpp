// io/vtk_writer.cpp — particle and wall frames as VTK PolyData (.vtp) with .pvd time-series
// indexes.
#include "io/vtk_writer.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include "analysis/contact_stress.h"
#include "analysis/punch_pressure.h"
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

void addFieldData(vtkDataObject* pd, const Frame& frame, const FrameFileInfo& info,
                  const ArrayUnits& units) {
    vtkNew<vtkDoubleArray> time;
    time->SetName("TimeValue");
    time->InsertNextValue(frame.state.time);
    pd->GetFieldData()->AddArray(time);
    vtkNew<vtkStringArray> name;
    name->SetName("RunName");
    name->InsertNextValue(info.runName);
    pd->GetFieldData()->AddArray(name);
    vtkNew<vtkStringArray> phase;
    phase->SetName("Phase");
    phase->InsertNextValue(frame.phase);
    pd->GetFieldData()->AddArray(phase);
    addUnits(pd, units, info.forceScale);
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

void writeParticlesVtp(const std::string& path, const Frame& frame, const FrameFileInfo& info) {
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

    // What the contacts do to each particle (docs/model.md §14).
    const ParticleStress stress = particleStress(p, frame.contacts);
    vtkNew<vtkDoubleArray> forceSum, tensor, pressureArray, vonMisesArray;
    forceSum->SetName("contact_force_sum");
    tensor->SetName("stress");
    tensor->SetNumberOfComponents(9);
    tensor->SetNumberOfTuples(n);
    pressureArray->SetName("pressure");
    vonMisesArray->SetName("von_mises");
    for (int i = 0; i < n; ++i) {
        forceSum->InsertNextValue(stress.forceSum[i]);
        const Matrix3& t = stress.stress[i];
        const double row[9] = {t(0, 0), t(0, 1), t(0, 2), t(1, 0), t(1, 1),
                               t(1, 2), t(2, 0), t(2, 1), t(2, 2)};
        tensor->SetTuple(i, row);
        pressureArray->InsertNextValue(pressure(t));
        vonMisesArray->InsertNextValue(vonMises(t));
    }
    for (vtkDataArray* a :
         std::initializer_list<vtkDataArray*>{forceSum, tensor, pressureArray, vonMisesArray})
        pd->GetPointData()->AddArray(a);
    pd->GetPointData()->SetActiveScalars("radius");
    addFieldData(pd, frame, info,
                 {{"id", "-"},
                  {"radius", "m"},
                  {"velocity", "m/s"},
                  {"angular_velocity", "rad/s"},
                  {"force", kSimulatedNewton + ", the net force"},
                  {"coordination", "- (particle-particle contacts)"},
                  {"fragment", "- (breaking tests: 0 = the heaviest piece)"},
                  {"bonds", "-"},
                  {"bond_strength_sum", kSimulatedNewton},
                  {"phase", "- (0 fill, 1 compress, 2 free, -1 after the cycle)"},
                  {"contact_force_sum", kSimulatedNewton},
                  {"stress", kSimulatedPascal + ", tension positive"},
                  {"pressure", kSimulatedPascal + ", compression positive"},
                  {"von_mises", kSimulatedPascal}});
    writePolyData(pd, path);
}

void writeWallsVtp(const std::string& path, const Frame& frame, const FrameFileInfo& info) {
    vtkNew<vtkPoints> points;
    vtkNew<vtkCellArray> polys;
    vtkNew<vtkIntArray> wallIndex;
    wallIndex->SetName("wall");
    vtkNew<vtkStringArray> wallName;
    wallName->SetName("wall_name");
    vtkNew<vtkIntArray> isPlane;
    isPlane->SetName("plane");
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
                wallName->InsertNextValue(w.name);
                isPlane->InsertNextValue(0);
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
            wallName->InsertNextValue(w.name);
            isPlane->InsertNextValue(1);
            normalForce->InsertNextValue(w.normalForce);
        }
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(points);
    pd->SetPolys(polys);
    pd->GetCellData()->AddArray(wallIndex);
    pd->GetCellData()->AddArray(wallName);
    pd->GetCellData()->AddArray(isPlane);
    pd->GetCellData()->AddArray(normalForce);
    // Every wall's name by index (a disabled wall draws no cell but keeps its index).
    vtkNew<vtkStringArray> names;
    names->SetName("WallNames");
    for (const Wall& w : frame.state.walls) names->InsertNextValue(w.name);
    pd->GetFieldData()->AddArray(names);
    addFieldData(pd, frame, info,
                 {{"wall", "- (index into WallNames)"},
                  {"wall_name", "-"},
                  {"plane", "- (1 a plane: punch or platen; 0 the die's bore)"},
                  {"normal_force", kSimulatedNewton}});
    writePolyData(pd, path);
}

void writeBondsVtp(const std::string& path, const Frame& frame, const FrameFileInfo& info,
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
         force = array("force"), formed = array("formation_time"), overlap = array("overlap"),
         loadRatio = array("load_ratio");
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
        const int ia = indexOfId[bonds.idA[b]], ib = indexOfId[bonds.idB[b]];
        overlap->InsertNextValue(p.radius[ia] + p.radius[ib] -
                                 (p.position.col(ib) - p.position.col(ia)).norm());
        // Tension over strength: 1 is where the bond breaks (docs/model.md §4).
        loadRatio->InsertNextValue(-bonds.force[b] / bonds.breakForce[b]);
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
        for (vtkDoubleArray* a :
             {area.Get(), rf.Get(), rr.Get(), force.Get(), overlap.Get(), loadRatio.Get()})
            a->InsertNextValue(0.0);
        formed->InsertNextValue(0.0);
        reformings->InsertNextValue(0);
        broken->InsertNextValue(1);
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(points);
    pd->SetLines(lines);
    for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{
             fBMax, area, rf, rr, force, overlap, loadRatio, formed, reformings, broken, idA, idB})
        pd->GetCellData()->AddArray(a);
    pd->GetCellData()->SetActiveScalars("F_BMax");
    addFieldData(pd, frame, info,
                 {{"F_BMax", kSimulatedNewton},
                  {"A_s", "m^2"},
                  {"R_f", "m"},
                  {"R_r", "m"},
                  {"force", kSimulatedNewton + ", repulsive positive"},
                  {"overlap", "m (negative: pulled apart)"},
                  {"load_ratio", "- (tension / F_BMax; 1 breaks)"},
                  {"formation_time", "s"},
                  {"reformings", "-"},
                  {"broken", "- (1: broke since the previous frame)"},
                  {"id_a", "-"},
                  {"id_b", "-"}});
    writePolyData(pd, path);
}

void writeContactsVtp(const std::string& path, const Frame& frame, const FrameFileInfo& info) {
    const ParticleStore& p = frame.state.particles;
    const std::vector<int> indexOfId = indexById(p);
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    vtkNew<vtkCellArray> lines;
    vtkNew<vtkDoubleArray> normalForce, tangentialForce, magnitude, overlap;
    normalForce->SetName("normal_force");
    tangentialForce->SetName("tangential_force");
    tangentialForce->SetNumberOfComponents(3);
    magnitude->SetName("force_magnitude");
    overlap->SetName("overlap");
    vtkNew<vtkIntArray> bonded, wall, idA, idB;
    bonded->SetName("bonded");
    wall->SetName("wall");
    idA->SetName("id_a");
    idB->SetName("id_b");
    for (const ContactForce& c : frame.contacts.contacts) {
        // A pair from centre to centre; a wall contact from the centre to the contact point.
        const Vec3 a = p.position.col(indexOfId[c.idA]);
        const Vec3 b = c.idB >= 0 ? Vec3(p.position.col(indexOfId[c.idB])) : c.point;
        const vtkIdType ends[2] = {points->InsertNextPoint(a.x(), a.y(), a.z()),
                                   points->InsertNextPoint(b.x(), b.y(), b.z())};
        lines->InsertNextCell(2, ends);
        normalForce->InsertNextValue(c.normalForce);
        tangentialForce->InsertNextTuple3(c.tangentialForce.x(), c.tangentialForce.y(),
                                          c.tangentialForce.z());
        magnitude->InsertNextValue(c.force.norm());
        overlap->InsertNextValue(c.overlap);
        bonded->InsertNextValue(c.bonded ? 1 : 0);
        wall->InsertNextValue(c.wall);
        idA->InsertNextValue(c.idA);
        idB->InsertNextValue(c.idB);
    }
    vtkNew<vtkPolyData> pd;
    pd->SetPoints(points);
    pd->SetLines(lines);
    for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{
             normalForce, tangentialForce, magnitude, overlap, bonded, wall, idA, idB})
        pd->GetCellData()->AddArray(a);
    pd->GetCellData()->SetActiveScalars("normal_force");
    addFieldData(pd, frame, info,
                 {{"normal_force", kSimulatedNewton + ", repulsive positive"},
                  {"tangential_force", kSimulatedNewton},
                  {"force_magnitude", kSimulatedNewton},
                  {"overlap", "m (negative: a bonded pair pulled apart)"},
                  {"bonded", "- (1: held by a bond)"},
                  {"wall", "- (index into the walls' WallNames; -1: a particle pair)"},
                  {"id_a", "-"},
                  {"id_b", "- (-1 for a wall)"}});
    writePolyData(pd, path);
}

namespace {

/// Index of the enabled wall of that name, or −1.
int enabledWall(const State& s, const std::string& name) {
    for (size_t w = 0; w < s.walls.size(); ++w)
        if (s.walls[w].name == name && s.walls[w].enabled) return static_cast<int>(w);
    return -1;
}

}  // namespace

bool writePunchPressureVti(const std::string& path, const Frame& frame, const FrameFileInfo& info) {
    const State& s = frame.state;
    const int die = enabledWall(s, "die");
    if (die < 0) return false;
    constexpr int kRings = 10, kPixels = 64;
    const double radius = s.walls[die].radius;
    std::vector<double> radiusById(indexById(s.particles).size(), 0.0);
    for (int i = 0; i < s.particles.size(); ++i)
        radiusById[s.particles.id[i]] = s.particles.radius[i];
    vtkNew<vtkImageData> image;
    image->SetDimensions(kPixels, kPixels, 1);
    const double h = 2.0 * radius / kPixels;
    image->SetSpacing(h, h, h);
    image->SetOrigin(-radius + 0.5 * h, -radius + 0.5 * h, 0.0);
    // MPa at the press: the simulated pressure over the force scale.
    const double toPressMPa = 1e-6 / info.forceScale;
    ArrayUnits units;
    vtkNew<vtkDoubleArray> inner, outer;
    inner->SetName("ring_inner_radius");
    outer->SetName("ring_outer_radius");
    for (int k = 0; k < kRings; ++k) {
        inner->InsertNextValue(radius * k / kRings);
        outer->InsertNextValue(radius * (k + 1) / kRings);
    }
    image->GetFieldData()->AddArray(inner);
    image->GetFieldData()->AddArray(outer);
    units.push_back({"ring_inner_radius", "m"});
    units.push_back({"ring_outer_radius", "m"});
    for (const std::string punch : {"upper_punch", "lower_punch"}) {
        const int w = enabledWall(s, punch);
        // A withdrawn punch touches nothing: the map of no contacts is zero.
        const PunchPressure pp = punchPressure(w >= 0 ? frame.contacts : ContactNetwork{}, w,
                                               radius, radiusById, kRings, kPixels);
        vtkNew<vtkDoubleArray> map;
        map->SetName((punch + "_pressure").c_str());
        map->SetNumberOfTuples(kPixels * kPixels);
        for (int k = 0; k < kPixels * kPixels; ++k) map->SetValue(k, pp.map[k] * toPressMPa);
        image->GetPointData()->AddArray(map);
        vtkNew<vtkDoubleArray> rings, force;
        rings->SetName((punch + "_ring_pressure").c_str());
        for (double v : pp.ringPressure) rings->InsertNextValue(v * toPressMPa);
        force->SetName((punch + "_force").c_str());
        force->InsertNextValue(pp.force);
        image->GetFieldData()->AddArray(rings);
        image->GetFieldData()->AddArray(force);
        units.push_back({punch + "_pressure", "MPa (press-equivalent), contact patches"});
        units.push_back({punch + "_ring_pressure", "MPa (press-equivalent), mean over each ring"});
        units.push_back({punch + "_force", kSimulatedNewton});
    }
    image->GetPointData()->SetActiveScalars("upper_punch_pressure");
    addFieldData(image, frame, info, units);
    writeVtkXmlAtomically<vtkXMLImageDataWriter>(image, path);
    return true;
}

VtkFrameWriter::VtkFrameWriter(std::string runDirectory, FrameFileInfo info)
    : mDir(std::move(runDirectory)),
      mInfo(std::move(info)),
      mParticles(mDir, "particles.pvd"),
      mBonds(mDir, "bonds.pvd"),
      mWalls(mDir, "walls.pvd"),
      mContacts(mDir, "contacts.pvd"),
      mPunchPressure(mDir, "punch_pressure.pvd") {
    for (const char* sub : {"particles", "bonds", "walls", "contacts", "punch_pressure"})
        fs::create_directories(mDir + "/" + sub);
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
    const std::string contactFile = std::string("contacts/contacts_") + name;
    char image[64];
    std::snprintf(image, sizeof image, "%06d.vti", number);
    const std::string pressureFile = std::string("punch_pressure/punch_pressure_") + image;
    const auto& log = frame.state.bonds.brokenLog;
    if (!sameInstant) mBrokenFrom = mBrokenSeen;
    mBrokenFrom = std::min(mBrokenFrom, log.size());
    const std::vector<BrokenBond> brokenSince(
        log.begin() + static_cast<std::ptrdiff_t>(mBrokenFrom), log.end());
    mBrokenSeen = log.size();
    writeParticlesVtp(mDir + "/" + particleFile, frame, mInfo);
    writeBondsVtp(mDir + "/" + bondFile, frame, mInfo, brokenSince);
    writeWallsVtp(mDir + "/" + wallFile, frame, mInfo);
    writeContactsVtp(mDir + "/" + contactFile, frame, mInfo);
    const bool pressed = writePunchPressureVti(mDir + "/" + pressureFile, frame, mInfo);
    if (!frame.event.empty()) {
        mEvents.push_back({frame.event, frame.state.time, number});
        writeEventIndex();
    }
    if (sameInstant) return;
    mParticles.add(frame.state.time, particleFile);
    mBonds.add(frame.state.time, bondFile);
    mWalls.add(frame.state.time, wallFile);
    mContacts.add(frame.state.time, contactFile);
    if (pressed) mPunchPressure.add(frame.state.time, pressureFile);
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
            {"walls", mWalls.entries()},
            {"contacts", mContacts.entries()},
            {"punch_pressure", mPunchPressure.entries()}};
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
    mContacts.setEntries(j.at("contacts").get<PvdEntries>());
    mPunchPressure.setEntries(j.at("punch_pressure").get<PvdEntries>());
    writeEventIndex();
}

void VtkFrameWriter::writeEventIndex() const {
    nlohmann::json events = nlohmann::json::array();
    for (const Event& e : mEvents)
        events.push_back({{"event", e.name}, {"time", e.time}, {"frame", e.frame}});
    writeFileAtomically(mDir + "/events.json", nlohmann::json{{"events", events}}.dump(2) + "\n");
}

}  // namespace tabletsim
