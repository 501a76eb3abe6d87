#pragma once
// Thin RAII wrappers over HDF5 C identifiers (hid_t) and checked helpers for datasets and
// attributes. Private to the data module (and its tests): demo_file.h is the public API.
//
// Every failure becomes a seil::Error of the form "FILE: field 'HDF5/PATH': message", so a
// caller never sees HDF5's own error stack (it is silenced) nor a negative hid_t.
#include <hdf5.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "seil/core/error.h"

namespace seil::data::h5 {

// Silences HDF5's automatic error printing for the calling thread. HDF5 keeps that setting
// per thread in thread-safe builds (Debian's), so every entry point calls it.
void silence_errors();

// The innermost message on HDF5's error stack ("truncated file: eof = 1000, ..."), then
// clears the stack. Empty when the stack is empty.
std::string take_error_detail();
// MESSAGE with HDF5's own reason appended, when it gave one: "MESSAGE (HDF5: ...)".
std::string with_detail(const std::string& message);

// Owns one hid_t of any kind (file, group, dataset, dataspace, attribute, type, plist) and
// closes it with the matching H5?close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept : id_(other.id_) { other.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now; returns false if HDF5 reported an error (for files: the final flush failed).
  bool reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
};

// An open file or group plus the names its error messages need: the file's path on disk and
// the object's HDF5 path ("" for the root, "data/demo_0/obs" below it; no leading slash).
class Node {
 public:
  Node(std::string file, std::string path, Handle handle)
      : file_(std::move(file)), path_(std::move(path)), handle_(std::move(handle)) {}

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  hid_t id() const { return handle_.get(); }
  Handle& handle() { return handle_; }

  // HDF5 path of a child link ("data" + "demo_0" -> "data/demo_0").
  std::string child(const std::string& name) const;
  // Field name of one of this object's attributes: "data/@env_args".
  std::string attr_field(const std::string& attr) const;
  Error error(const std::string& field, const std::string& message) const { return file_error(file_, field, message); }

 private:
  std::string file_;
  std::string path_;
  Handle handle_;
};

// Files. create_file truncates and leaves user_block_bytes (0, or a power of two from 512) at
// the start for the caller; object modification times are off so identical content gives
// identical bytes. open_file distinguishes missing, non-HDF5 and damaged files.
Node create_file(const std::string& path, hsize_t user_block_bytes = 0);
Node open_file(const std::string& path, bool writable = false);

// Groups.
Node create_group(const Node& parent, const std::string& name);
Node open_group(const Node& parent, const std::string& name);
bool has_link(const Node& parent, const std::string& name);
// Names of the parent's direct children, in HDF5's name order.
std::vector<std::string> child_names(const Node& parent);

// Dataset creation: chunk_dims empty = contiguous layout; deflate_level < 0 = no filters.
struct DatasetOptions {
  std::vector<hsize_t> chunk_dims;
  int deflate_level = -1;
  bool shuffle = false;
};

// The pair of types a C++ element type is written with: the memory type and the fixed
// little-endian file type (so files do not depend on the writing machine).
template <typename T>
struct TypeOf;
template <>
struct TypeOf<double> {
  static hid_t memory() { return H5T_NATIVE_DOUBLE; }
  static hid_t file() { return H5T_IEEE_F64LE; }
};
template <>
struct TypeOf<float> {
  static hid_t memory() { return H5T_NATIVE_FLOAT; }
  static hid_t file() { return H5T_IEEE_F32LE; }
};
template <>
struct TypeOf<std::uint8_t> {
  static hid_t memory() { return H5T_NATIVE_UINT8; }
  static hid_t file() { return H5T_STD_U8LE; }
};
template <>
struct TypeOf<std::uint16_t> {
  static hid_t memory() { return H5T_NATIVE_UINT16; }
  static hid_t file() { return H5T_STD_U16LE; }
};
template <>
struct TypeOf<std::int64_t> {
  static hid_t memory() { return H5T_NATIVE_INT64; }
  static hid_t file() { return H5T_STD_I64LE; }
};
template <>
struct TypeOf<std::uint64_t> {
  static hid_t memory() { return H5T_NATIVE_UINT64; }
  static hid_t file() { return H5T_STD_U64LE; }
};

// Writes a whole dataset in one call; data holds prod(dims) elements, row-major.
void write_dataset_raw(const Node& parent, const std::string& name, const std::vector<hsize_t>& dims, hid_t file_type,
                       hid_t memory_type, const void* data, const DatasetOptions& options = {});
template <typename T>
void write_dataset(const Node& parent, const std::string& name, const std::vector<hsize_t>& dims,
                   const std::vector<T>& data, const DatasetOptions& options = {}) {
  write_dataset_raw(parent, name, dims, TypeOf<T>::file(), TypeOf<T>::memory(), data.data(), options);
}

