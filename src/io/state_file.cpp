// io/state_file.cpp — a State as HDF5 (fill_state.h5): particles, contact and wall histories,
// bonds, walls, clock.
#include "io/state_file.h"

#include <hdf5.h>

#include <cstring>
#include <filesystem>
#include <unordered_map>

#include "core/errors.h"
#include "io/h5_memory_file.h"

namespace tabletsim {

namespace {

constexpr int kFormatVersion = 2;  // 2: bonds/broken_log, extra/

/// Minimal RAII + helpers over the HDF5 C API for 1-D/2-D datasets of doubles and integers.
class H5File {
  public:
    /// A file to read (closed by this object), or one to write that `owner` closes.
    H5File(hid_t id, std::string path, bool owns = true)
        : mId(id), mPath(std::move(path)), mOwns(owns) {}
    ~H5File() {
        if (mOwns && mId >= 0) H5Fclose(mId);
    }
    H5File(const H5File&) = delete;
    H5File& operator=(const H5File&) = delete;
    hid_t id() const { return mId; }

    template <class T>
    void write(const char* name, const T* data, hsize_t rows, hsize_t cols, hid_t fileType,
               hid_t memType) {
        const hsize_t dims[2] = {rows, cols};
        const hid_t space = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
        createParentGroups(mId, name);
        const hid_t layout = checksummedLayout(rows, cols);
        const hid_t set = H5Dcreate2(mId, name, fileType, space, H5P_DEFAULT, layout, H5P_DEFAULT);
        H5Pclose(layout);
        bool ok = set >= 0 && (rows * cols == 0 ||
                               H5Dwrite(set, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
        if (set >= 0) ok = H5Dclose(set) >= 0 && ok;
        H5Sclose(space);
        if (!ok) throw IoError(mPath + ": HDF5 could not make dataset " + name + " in memory");
    }
    void writeDoubles(const char* name, const double* d, hsize_t rows, hsize_t cols = 1) {
        write(name, d, rows, cols, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE);
    }
    void writeInts(const char* name, const std::int64_t* d, hsize_t rows, hsize_t cols = 1) {
        write(name, d, rows, cols, H5T_STD_I64LE, H5T_NATIVE_INT64);
    }
    void writeText(const char* name, const std::string& text) {
        write(name, text.data(), text.size(), 1, H5T_STD_U8LE, H5T_NATIVE_CHAR);
    }

    hsize_t rows(const char* name) const {
        const hid_t set = open(name);
        const hid_t space = H5Dget_space(set);
        hsize_t dims[2] = {0, 0};
        H5Sget_simple_extent_dims(space, dims, nullptr);
        H5Sclose(space);
        H5Dclose(set);
        return dims[0];
    }
    template <class T>
    std::vector<T> read(const char* name, hsize_t expectedCount, hid_t memType) const {
        const hid_t set = open(name);
        const hid_t space = H5Dget_space(set);
        const hssize_t count = H5Sget_simple_extent_npoints(space);
        H5Sclose(space);
        if (count < 0 || static_cast<hsize_t>(count) != expectedCount) {
            H5Dclose(set);
            throw IoError(mPath + ": dataset " + name + " has " + std::to_string(count) +
                          " values, expected " + std::to_string(expectedCount) +
                          "; the file is truncated or not a tabletsim state");
        }
        if (!storageFits(set, expectedCount)) {
            H5Dclose(set);
            throw IoError(mPath + ": dataset " + name +
                          " is stored larger than the file or its chunks hold more values than "
                          "the dataset (the file was changed or damaged); rerun the case, or "
                          "resume from an intact copy");
        }
        std::vector<T> out(expectedCount);
        const bool ok = expectedCount == 0 ||
                        H5Dread(set, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0;
        H5Dclose(set);
        if (!ok)
            throw IoError(mPath + ": dataset " + name +
                          " cannot be read (its checksum does not match: the file was changed or "
                          "damaged); rerun the case, or resume from an intact copy");
        return out;
    }
    std::vector<double> doubles(const char* name, hsize_t n) const {
        return read<double>(name, n, H5T_NATIVE_DOUBLE);
    }
    std::vector<std::int64_t> ints(const char* name, hsize_t n) const {
        return read<std::int64_t>(name, n, H5T_NATIVE_INT64);
    }
    std::string text(const char* name) const {
        const std::vector<char> c = read<char>(name, rows(name), H5T_NATIVE_CHAR);
        return std::string(c.begin(), c.end());
    }

  private:
    /// A damaged chunk index or layout can make HDF5 allocate gigabytes before the chunk's
    /// checksum is tested: the chunks must lie within the file and hold no more values than the
    /// dataset (`count`), as this writer makes them.
    bool storageFits(hid_t set, hsize_t count) const {
        hsize_t fileSize = 0;
        H5Fget_filesize(mId, &fileSize);
        bool ok = H5Dget_storage_size(set) <= fileSize;
        const hid_t plist = H5Dget_create_plist(set);
        if (plist >= 0 && H5Pget_layout(plist) == H5D_CHUNKED) {
            hsize_t chunk[H5S_MAX_RANK];
            const int rank = H5Pget_chunk(plist, H5S_MAX_RANK, chunk);
            hsize_t values = 1;  // (compared before multiplying: a damaged size may overflow)
            for (int d = 0; d < rank && ok; ++d) {
                ok = chunk[d] > 0 && values <= count / chunk[d];
                values *= chunk[d];
            }
            ok = ok && rank > 0;
        }
        if (plist >= 0) H5Pclose(plist);
        return ok;
    }
    hid_t open(const char* name) const {
        if (H5Lexists(mId, name, H5P_DEFAULT) <= 0)
            throw IoError(mPath + ": dataset " + std::string(name) +
                          " is missing; the file is truncated or not a tabletsim state");
        const hid_t set = H5Dopen2(mId, name, H5P_DEFAULT);
        if (set < 0)
            throw IoError(mPath + ": dataset " + std::string(name) +
                          " cannot be opened; the file is damaged");
        return set;
    }
    hid_t mId;
    std::string mPath;
    bool mOwns;
};

}  // namespace

namespace {

/// Particles in id order, so that a file does not depend on storage order.
void writeParticles(H5File& f, const ParticleStore& p, const std::vector<int>& order) {
    const hsize_t n = order.size();
    auto gather3 = [&](const Matrix3X& m) {
        std::vector<double> v;
        v.reserve(3 * n);
        for (int i : order)
            for (int c = 0; c < 3; ++c) v.push_back(m(c, i));
        return v;
    };
    auto gather = [&](const auto& vec) {
        std::vector<double> v;
        for (int i : order) v.push_back(static_cast<double>(vec[i]));
        return v;
    };
    std::vector<std::int64_t> ids, mats;
    for (int i : order) {
        ids.push_back(p.id[i]);
        mats.push_back(p.material[i]);
    }
    f.writeInts("particles/id", ids.data(), n);
    f.writeInts("particles/material", mats.data(), n);
    f.writeDoubles("particles/radius", gather(p.radius).data(), n);
    f.writeDoubles("particles/mass", gather(p.mass).data(), n);
    f.writeDoubles("particles/inertia", gather(p.inertia).data(), n);
    f.writeDoubles("particles/position", gather3(p.position).data(), n, 3);
    f.writeDoubles("particles/velocity", gather3(p.velocity).data(), n, 3);
    f.writeDoubles("particles/angular_velocity", gather3(p.angularVelocity).data(), n, 3);
    f.writeDoubles("particles/force", gather3(p.force).data(), n, 3);
    f.writeDoubles("particles/torque", gather3(p.torque).data(), n, 3);
}

/// Walls: kind, geometry, motion, enabled; and every particle's history with every wall.
void writeWalls(H5File& f, const State& s, const std::vector<int>& order) {
    const hsize_t nw = s.walls.size();
    std::vector<double> wallData;
    std::vector<std::int64_t> wallInts;
    for (const Wall& w : s.walls) {
        for (double v : {w.point.x(), w.point.y(), w.point.z(), w.normal.x(), w.normal.y(),
                         w.normal.z(), w.radius, w.zMin, w.zMax, w.motion.start, w.motion.turn,
                         w.motion.t0, w.motion.halfPeriod})
            wallData.push_back(v);
        for (std::int64_t v :
             {static_cast<std::int64_t>(w.kind), static_cast<std::int64_t>(w.motion.kind),
              static_cast<std::int64_t>(w.material), static_cast<std::int64_t>(w.enabled)})
            wallInts.push_back(v);
    }
    f.writeDoubles("walls/geometry", wallData.data(), nw, 13);
    f.writeInts("walls/flags", wallInts.data(), nw, 4);
    std::vector<double> wh;
    for (int i : order)
        for (hsize_t w = 0; w < nw; ++w) {
            const ContactHistory* listed = static_cast<size_t>(i) + 1 < s.wallContacts.start.size()
                                               ? s.wallContacts.find(i, static_cast<int>(w))
                                               : nullptr;
            const ContactHistory h = listed ? *listed : ContactHistory{};
            wh.insert(wh.end(),
                      {h.tangential.x(), h.tangential.y(), h.tangential.z(), h.maxOverlap});
        }
    f.writeDoubles("walls/history", wh.data(), order.size() * nw, 4);
}

/// Pair histories and bonds by id pair.
void writePairsAndBonds(H5File& f, const State& s) {
    const ParticleStore& p = s.particles;
    std::vector<std::int64_t> pairIds;
    std::vector<double> pairHist;
    for (int c = 0; c < s.pairs.size(); ++c) {
        const ContactHistory& h = s.pairs.history[c];
        if (h.isZero()) continue;
        pairIds.insert(pairIds.end(), {p.id[s.pairs.first[c]], p.id[s.pairs.second[c]]});
        pairHist.insert(pairHist.end(),
                        {h.tangential.x(), h.tangential.y(), h.tangential.z(), h.maxOverlap});
    }
    f.writeInts("pairs/ids", pairIds.data(), pairIds.size() / 2, 2);
    f.writeDoubles("pairs/history", pairHist.data(), pairIds.size() / 2, 4);
    const BondStore& b = s.bonds;
    std::vector<std::int64_t> bondInts;
    std::vector<double> bondData;
    for (int k : b.byKey()) {
        bondInts.insert(bondInts.end(), {b.idA[k], b.idB[k], b.reformCount[k]});
        bondData.insert(bondData.end(), {b.formDistance[k], b.relaxedDistance[k], b.area[k],
                                         b.breakForce[k], b.formTime[k], b.force[k]});
    }
    const hsize_t nb = bondInts.size() / 3;
    f.writeInts("bonds/ids", bondInts.data(), nb, 3);
    f.writeDoubles("bonds/data", bondData.data(), nb, 6);
}

/// The break log: time, ids, midpoint, F_BMax.
void writeBreakLog(H5File& f, const BondStore& b) {
    std::vector<double> log;
    for (const BrokenBond& bb : b.brokenLog)
        log.insert(log.end(), {bb.time, static_cast<double>(bb.idA), static_cast<double>(bb.idB),
                               bb.position.x(), bb.position.y(), bb.position.z(), bb.breakForce});
    f.writeDoubles("bonds/broken_log", log.data(), b.brokenLog.size(), 7);
}

/// The clock, the counters (with the format version) and the run's name.
void writeClock(H5File& f, const State& s, const std::string& runName) {
    const BondStore& b = s.bonds;
    const std::int64_t counters[] = {s.steps,    s.neighborBuilds, b.formed,
                                     b.reformed, b.broken,         kFormatVersion};
    f.writeInts("clock/counters", counters, 6);
    const double clock[] = {s.time, s.dt, s.maxSpeed};
    f.writeDoubles("clock/time", clock, 3);
    const std::int64_t nameLength = static_cast<std::int64_t>(runName.size());
    std::vector<std::int64_t> nameChars(runName.begin(), runName.end());
    f.writeInts("run_name", nameChars.data(), static_cast<hsize_t>(nameLength));
}

void readParticles(const H5File& f, ParticleStore& p) {
    const hsize_t n = f.rows("particles/id");
    const std::vector<std::int64_t> ids = f.ints("particles/id", n),
                                    mats = f.ints("particles/material", n);
    const std::vector<double> radius = f.doubles("particles/radius", n),
                              mass = f.doubles("particles/mass", n),
                              inertia = f.doubles("particles/inertia", n);
    const std::vector<double> pos = f.doubles("particles/position", 3 * n),
                              vel = f.doubles("particles/velocity", 3 * n),
                              omega = f.doubles("particles/angular_velocity", 3 * n),
                              force = f.doubles("particles/force", 3 * n),
                              torque = f.doubles("particles/torque", 3 * n);
    for (hsize_t i = 0; i < n; ++i) {
        p.add(static_cast<ParticleId>(ids[i]), Vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]),
              radius[i], 1.0, static_cast<std::uint8_t>(mats[i]));
        p.mass[i] = mass[i];
        p.inertia[i] = inertia[i];
        p.velocity.col(i) = Vec3(vel[3 * i], vel[3 * i + 1], vel[3 * i + 2]);
        p.angularVelocity.col(i) = Vec3(omega[3 * i], omega[3 * i + 1], omega[3 * i + 2]);
        p.force.col(i) = Vec3(force[3 * i], force[3 * i + 1], force[3 * i + 2]);
        p.torque.col(i) = Vec3(torque[3 * i], torque[3 * i + 1], torque[3 * i + 2]);
    }
}

void readWalls(const H5File& f, State& s) {
    const hsize_t n = s.particles.size();
    const hsize_t nw = f.rows("walls/flags");
    const std::vector<double> geo = f.doubles("walls/geometry", 13 * nw);
    const std::vector<std::int64_t> flags = f.ints("walls/flags", 4 * nw);
    const char* names[] = {"die", "lower_punch", "upper_punch"};
    for (hsize_t w = 0; w < nw; ++w) {
        Wall wall;
        const double* g = &geo[13 * w];
        wall.point = Vec3(g[0], g[1], g[2]);
        wall.normal = Vec3(g[3], g[4], g[5]);
        wall.radius = g[6];
        wall.zMin = g[7];
        wall.zMax = g[8];
        wall.motion.start = g[9];
        wall.motion.turn = g[10];
        wall.motion.t0 = g[11];
        wall.motion.halfPeriod = g[12];
        wall.kind = static_cast<Wall::Kind>(flags[4 * w]);
        wall.motion.kind = static_cast<WallMotion::Kind>(flags[4 * w + 1]);
        wall.material = static_cast<int>(flags[4 * w + 2]);
        wall.enabled = flags[4 * w + 3] != 0;
        wall.name = nw == 3 && w < 3 ? names[w] : "wall_" + std::to_string(w);
        s.walls.push_back(wall);
    }
    const std::vector<double> wh = f.doubles("walls/history", 4 * n * nw);
    // The file keeps every particle × wall; the list keeps the non-zero histories, and the
    // engine's next build adds the walls within reach.
    s.wallContacts = WallContactList{};
    for (hsize_t i = 0; i < n; ++i) {
        for (hsize_t w = 0; w < nw; ++w) {
            const hsize_t k = i * nw + w;
            const ContactHistory h{Vec3(wh[4 * k], wh[4 * k + 1], wh[4 * k + 2]), wh[4 * k + 3]};
            if (h.isZero()) continue;
            s.wallContacts.wall.push_back(static_cast<int>(w));
            s.wallContacts.history.push_back(h);
        }
        s.wallContacts.start.push_back(s.wallContacts.size());
    }
}

/// Pair histories and bonds go into a one-row-per-owner pair list; the engine's next neighbour
/// build carries them over by id.
void readPairsAndBonds(const H5File& f, State& s) {
    const hsize_t np = f.rows("pairs/ids");
    const std::vector<std::int64_t> pairIds = f.ints("pairs/ids", 2 * np);
    const std::vector<double> pairHist = f.doubles("pairs/history", 4 * np);
    const hsize_t nb = f.rows("bonds/ids");
    const std::vector<std::int64_t> bondInts = f.ints("bonds/ids", 3 * nb);
    const std::vector<double> bondData = f.doubles("bonds/data", 6 * nb);
    BondStore& b = s.bonds;
    struct Entry {
        ParticleId a, b;
        ContactHistory h;
        int bond;
    };
    std::vector<Entry> entries;
    for (hsize_t k = 0; k < np; ++k)
        entries.push_back(
            {static_cast<ParticleId>(pairIds[2 * k]),
             static_cast<ParticleId>(pairIds[2 * k + 1]),
             {Vec3(pairHist[4 * k], pairHist[4 * k + 1], pairHist[4 * k + 2]), pairHist[4 * k + 3]},
             -1});
    std::unordered_map<std::uint64_t, size_t> entryOfPair;
    for (size_t e = 0; e < entries.size(); ++e)
        entryOfPair[pairKey(entries[e].a, entries[e].b)] = e;
    for (hsize_t k = 0; k < nb; ++k) {
        const double* d = &bondData[6 * k];
        const int bi =
            b.add(static_cast<ParticleId>(bondInts[3 * k]),
                  static_cast<ParticleId>(bondInts[3 * k + 1]), {d[0], d[1], d[2], d[3]}, d[4]);
        b.reformCount[bi] = static_cast<int>(bondInts[3 * k + 2]);
        b.force[bi] = d[5];
        const auto it = entryOfPair.find(b.key[bi]);
        if (it != entryOfPair.end())
            entries[it->second].bond = bi;
        else
            entries.push_back({b.idA[bi], b.idB[bi], ContactHistory{}, bi});
    }
    std::sort(entries.begin(), entries.end(),
              [](const Entry& x, const Entry& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
    PairList& pl = s.pairs;
    pl.rowOwnerId.clear();
    pl.rowStart = {0};
    for (const Entry& e : entries) {
        if (pl.rowOwnerId.empty() || pl.rowOwnerId.back() != e.a) {
            if (!pl.rowOwnerId.empty()) pl.rowStart.push_back(static_cast<int>(pl.secondId.size()));
            pl.rowOwnerId.push_back(e.a);
        }
        pl.secondId.push_back(e.b);
        pl.history.push_back(e.h);
        pl.bond.push_back(e.bond);
    }
    pl.rowStart.push_back(static_cast<int>(pl.secondId.size()));
    if (pl.rowOwnerId.empty()) pl.rowStart = {0};
    const hsize_t nLog = f.rows("bonds/broken_log");
    const std::vector<double> log = f.doubles("bonds/broken_log", 7 * nLog);
    for (hsize_t k = 0; k < nLog; ++k) {
        const double* d = &log[7 * k];
        b.brokenLog.push_back({d[0], static_cast<ParticleId>(d[1]), static_cast<ParticleId>(d[2]),
                               Vec3(d[3], d[4], d[5]), d[6]});
    }
}

void readClock(const H5File& f, const std::vector<std::int64_t>& counters, State& s) {
    s.bonds.formed = counters[2];
    s.bonds.reformed = counters[3];
    s.bonds.broken = counters[4];
    s.steps = counters[0];
    s.neighborBuilds = counters[1];
    const std::vector<double> clock = f.doubles("clock/time", 3);
    f.ints("run_name", f.rows("run_name"));  // (not needed to continue; read for its checksum)
    s.time = clock[0];
    s.dt = clock[1];
    s.maxSpeed = clock[2];
}

}  // namespace

void writeStateFile(const std::string& path, const State& s, const std::string& runName,
                    const StateFileExtras* extras) {
    H5MemoryFile file(path);
    {
        H5File f(file.id(), path, /*owns=*/false);
        std::vector<int> order;
        for (int i : indexById(s.particles))
            if (i >= 0) order.push_back(i);
        writeParticles(f, s.particles, order);
        writeWalls(f, s, order);
        writePairsAndBonds(f, s);
        writeClock(f, s, runName);
        writeBreakLog(f, s.bonds);
        if (extras) {
            for (const auto& [name, values] : extras->doubles)
                f.writeDoubles(("extra/" + name).c_str(), values.data(), values.size());
            for (const auto& [name, text] : extras->texts)
                f.writeText(("extra/" + name).c_str(), text);
        }
    }
    file.save();
}

State readStateFile(const std::string& path, StateFileExtras* extras) {
    if (!std::filesystem::exists(path))
        throw IoError(path + ": no such state file; check the path");
    const hid_t id = openSealedFile(path);
    const H5File f(id, path);
    State s;
    H5E_BEGIN_TRY {
        const std::vector<std::int64_t> counters = f.ints("clock/counters", 6);
        if (counters[5] != kFormatVersion)
            throw IoError(path + ": state format " + std::to_string(counters[5]) +
                          ", this tabletsim reads " + std::to_string(kFormatVersion));
        readParticles(f, s.particles);
        readWalls(f, s);
        readPairsAndBonds(f, s);
        readClock(f, counters, s);
        if (extras) {
            for (auto& [name, values] : extras->doubles) {
                const std::string key = "extra/" + name;
                values = f.doubles(key.c_str(), f.rows(key.c_str()));
            }
            for (auto& [name, text] : extras->texts) text = f.text(("extra/" + name).c_str());
        }
    }
    H5E_END_TRY;
    return s;
}

}  // namespace tabletsim
