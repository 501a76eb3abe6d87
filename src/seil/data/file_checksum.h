#pragma once
// A demonstration file's whole-file checksum, kept in its HDF5 user block (the first 512 bytes,
// which HDF5 and h5py skip). HDF5's own checksums cover headers and indexes only: not the
// global heap that holds the MJCF strings, nor the depth images and poses, and not the
// version-1 object headers whose damaged messages HDF5 1.10.8 decodes past its buffers
// (docs/reliability.md). Checking the whole file first refuses any damage before HDF5 decodes
// a byte of it.
//
// The block is text, so `head -c 512 FILE` shows it:
//   seil demonstration file checksum 1\n
//   crc32 0123abcd\n          CRC-32 (zlib's) of bytes 512 to the end
//   size 87784\n              the whole file's size in bytes
//   and zero bytes to 512.
#include <cstdint>
#include <string>

#include "seil/core/error.h"

namespace seil::data {

inline constexpr std::uint64_t kChecksumBlockBytes = 512;
inline constexpr const char* kChecksumFirstLine = "seil demonstration file checksum 1\n";

// Fills the user block of PATH (an HDF5 file created with a 512-byte user block and closed)
// with the checksum of the rest, and flushes the file to the disk.
void write_file_checksum(const std::string& path);

enum class FileChecksum {
  kVerified,    // the block is present and the bytes match it
  kAbsent,      // no checksum block: written before checksums, or not seil's (demo_file.h refuses it)
  kUnreadable,  // the file cannot be opened: the HDF5 reader gives the reason
};

// Checks PATH against its user block. Throws seil::Error naming the file when the block is
// damaged, the size differs (truncated or extended) or the bytes do not match the CRC-32.
// A file verified before, unchanged since (same inode, size and modification time, modified
// over a second before it was verified), is not read again.
FileChecksum verify_file_checksum(const std::string& path);

}  // namespace seil::data
