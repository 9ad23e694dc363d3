// io/vdb_file.cpp — coarse-grained fields to and from OpenVDB files.
#include "io/vdb_file.h"

#include <openvdb/io/Archive.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "core/errors.h"
#include "io/output_file.h"

namespace tabletsim {

namespace {

/// The bytes openvdb::io::File would write, made in memory (an Archive written to a seekable
/// stream, as File::write does to its file), so the file is written out whole and checked.
class MemoryArchive : public openvdb::io::Archive {
  public:
    std::string bytes(const openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta) const {
        std::ostringstream out(std::ios_base::out | std::ios_base::binary);
        Archive::write(out, grids, /*seekable=*/true, meta);
        return std::move(out).str();
    }
};

void initializeOnce() {
    static std::once_flag flag;
    std::call_once(flag, [] { openvdb::initialize(); });
}

struct GridSpec {
    const char* name;
    const char* units;
    const char* description;
    const std::vector<double>* values;
};

/// Walks the file's layout (header, file metadata, then each grid's descriptor, whose end offset
/// leads to the next) without trusting any length beyond the file's size. OpenVDB itself believes
/// the lengths it reads, so a truncated file can make it allocate and read for minutes; this check
/// rejects such a file first. Throws IoError.
void checkVdbLayout(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open the field file");
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::uint64_t>(in.tellg());
    in.seekg(0);
    auto fail = [&](const std::string& what) {
        throw IoError(path + ": not a complete OpenVDB file (" + what + ", file size " +
                      std::to_string(size) +
                      " bytes); it may be truncated — rerun the case to "
                      "regenerate it");
    };
    auto read = [&](void* dst, std::uint64_t n, const char* what) {
        if (static_cast<std::uint64_t>(in.tellg()) + n > size)
            fail(std::string("ends inside ") + what);
        in.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
        if (!in) fail(std::string("cannot read ") + what);
    };
    auto skipString = [&](const char* what) {
        std::uint32_t n = 0;
        read(&n, sizeof n, what);
        if (static_cast<std::uint64_t>(in.tellg()) + n > size)
            fail(std::string("ends inside ") + what);
        in.seekg(n, std::ios::cur);
    };
    std::int64_t magic = 0;
    read(&magic, sizeof magic, "the header");
    if (magic != 0x56444220) fail("no OpenVDB magic number");
    char header[4 * 3 + 1 + 36];  // version, library major, minor, offsets flag, UUID
    read(header, sizeof header, "the header");
    std::int32_t count = 0;
    read(&count, sizeof count, "the file metadata");
    for (std::int32_t m = 0; m < count; ++m) {
        skipString("a metadata name");
        skipString("a metadata type");
        skipString("a metadata value");
    }
    read(&count, sizeof count, "the grid count");
    for (std::int32_t g = 0; g < count; ++g) {
        skipString("a grid name");
        skipString("a grid type");
        skipString("a grid instance name");
        std::int64_t offsets[3];  // grid, block and end position
        read(offsets, sizeof offsets, "a grid descriptor");
        if (offsets[2] < 0 || static_cast<std::uint64_t>(offsets[2]) > size)
            fail("grid " + std::to_string(g) + " ends at byte " + std::to_string(offsets[2]));
        in.seekg(offsets[2]);
    }
}

}  // namespace

void writeFieldsVdb(const std::string& path, const BondFields& f, const FieldFileInfo& info) {
    initializeOnce();
    const VoxelGrid& g = f.grid;
    const double h = g.voxelSize;
    const openvdb::math::Transform::Ptr transform =
        openvdb::math::Transform::createLinearTransform(h);
    // Index of voxel (0,0,0): the origin lies on a multiple of h (analysis/fields.cpp).
    const openvdb::Coord first(static_cast<int>(std::lround(g.origin.x() / h)),
                               static_cast<int>(std::lround(g.origin.y() / h)),
                               static_cast<int>(std::lround(g.origin.z() / h)));
    const GridSpec specs[] = {
        {"bond_strength_density", "N/m^3",
         "sum over live bonds of F_BMax times the kernel at the bond's midpoint (simulated N)",
         &f.bondStrengthDensity},
        {"bond_density", "1/m^3", "sum over live bonds of the kernel at the bond's midpoint",
         &f.bondDensity},
        {"mean_bond_strength", "N",
         "bond_strength_density / bond_density where bonds are significant, else 0 (simulated N)",
         &f.meanBondStrength},
        {"solid_fraction", "1",
         "sum over particles of their overlap-corrected solid volume times the kernel at the "
         "centre",
         &f.solidFraction},
        {"tablet_mask", "1",
         "1 at voxels inside the tablet (the die bore between the lower punch and the upper punch "
         "or the bed's top), 0 outside; every other grid is 0 outside",
         &f.tabletMask},
    };
    char kernelText[160];
    std::snprintf(kernelText, sizeof kernelText,
                  "normalized gaussian, FWHM %.6g m (sigma %.6g m), truncated at 4 sigma%s",
                  f.kernelWidth, kernelSigma(f.kernelWidth),
                  f.tabletMask.empty() ? "" : ", cut to the tablet and renormalized there");
    openvdb::GridPtrVec grids;
    for (const GridSpec& s : specs) {
        if (s.values->empty()) continue;  // (the mask, where the fields have no region)
        openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
        grid->setName(s.name);
        grid->setTransform(transform->copy());
        grid->setGridClass(openvdb::GRID_FOG_VOLUME);
        grid->insertMeta("units", openvdb::StringMetadata(s.units));
        grid->insertMeta("quantity", openvdb::StringMetadata(s.description));
        grid->insertMeta("kernel", openvdb::StringMetadata(kernelText));
        auto acc = grid->getAccessor();
        for (int k = 0; k < g.nz; ++k)
            for (int j = 0; j < g.ny; ++j)
                for (int i = 0; i < g.nx; ++i) {
                    const double v = (*s.values)[g.index(i, j, k)];
                    if (v != 0.0) acc.setValue(first.offsetBy(i, j, k), static_cast<float>(v));
                }
        grids.push_back(grid);
    }
    openvdb::MetaMap meta;
    meta.insertMeta("run_name", openvdb::StringMetadata(info.runName));
    meta.insertMeta("time_s", openvdb::DoubleMetadata(info.time));
    meta.insertMeta("phase", openvdb::StringMetadata(info.phase));
    meta.insertMeta("event", openvdb::StringMetadata(info.event));
    meta.insertMeta("kernel", openvdb::StringMetadata("gaussian, truncated at 4 sigma"));
    meta.insertMeta("kernel_fwhm_m", openvdb::DoubleMetadata(f.kernelWidth));
    meta.insertMeta("kernel_sigma_m", openvdb::DoubleMetadata(kernelSigma(f.kernelWidth)));
    meta.insertMeta("voxel_size_m", openvdb::DoubleMetadata(h));
    meta.insertMeta("writer", openvdb::StringMetadata("tabletsim"));

    std::string bytes;
    try {
        bytes = MemoryArchive().bytes(grids, meta);
    } catch (const openvdb::Exception& e) {
        throw IoError(path + ": OpenVDB could not make the file in memory (" + e.what() + ")");
    }
    writeFileAtomically(path, bytes);
}

namespace {

/// Every FloatGrid of a checked field file, by name.
std::map<std::string, openvdb::FloatGrid::Ptr> readGrids(const std::string& path) {
    if (!std::filesystem::exists(path)) throw IoError(path + ": no such field file");
    checkVdbLayout(path);
    std::map<std::string, openvdb::FloatGrid::Ptr> grids;
    try {
        openvdb::io::File file(path);
        file.open();
        for (auto name = file.beginName(); name != file.endName(); ++name)
            if (const auto grid =
                    openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid(name.gridName())))
                grids[grid->getName()] = grid;
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError(path + ": OpenVDB cannot read it (" + e.what() + ")");
    }
    return grids;
}

}  // namespace

