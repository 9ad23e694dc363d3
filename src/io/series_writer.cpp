// io/series_writer.cpp — the compaction time series as series.csv (streamed) and series.h5.
#include "io/series_writer.h"

#include <hdf5.h>

#include <cstdio>
#include <filesystem>

#include "core/errors.h"
#include "io/h5_memory_file.h"

namespace tabletsim {

namespace {

struct Column {
    const char* name;
    const char* unit;
    double (*get)(const SeriesRow&, double forceScale);
};

const std::vector<Column>& columns() {
    static const std::vector<Column> cols = {
        {"t", "s", [](const SeriesRow& r, double) { return r.time; }},
        {"upper_punch_z", "m", [](const SeriesRow& r, double) { return r.upperPunchZ; }},
        {"upper_force", "N", [](const SeriesRow& r, double) { return r.upperForce; }},
        {"lower_force", "N", [](const SeriesRow& r, double) { return r.lowerForce; }},
        {"die_radial_force", "N", [](const SeriesRow& r, double) { return r.dieRadialForce; }},
        {"die_axial_force", "N", [](const SeriesRow& r, double) { return r.dieAxialForce; }},
        {"upper_force_press", "kN",
         [](const SeriesRow& r, double s) { return r.upperForce / s / 1e3; }},
        {"lower_force_press", "kN",
         [](const SeriesRow& r, double s) { return r.lowerForce / s / 1e3; }},
        {"die_radial_force_press", "kN",
         [](const SeriesRow& r, double s) { return r.dieRadialForce / s / 1e3; }},
        {"bonds", "-", [](const SeriesRow& r, double) { return static_cast<double>(r.bonds); }},
        {"bonds_formed", "-",
         [](const SeriesRow& r, double) { return static_cast<double>(r.bondsFormed); }},
        {"bonds_reformed", "-",
         [](const SeriesRow& r, double) { return static_cast<double>(r.bondsReformed); }},
        {"bonds_broken", "-",
         [](const SeriesRow& r, double) { return static_cast<double>(r.bondsBroken); }},
        {"S_t", "N", [](const SeriesRow& r, double) { return r.strength; }},
        {"dt", "s", [](const SeriesRow& r, double) { return r.dt; }},
        {"kinetic_energy", "J", [](const SeriesRow& r, double) { return r.kineticEnergy; }},
        {"relative_density", "1", [](const SeriesRow& r, double) { return r.relativeDensity; }},
    };
    return cols;
}

}  // namespace

SeriesWriter::SeriesWriter(const std::string& dir, double forceScale, const std::string& runName)
    : mDir(dir), mRunName(runName), mForceScale(forceScale), mCsv(dir + "/series.csv") {
    std::string header;
    for (const Column& c : columns()) {
        if (!header.empty()) header += ',';
        header += c.name;
    }
    mCsv.append(header + "\n");
    mCsv.flush();
}

void SeriesWriter::add(const SeriesRow& row) {
    std::string line;
    char buf[64];
    for (const Column& c : columns()) {
        std::snprintf(buf, sizeof buf, "%.10g", c.get(row, mForceScale));
        if (!line.empty()) line += ',';
        line += buf;
    }
    mCsv.append(line + "\n");
    mCsv.flush();
    mRows.push_back(row);
}

void SeriesWriter::finish() {
    mCsv.commit();
    const std::string path = mDir + "/series.h5";
    H5MemoryFile memory(path);
    const hid_t file = memory.id();
    const hsize_t n = mRows.size();
    std::vector<double> values(n);
    bool ok = true;
    for (const Column& c : columns()) {
        for (hsize_t k = 0; k < n; ++k) values[k] = c.get(mRows[k], mForceScale);
        const hid_t space = H5Screate_simple(1, &n, nullptr);
        const hid_t layout = checksummedLayout(n, 1);
        const hid_t set =
            H5Dcreate2(file, c.name, H5T_IEEE_F64LE, space, H5P_DEFAULT, layout, H5P_DEFAULT);
        H5Pclose(layout);
        ok = ok && set >= 0 &&
             H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) >= 0;
        // Unit as a string attribute on each column.
        const hid_t strType = H5Tcopy(H5T_C_S1);
        H5Tset_size(strType, std::char_traits<char>::length(c.unit) + 1);
        const hid_t attrSpace = H5Screate(H5S_SCALAR);
        const hid_t attr = H5Acreate2(set, "unit", strType, attrSpace, H5P_DEFAULT, H5P_DEFAULT);
        ok = ok && attr >= 0 && H5Awrite(attr, strType, c.unit) >= 0;
        H5Aclose(attr);
        H5Sclose(attrSpace);
        H5Tclose(strType);
        H5Dclose(set);
        H5Sclose(space);
    }
    {
        const hid_t strType = H5Tcopy(H5T_C_S1);
        H5Tset_size(strType, mRunName.size() + 1);
        const hid_t space = H5Screate(H5S_SCALAR);
        const hid_t attr = H5Acreate2(file, "run_name", strType, space, H5P_DEFAULT, H5P_DEFAULT);
        ok = ok && attr >= 0 && H5Awrite(attr, strType, mRunName.c_str()) >= 0;
        H5Aclose(attr);
        H5Sclose(space);
        H5Tclose(strType);
        const hid_t dspace = H5Screate(H5S_SCALAR);
        const hid_t fattr =
            H5Acreate2(file, "force_scale", H5T_IEEE_F64LE, dspace, H5P_DEFAULT, H5P_DEFAULT);
        ok = ok && fattr >= 0 && H5Awrite(fattr, H5T_NATIVE_DOUBLE, &mForceScale) >= 0;
        H5Aclose(fattr);
        H5Sclose(dspace);
    }
    if (!ok) throw IoError(path + ": HDF5 could not make the file in memory");
    memory.save();
}

std::vector<std::pair<std::string, std::vector<double>>> readSeriesH5(const std::string& path) {
    std::vector<std::pair<std::string, std::vector<double>>> out;
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0) throw IoError(path + ": cannot open as HDF5");
    for (const Column& c : columns()) {
        const hid_t set = H5Dopen2(file, c.name, H5P_DEFAULT);
        if (set < 0) continue;
        const hid_t space = H5Dget_space(set);
        hsize_t n = 0;
        H5Sget_simple_extent_dims(space, &n, nullptr);
        std::vector<double> v(n);
        H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        out.emplace_back(c.name, std::move(v));
        H5Sclose(space);
        H5Dclose(set);
    }
    H5Fclose(file);
    return out;
}

}  // namespace tabletsim
