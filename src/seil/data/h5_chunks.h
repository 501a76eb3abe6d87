#pragma once
// Reading a chunked dataset chunk by chunk, its filters (shuffle, deflate) decoded here rather
// than by HDF5. HDF5 1.10.8 copies a whole chunk's bytes out of whatever its filters returned,
// however short: a damaged deflate stream, or a chunk index saying a filter was skipped, makes
// it read past its own buffer (found by fuzz/demo_file_fuzz). Here every chunk must decode to
// exactly its size, or the read is an error naming the dataset and the chunk. Neither the
// deflate stream nor the chunk index is covered by any HDF5 checksum.
#include <hdf5.h>

#include <string>
#include <vector>

namespace seil::data::h5 {

// Reads DATASET (of SHAPE, FILE_TYPE elements) into OUT, prod(SHAPE) elements laid out as
// FILE_TYPE, row-major, and returns true, when DATASET is chunked and filtered by nothing but
// shuffle and deflate. Returns false, having read nothing, for other layouts and filters, which
// are left to HDF5's H5Dread. Throws seil::Error "FILE: field 'FIELD': ..." for a chunk that
// cannot be read or does not decode to exactly its size; nothing is allocated for more bytes
// than a chunk's stored bytes can decode to.
bool read_chunked(hid_t dataset, const std::vector<hsize_t>& shape, hid_t file_type, void* out, const std::string& file,
                  const std::string& field);

}  // namespace seil::data::h5