std::vector<VdbGridDifference> compareFieldFiles(const std::string& pathA,
                                                 const std::string& pathB) {
    initializeOnce();
    const auto gridsA = readGrids(pathA), gridsB = readGrids(pathB);
    std::map<std::string, int> names;
    for (const auto& [name, g] : gridsA) names[name] |= 1;
    for (const auto& [name, g] : gridsB) names[name] |= 2;
    std::vector<VdbGridDifference> out;
    for (const auto& [name, sides] : names) {
        VdbGridDifference d;
        d.name = name;
        d.inA = sides & 1;
        d.inB = sides & 2;
        if (sides != 3) {
            out.push_back(d);
            continue;
        }
        const openvdb::FloatGrid& a = *gridsA.at(name);
        const openvdb::FloatGrid& b = *gridsB.at(name);
        const double h = a.voxelSize()[0], hb = b.voxelSize()[0];
        double squaredA = 0.0, squaredDifference = 0.0;
        auto accB = b.getConstAccessor();
        for (auto v = a.cbeginValueOn(); v; ++v) {
            const double va = *v, vb = accB.getValue(v.getCoord());
            d.integralA += va;
            squaredA += va * va;
            squaredDifference += (vb - va) * (vb - va);
            d.maxA = std::max(d.maxA, std::abs(va));
            d.maxDifference = std::max(d.maxDifference, std::abs(vb - va));
        }
        auto accA = a.getConstAccessor();
        for (auto v = b.cbeginValueOn(); v; ++v) {
            const double vb = *v;
            d.integralB += vb;
            if (accA.isValueOn(v.getCoord())) continue;  // counted above
            squaredDifference += vb * vb;
            d.maxDifference = std::max(d.maxDifference, std::abs(vb));
        }
        // Sums first, each times its own voxel volume: equal grids give equal integrals.
        d.integralA *= h * h * h;
        d.integralB *= hb * hb * hb;
        d.normA = std::sqrt(squaredA);
        d.normDifference = std::sqrt(squaredDifference);
        out.push_back(d);
    }
    return out;
}

