// io/h5_memory_file.h — an HDF5 file built in memory and written out whole, as every output is.
#pragma once

#include <hdf5.h>

#include <string>

namespace tabletsim {

/// An HDF5 file made in memory (the core driver without a backing store), saved by
/// writeFileAtomically: HDF5 never writes to the disk itself, so a full disk is one checked write
/// that leaves no half file, and no failed flush is left for HDF5 to retry when the process ends.
/// (HDF5's earliest file format: the image of a file in the 1.8 or 1.10 format is taken before
/// its superblock is final, and fails its own checksum when read back.)
class H5MemoryFile {
  public:
    explicit H5MemoryFile(std::string path);
    ~H5MemoryFile();
    H5MemoryFile(const H5MemoryFile&) = delete;
    H5MemoryFile& operator=(const H5MemoryFile&) = delete;

    hid_t id() const { return mId; }
    /// Closes the file and writes its image to the path. Throws IoError.
    void save();

  private:
    std::string mPath;
    hid_t mId = -1;
};

/// A dataset creation property list that stores the data of a dataset of `rows` × `cols` values
/// with a Fletcher-32 checksum (one chunk up to 2^20 rows), so that a changed byte fails the read,
/// and without time stamps, so that the same data make the same file. Close it with H5Pclose.
hid_t checksummedLayout(hsize_t rows, hsize_t cols);

/// Creates the groups above the dataset `path` ("a/b/x" → a, a/b) that do not exist yet, without
/// time stamps.
void createParentGroups(hid_t file, const std::string& path);

}  // namespace tabletsim
