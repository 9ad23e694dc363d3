// io/h5_memory_file.cpp — an HDF5 file built in memory and written out whole, as every output is.
#include "io/h5_memory_file.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>

#include "core/errors.h"
#include "io/output_file.h"

namespace tabletsim {

H5MemoryFile::H5MemoryFile(std::string path) : mPath(std::move(path)) {
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fapl_core(fapl, 1 << 20, /*backing_store=*/0);
    const hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
    H5Pset_obj_track_times(fcpl, 0);
    H5Pset_istore_k(fcpl, 1);  // (each dataset is one chunk: the smallest chunk index)
    H5Pset_userblock(fcpl, kUserBlockBytes);
    mId = H5Fcreate(mPath.c_str(), H5F_ACC_TRUNC, fcpl, fapl);
    H5Pclose(fcpl);
    H5Pclose(fapl);
    if (mId < 0) throw IoError(mPath + ": HDF5 cannot make the file in memory");
}

H5MemoryFile::~H5MemoryFile() {
    if (mId >= 0) H5Fclose(mId);
}

void H5MemoryFile::save() {
    const bool flushed = H5Fflush(mId, H5F_SCOPE_GLOBAL) >= 0;
    // (the image HDF5 gives starts after the user block, which its superblock counts on)
    const ssize_t size = flushed ? H5Fget_file_image(mId, nullptr, 0) : -1;
    std::string image(kUserBlockBytes + (size > 0 ? static_cast<std::size_t>(size) : 0), '\0');
    const bool copied = size > 0 && H5Fget_file_image(mId, image.data() + kUserBlockBytes,
                                                      static_cast<std::size_t>(size)) == size;
    const bool closed = H5Fclose(mId) >= 0;
    mId = -1;
    if (!copied || !closed) throw IoError(mPath + ": HDF5 could not complete the file in memory");
    sealImage(image);
    writeFileAtomically(mPath, image);
}

namespace {

constexpr char kMagic[] = "tabletsim HDF5 file\n";

/// The user block of an image: the header line, padded with NULs to kUserBlockBytes.
std::string header(std::uint32_t crc, std::size_t size) {
    char text[kUserBlockBytes];
    std::snprintf(text, sizeof text, "%scrc32 %08x of bytes %zu to %zu\n", kMagic,
                  static_cast<unsigned>(crc), kUserBlockBytes, size);
    std::string block(text);
    block.resize(kUserBlockBytes, '\0');
    return block;
}

std::uint32_t crcAfterBlock(const std::string& image) {
    return static_cast<std::uint32_t>(crc32_z(
        crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(image.data() + kUserBlockBytes),
        image.size() - kUserBlockBytes));
}

}  // namespace

void sealImage(std::string& image) {
    image.replace(0, kUserBlockBytes, header(crcAfterBlock(image), image.size()));
}

hid_t openSealedFile(const std::string& path) {
    std::string image = readTextFile(path);  // (H5Pset_file_image copies it)
    if (image.size() <= kUserBlockBytes || image.compare(0, sizeof kMagic - 1, kMagic) != 0)
        throw IoError(path + ": not an HDF5 file written by this tabletsim (" +
                      std::to_string(image.size()) +
                      " bytes, no tabletsim header); it is truncated, damaged or from an older "
                      "version: rerun the case");
    if (image.compare(0, kUserBlockBytes, header(crcAfterBlock(image), image.size())) != 0)
        throw IoError(path +
                      ": its checksum does not match (the file was changed, damaged or "
                      "truncated after it was written); rerun the case, or use an intact "
                      "copy");
    const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fapl_core(fapl, 1 << 20, /*backing_store=*/0);
    H5Pset_file_image(fapl, image.data(), image.size());
    hid_t id;
    H5E_BEGIN_TRY {
        // (a name no file has: the core driver refuses an image named as a file on disk)
        id = H5Fopen((path + " (in memory)").c_str(), H5F_ACC_RDONLY, fapl);
    }
    H5E_END_TRY;
    H5Pclose(fapl);
    if (id < 0) throw IoError(path + ": HDF5 cannot open the file; it is damaged");
    return id;
}

hid_t checksummedLayout(hsize_t rows, hsize_t cols) {
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(dcpl, 0);
    if (rows == 0 || cols == 0) return dcpl;
    const hsize_t chunk[2] = {std::min<hsize_t>(rows, hsize_t{1} << 20), cols};
    H5Pset_chunk(dcpl, cols == 1 ? 1 : 2, chunk);
    H5Pset_fletcher32(dcpl);
    return dcpl;
}

void createParentGroups(hid_t file, const std::string& path) {
    for (std::size_t slash = path.find('/'); slash != std::string::npos;
         slash = path.find('/', slash + 1)) {
        const std::string group = path.substr(0, slash);
        if (H5Lexists(file, group.c_str(), H5P_DEFAULT) > 0) continue;
        const hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
        H5Pset_obj_track_times(gcpl, 0);
        const hid_t g = H5Gcreate2(file, group.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT);
        H5Pclose(gcpl);
        if (g < 0) throw IoError("HDF5 could not make group " + group + " in memory");
        H5Gclose(g);
    }
}

}  // namespace tabletsim
