#include "seil/data/h5_chunks.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <optional>

#include "seil/data/h5_handles.h"

namespace seil::data::h5 {
namespace {

// HDF5's shuffle filter stores byte k of every element together, k = 0 .. size - 1.
void unshuffle(const std::vector<unsigned char>& in, std::size_t element_bytes, std::vector<unsigned char>& out) {
  out.resize(in.size());
  const std::size_t n = in.size() / element_bytes;
  for (std::size_t k = 0; k < element_bytes; ++k) {
    const unsigned char* plane = in.data() + k * n;
    for (std::size_t i = 0; i < n; ++i) out[i * element_bytes + k] = plane[i];
  }
  // Bytes after the last whole element are stored as they are.
  std::copy(in.begin() + static_cast<std::ptrdiff_t>(n * element_bytes), in.end(),
            out.begin() + static_cast<std::ptrdiff_t>(n * element_bytes));
}

// The dataset's filters, in the order they were applied when it was written; nullopt where
// one is neither shuffle nor deflate.
std::optional<std::vector<H5Z_filter_t>> filters_of(hid_t dcpl) {
  const int num_filters = H5Pget_nfilters(dcpl);
  if (num_filters < 0 || num_filters > 32) return std::nullopt;  // HDF5's limit
  std::vector<H5Z_filter_t> filters;
  for (int k = 0; k < num_filters; ++k) {
    unsigned flags = 0;
    std::size_t num_values = 0;
    const H5Z_filter_t filter =
        H5Pget_filter2(dcpl, static_cast<unsigned>(k), &flags, &num_values, nullptr, 0, nullptr, nullptr);
    if (filter != H5Z_FILTER_SHUFFLE && filter != H5Z_FILTER_DEFLATE) return std::nullopt;
    filters.push_back(filter);
  }
  return filters;
}

}  // namespace

bool read_chunked(hid_t dataset, const std::vector<hsize_t>& shape, hid_t file_type, void* out, const std::string& file,
                  const std::string& field) {
  Handle dcpl(H5Dget_create_plist(dataset));
  if (!dcpl.valid()) throw file_error(file, field, with_detail("cannot read the dataset's layout (damaged file?)"));
  if (H5Pget_layout(dcpl.get()) != H5D_CHUNKED) return false;
  const std::optional<std::vector<H5Z_filter_t>> pipeline = filters_of(dcpl.get());
  take_error_detail();
  if (!pipeline) return false;
  const std::vector<H5Z_filter_t>& filters = *pipeline;
  const int num_filters = static_cast<int>(filters.size());
  const int rank = static_cast<int>(shape.size());
  std::vector<hsize_t> chunk(shape.size());
  if (rank == 0 || H5Pget_chunk(dcpl.get(), rank, chunk.data()) != rank) {
    throw file_error(file, field, with_detail("cannot read the dataset's chunk shape (damaged file?)"));
  }

  const std::size_t element_bytes = H5Tget_size(file_type);
  if (element_bytes == 0) throw file_error(file, field, with_detail("cannot read the dataset's type"));
  std::size_t chunk_bytes = element_bytes;
  for (hsize_t c : chunk) {
    // HDF5 refuses chunks of 4 GiB and more when it writes them.
    if (c == 0 || chunk_bytes > (std::size_t{1} << 32) / c) {
      throw file_error(file, field, "its chunk shape " + shape_string(chunk) + " is out of range (damaged file?)");
    }
    chunk_bytes *= static_cast<std::size_t>(c);
  }
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(file, ec);

  // A chunk never written holds the fill value.
  std::vector<unsigned char> fill(element_bytes, 0);
  if (H5Pget_fill_value(dcpl.get(), file_type, fill.data()) < 0) take_error_detail();

  std::vector<hsize_t> stride(shape.size(), 1);  // elements between steps along each dimension of OUT
  for (int d = rank - 2; d >= 0; --d) stride[d] = stride[d + 1] * shape[d + 1];
  std::vector<hsize_t> offset(shape.size(), 0);  // the chunk's first element, in dataset coordinates
  std::vector<unsigned char> stored, decoded, scratch;
  auto* dest = static_cast<unsigned char*>(out);
  for (;;) {
    unsigned mask = 0;
    haddr_t address = HADDR_UNDEF;
    hsize_t stored_bytes = 0, read_bytes = 0;
    const auto where = [&] { return "the chunk at " + shape_string(offset); };
    if (H5Dget_chunk_info_by_coord(dataset, offset.data(), &mask, &address, &stored_bytes) < 0) {
      throw file_error(file, field, with_detail("cannot find " + where() + " (damaged file?)"));
    }
    const bool written = address != HADDR_UNDEF;
    if (written) {
      // H5Dread_chunk writes the size of its own lookup of the index, which a damaged index can
      // answer differently: H5Dget_chunk_storage_size makes that lookup, and the two must agree.
      if (H5Dget_chunk_storage_size(dataset, offset.data(), &read_bytes) < 0 || read_bytes != stored_bytes) {
        throw file_error(file, field,
                         with_detail("the chunk index disagrees on the size of " + where() + " (damaged file?)"));
      }
      if (stored_bytes == 0 || (!ec && stored_bytes > file_bytes)) {
        throw file_error(file, field,
                         where() + " claims " + std::to_string(stored_bytes) + " stored bytes (damaged file?)");
      }
      // Nothing is allocated for more than the stored bytes can decode to: deflate expands at
      // most 1032-fold, and shuffle not at all.
      bool inflates = false;
      for (int k = 0; k < num_filters; ++k) {
        inflates = inflates || ((mask & (1u << k)) == 0 && filters[static_cast<std::size_t>(k)] == H5Z_FILTER_DEFLATE);
      }
      if (inflates ? chunk_bytes / 1032 > stored_bytes : chunk_bytes != stored_bytes) {
        throw file_error(file, field,
                         where() + ": its " + std::to_string(stored_bytes) + " stored bytes cannot hold the chunk's " +
                             std::to_string(chunk_bytes) + " (damaged file?)");
      }
      stored.resize(static_cast<std::size_t>(stored_bytes));
      if (H5Dread_chunk(dataset, H5P_DEFAULT, offset.data(), &mask, stored.data()) < 0) {
        throw file_error(file, field, with_detail("cannot read " + where()));
      }
      decoded.swap(stored);
      for (int k = num_filters - 1; k >= 0; --k) {
        if ((mask & (1u << k)) != 0) continue;  // skipped when written (deflate may not shrink a chunk)
        if (filters[static_cast<std::size_t>(k)] == H5Z_FILTER_DEFLATE) {
          scratch.resize(chunk_bytes);
          uLongf inflated = static_cast<uLongf>(chunk_bytes);
          const int status =
              ::uncompress(scratch.data(), &inflated, decoded.data(), static_cast<uLong>(decoded.size()));
          if (status != Z_OK) {
            throw file_error(file, field,
                             where() + ": its deflate stream " +
                                 (status == Z_BUF_ERROR ? "is longer than the chunk or cut short" : "is damaged") +
                                 " (damaged file?)");
          }
          scratch.resize(inflated);
          decoded.swap(scratch);
        } else {
          unshuffle(decoded, element_bytes, scratch);
          decoded.swap(scratch);
        }
      }
      if (decoded.size() != chunk_bytes) {
        throw file_error(file, field,
                         where() + " decodes to " + std::to_string(decoded.size()) + " bytes, not the chunk's " +
                             std::to_string(chunk_bytes) + " (damaged file?)");
      }
    }
    // The chunk's part inside the dataset, one run along the last dimension at a time.
    const hsize_t run = std::min(chunk.back(), shape.back() - offset.back());
    std::vector<hsize_t> at(shape.size(), 0);  // position within the chunk
    for (;;) {
      hsize_t dest_index = 0, chunk_index = 0;
      for (int d = 0; d < rank; ++d) {
        dest_index += (offset[d] + at[d]) * stride[d];
        chunk_index = chunk_index * chunk[d] + at[d];
      }
      unsigned char* to = dest + dest_index * element_bytes;
      if (written) {
        std::memcpy(to, decoded.data() + chunk_index * element_bytes, run * element_bytes);
      } else {  // a chunk never written holds the fill value, placed straight into OUT
        for (hsize_t i = 0; i < run; ++i) std::memcpy(to + i * element_bytes, fill.data(), element_bytes);
      }
      int d = rank - 2;
      for (; d >= 0; --d) {
        if (++at[d] < chunk[d] && offset[d] + at[d] < shape[d]) break;
        at[d] = 0;
      }
      if (d < 0) break;
    }
    int d = rank - 1;
    for (; d >= 0; --d) {
      offset[d] += chunk[d];
      if (offset[d] < shape[d]) break;
      offset[d] = 0;
    }
    if (d < 0) return true;
  }
}

}  // namespace seil::data::h5