VdbFileSummary readFieldsVdb(const std::string& path) {
    initializeOnce();
    if (!std::filesystem::exists(path)) throw IoError(path + ": no such field file");
    checkVdbLayout(path);
    VdbFileSummary out;
    try {
        openvdb::io::File file(path);
        file.open();
        const openvdb::MetaMap::Ptr meta = file.getMetadata();
        for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it)
            if (const auto d = openvdb::DynamicPtrCast<openvdb::DoubleMetadata>(it->second)) {
                char text[32];
                std::snprintf(text, sizeof text, "%.17g", d->value());
                out.metadata[it->first] = text;
            } else {
                out.metadata[it->first] = it->second->str();
            }
        for (auto name = file.beginName(); name != file.endName(); ++name) {
            const openvdb::FloatGrid::Ptr grid =
                openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid(name.gridName()));
            if (!grid) throw IoError(path + ": grid " + name.gridName() + " is not a FloatGrid");
            VdbGridSummary s;
            s.name = grid->getName();
            if (const auto u = grid->getMetadata<openvdb::StringMetadata>("units"))
                s.units = u->value();
            if (const auto q = grid->getMetadata<openvdb::StringMetadata>("quantity"))
                s.quantity = q->value();
            if (const auto k = grid->getMetadata<openvdb::StringMetadata>("kernel"))
                s.kernel = k->value();
            s.voxelSize = grid->voxelSize()[0];
            s.activeVoxels = static_cast<long long>(grid->activeVoxelCount());
            double sum = 0.0, maxValue = 0.0;
            for (auto v = grid->cbeginValueOn(); v; ++v) {
                sum += *v;
                maxValue = std::max(maxValue, static_cast<double>(*v));
            }
            s.integral = sum * s.voxelSize * s.voxelSize * s.voxelSize;
            s.maxValue = maxValue;
            const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
            for (int a = 0; a < 3; ++a) {
                s.indexMin[a] = box.min()[a];
                s.indexMax[a] = box.max()[a];
            }
            out.grids.push_back(s);
        }
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError(path + ": not a readable OpenVDB file (" + e.what() +
                      "); it may be truncated — rerun the case to regenerate it");
    }
    return out;
}

}  // namespace tabletsim