// One expected dimension: a fixed size, or a size named by a symbol ("N") for messages.
struct Dim {
  hsize_t size;
  const char* symbol = nullptr;
  Dim(hsize_t s) : size(s) {}  // NOLINT(google-explicit-constructor): shapes read as {n, 5}
  Dim(hsize_t s, const char* sym) : size(s), symbol(sym) {}
  static constexpr hsize_t kAny = ~hsize_t{0};  // any size; the dataset decides
};

// An open dataset with its shape, for reading with checks.
class Dataset {
 public:
  Dataset(const Node& parent, const std::string& name);  // throws "missing dataset"

  const std::string& field() const { return field_; }
  const std::vector<hsize_t>& shape() const { return shape_; }
  hid_t id() const { return handle_.get(); }
  // Throws "expected shape (N, 5), got (12, 4)" unless the shape matches.
  void expect_shape(const std::vector<Dim>& expected) const;
  // Throws unless the stored element type is an integer of this many bytes and signedness.
  void expect_integer(std::size_t bytes, bool is_signed) const;
  // Reads every element converted to T (numeric datasets only).
  template <typename T>
  std::vector<T> read() const {
    std::vector<T> out(num_elements(sizeof(T)));
    read_raw(TypeOf<T>::memory(), out.data());
    return out;
  }
  // The stored bytes exactly as the file type lays them out (for byte-for-byte comparisons).
  std::vector<std::uint8_t> read_bytes() const;

 private:
  // The elements its shape claims, ELEMENT_BYTES each in memory; throws unless the dataset's
  // storage in the file can hold them, so that a damaged shape is an error, not an allocation.
  std::size_t num_elements(std::size_t element_bytes) const;
  void read_raw(hid_t memory_type, void* out) const;
  // Every element as FILE_TYPE (the dataset's own type) lays it out: chunked datasets through
  // h5_chunks.h, the rest through H5Dread.
  void read_stored(hid_t file_type, void* out) const;

  std::string file_;
  std::string field_;
  Handle handle_;
  std::vector<hsize_t> shape_;
};

// Attributes on a group or dataset (loc is its hid_t; field is its HDF5 path for messages).
// Strings are fixed-length UTF-8 by default: HDF5 1.10 can crash reading a corrupted
// variable-length string attribute, while a damaged fixed-length one reads as garbage text
// that the JSON parser then rejects cleanly (h5py returns bytes, which json.loads takes).
// Variable length is for values that may exceed the 64 KiB attribute limit (MJCF models).
enum class StringKind { kFixed, kVariable };
void write_attr_string(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                       const std::string& value, StringKind kind = StringKind::kFixed);
void write_attr_raw(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                    hid_t file_type, hid_t memory_type, const void* data, hsize_t count, bool scalar);
template <typename T>
void write_attr(hid_t loc, const std::string& file, const std::string& field, const std::string& name, T value) {
  write_attr_raw(loc, file, field, name, TypeOf<T>::file(), TypeOf<T>::memory(), &value, 1, true);
}
template <typename T>
void write_attr_array(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                      const std::vector<T>& values) {
  write_attr_raw(loc, file, field, name, TypeOf<T>::file(), TypeOf<T>::memory(), values.data(), values.size(), false);
}

bool has_attr(hid_t loc, const std::string& name);
// Reads fixed- or variable-length string attributes (other tools write either).
std::string read_attr_string(hid_t loc, const std::string& file, const std::string& field, const std::string& name);
// Reads a numeric attribute of exactly `count` elements (count 1 accepts a scalar).
void read_attr_raw(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                   hid_t memory_type, void* out, hsize_t count);
template <typename T>
T read_attr(hid_t loc, const std::string& file, const std::string& field, const std::string& name) {
  T value{};
  read_attr_raw(loc, file, field, name, TypeOf<T>::memory(), &value, 1);
  return value;
}
template <typename T>
std::vector<T> read_attr_array(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                               hsize_t count) {
  std::vector<T> values(count);
  read_attr_raw(loc, file, field, name, TypeOf<T>::memory(), values.data(), count);
  return values;
}

// Convenience overloads on a Node (its own attributes).
inline void write_attr_string(const Node& node, const std::string& name, const std::string& value,
                              StringKind kind = StringKind::kFixed) {
  write_attr_string(node.id(), node.file(), node.path(), name, value, kind);
}
template <typename T>
void write_attr(const Node& node, const std::string& name, T value) {
  write_attr<T>(node.id(), node.file(), node.path(), name, value);
}
inline std::string read_attr_string(const Node& node, const std::string& name) {
  return read_attr_string(node.id(), node.file(), node.path(), name);
}
template <typename T>
T read_attr(const Node& node, const std::string& name) {
  return read_attr<T>(node.id(), node.file(), node.path(), name);
}

// "(12, 4)"
std::string shape_string(const std::vector<hsize_t>& shape);

}  // namespace seil::data::h5
