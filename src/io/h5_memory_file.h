// io/h5_memory_file.h — an HDF5 file built in memory and written out whole, as every output is.
#pragma once

#include <hdf5.h>

#include <cstddef>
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

/// The first bytes of every HDF5 file tabletsim writes (an HDF5 user block, which HDF5 readers
/// skip): a line naming tabletsim, then the size of the file and a CRC-32 of everything after
/// the block. A file is checked against it before HDF5 parses a byte of it, so a damaged or
/// truncated file is refused without reaching HDF5's own parser.
inline constexpr std::size_t kUserBlockBytes = 512;

/// Writes the header into the user block of a file image (the image's first kUserBlockBytes).
void sealImage(std::string& image);

/// Opens a file tabletsim wrote, read whole into memory and checked against its header, for
/// reading with HDF5 (from that memory). Throws IoError naming the file and what is wrong. Close
/// the returned id with H5Fclose.
hid_t openSealedFile(const std::string& path);

/// A dataset creation property list that stores the data of a dataset of `rows` × `cols` values
/// with a Fletcher-32 checksum (one chunk up to 2^20 rows), so that a changed byte fails the read,
/// and without time stamps, so that the same data make the same file. Close it with H5Pclose.
hid_t checksummedLayout(hsize_t rows, hsize_t cols);

/// Creates the groups above the dataset `path` ("a/b/x" → a, a/b) that do not exist yet, without
/// time stamps.
void createParentGroups(hid_t file, const std::string& path);

}  // namespace tabletsim
