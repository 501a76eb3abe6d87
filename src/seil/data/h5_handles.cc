#include "seil/data/h5_handles.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include "seil/data/h5_chunks.h"

namespace seil::data::h5 {
namespace {

// A file whose close failed (the disk filled while HDF5 flushed it) stays in HDF5's table of
// open files, and the library's exit handler then crashes closing it a second time (HDF5
// 1.10.8). The process is exiting anyway: nothing is lost by skipping that handler. It must be
// switched off before the library's first call, hence a static initialiser.
const bool kExitHandlerOff = (H5dont_atexit(), true);

std::string attr_field_of(const std::string& field, const std::string& attr) {
  return field.empty() ? "@" + attr : field + "/@" + attr;
}

// HDF5's system-call failures read "file write failed: time = ..., filename = ..., errno = 28,
// error message = '...', buf = ..." over two lines; the user needs the first words and the
// errno's, on one line.
std::string short_description(const std::string& desc) {
  const std::size_t at = desc.find("errno = ");
  if (at != std::string::npos) {
    const int code = std::atoi(desc.c_str() + at + 8);
    if (code > 0) return desc.substr(0, desc.find(':')) + ": " + std::strerror(code);
  }
  std::string line = desc;
  std::replace(line.begin(), line.end(), '\n', ' ');
  return line;
}

herr_t innermost_error(unsigned n, const H5E_error2_t* err, void* client) {
  // Walking upward, frame 0 is the innermost one: where the cause was detected.
  if (n == 0 && err->desc != nullptr) *static_cast<std::string*>(client) = short_description(err->desc);
  return 0;
}

// Object creation property list with modification times off: HDF5 otherwise stamps every
// object header with the clock, and equal episodes would give different files.
Handle untimed_plist(hid_t plist_class, const Node& where, const std::string& field) {
  Handle plist(H5Pcreate(plist_class));
  if (!plist.valid() || H5Pset_obj_track_times(plist.get(), false) < 0) {
    throw where.error(field, with_detail("cannot create a property list"));
  }
  return plist;
}

std::string class_name(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER:
      return "integer";
    case H5T_FLOAT:
      return "float";
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    case H5T_ARRAY:
      return "array";
    default:
      return "non-numeric";
  }
}

// "" when path can be stat'ed, else why not ("no such file", "Permission denied").
std::string access_problem(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) return "";
  return errno == ENOENT ? "no such file" : std::string("cannot access: ") + std::strerror(errno);
}

}  // namespace

void silence_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

std::string take_error_detail() {
  std::string detail;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost_error, &detail);
  H5Eclear2(H5E_DEFAULT);
  return detail;
}

std::string with_detail(const std::string& message) {
  const std::string detail = take_error_detail();
  return detail.empty() ? message : message + " (HDF5: " + detail + ")";
}

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = other.id_;
    other.id_ = H5I_INVALID_HID;
  }
  return *this;
}

bool Handle::reset() {
  if (id_ < 0) return true;
  herr_t status = -1;
  switch (H5Iget_type(id_)) {
    case H5I_FILE:
      status = H5Fclose(id_);
      break;
    case H5I_GROUP:
      status = H5Gclose(id_);
      break;
    case H5I_DATASET:
      status = H5Dclose(id_);
      break;
    case H5I_DATASPACE:
      status = H5Sclose(id_);
      break;
    case H5I_ATTR:
      status = H5Aclose(id_);
      break;
    case H5I_DATATYPE:
      status = H5Tclose(id_);
      break;
    case H5I_GENPROP_LST:
      status = H5Pclose(id_);
      break;
    default:
      status = H5Idec_ref(id_) < 0 ? -1 : 0;
  }
  id_ = H5I_INVALID_HID;
  return status >= 0;
}

std::string Node::child(const std::string& name) const { return path_.empty() ? name : path_ + "/" + name; }

std::string Node::attr_field(const std::string& attr) const { return attr_field_of(path_, attr); }

std::string shape_string(const std::vector<hsize_t>& shape) {
  std::ostringstream out;
  out << "(";
  for (std::size_t i = 0; i < shape.size(); ++i) out << (i ? ", " : "") << shape[i];
  out << (shape.size() == 1 ? ",)" : ")");
  return out.str();
}

// ---- files and groups ----

Node create_file(const std::string& path, hsize_t user_block_bytes) {
  silence_errors();
  Node none(path, "", Handle());
  Handle fcpl = untimed_plist(H5P_FILE_CREATE, none, "");  // the root group's header
  if (user_block_bytes > 0 && H5Pset_userblock(fcpl.get(), user_block_bytes) < 0) {
    throw file_error(path, "", with_detail("cannot reserve a user block"));
  }
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  // STRONG: closing the file closes everything in it, so the rename that publishes the
  // file never races an object still holding it open.
  // The 1.8 format and later give the superblock and object headers checksums that HDF5
  // verifies before decoding: HDF5 1.10.8 reads past its buffers decoding some damaged version-1
  // object headers (docs/reliability.md), and a checksummed header is refused first. The chunk
  // indexes (version-1 B-trees in this format) and the raw data have none: h5_chunks.h.
  if (!fapl.valid() || H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG) < 0 ||
      H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V110) < 0) {
    throw file_error(path, "", with_detail("cannot create a file access property list"));
  }
  Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()));
  if (!file.valid()) throw file_error(path, "", with_detail("cannot create the HDF5 file"));
  return Node(path, "", std::move(file));
}

Node open_file(const std::string& path, bool writable) {
  silence_errors();
  if (const std::string problem = access_problem(path); !problem.empty()) throw file_error(path, "", problem);
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 == 0) throw file_error(path, "", "not an HDF5 file (no HDF5 signature)");
  if (is_hdf5 < 0) throw file_error(path, "", with_detail("cannot read the file"));
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  if (!fapl.valid() || H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG) < 0) {
    throw file_error(path, "", with_detail("cannot create a file access property list"));
  }
  Handle file(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.get()));
  if (!file.valid()) throw file_error(path, "", with_detail("cannot open the HDF5 file (truncated or damaged?)"));
  return Node(path, "", std::move(file));
}

Node create_group(const Node& parent, const std::string& name) {
  const std::string field = parent.child(name);
  Handle gcpl = untimed_plist(H5P_GROUP_CREATE, parent, field);
  Handle group(H5Gcreate2(parent.id(), name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT));
  if (!group.valid()) throw parent.error(field, with_detail("cannot create group"));
  return Node(parent.file(), field, std::move(group));
}

bool has_link(const Node& parent, const std::string& name) {
  // H5Lexists fails (rather than answering false) when an intermediate group is missing,
  // so walk the path one component at a time.
  std::string prefix;
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t slash = std::min(name.find('/', start), name.size());
    prefix += (prefix.empty() ? "" : "/") + name.substr(start, slash - start);
    if (H5Lexists(parent.id(), prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    start = slash + 1;
  }
  return true;
}

Node open_group(const Node& parent, const std::string& name) {
  const std::string field = parent.child(name);
  if (!has_link(parent, name)) throw parent.error(field, "missing group");
  H5O_info_t info;
  // A damaged header is not a wrong type: say which, so that "expected a group" is never a guess.
  if (H5Oget_info_by_name(parent.id(), name.c_str(), &info, H5P_DEFAULT) < 0) {
    throw parent.error(field, with_detail("cannot read the object's header (damaged file?)"));
  }
  if (info.type != H5O_TYPE_GROUP) throw parent.error(field, "expected a group");
  Handle group(H5Gopen2(parent.id(), name.c_str(), H5P_DEFAULT));
  if (!group.valid()) throw parent.error(field, with_detail("cannot open group"));
  return Node(parent.file(), field, std::move(group));
}

std::vector<std::string> child_names(const Node& parent) {
  H5G_info_t info;
  if (H5Gget_info(parent.id(), &info) < 0) throw parent.error(parent.path(), with_detail("cannot list group"));
  std::vector<std::string> names;
  names.reserve(info.nlinks);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size = H5Lget_name_by_idx(parent.id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (size < 0) throw parent.error(parent.path(), with_detail("cannot list group"));
    std::string name(static_cast<std::size_t>(size), '\0');
    H5Lget_name_by_idx(parent.id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(), name.size() + 1, H5P_DEFAULT);
    names.push_back(std::move(name));
  }
  return names;
}

// ---- datasets ----

void write_dataset_raw(const Node& parent, const std::string& name, const std::vector<hsize_t>& dims, hid_t file_type,
                       hid_t memory_type, const void* data, const DatasetOptions& options) {
  const std::string field = parent.child(name);
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  if (!space.valid()) throw parent.error(field, with_detail("cannot create dataspace " + shape_string(dims)));
  Handle dcpl = untimed_plist(H5P_DATASET_CREATE, parent, field);
  hsize_t elements = 1;
  for (hsize_t d : dims) elements *= d;
  // A chunk may not exceed a fixed dimension, so an empty dataset stays contiguous.
  if (!options.chunk_dims.empty() && elements > 0) {
    bool ok = H5Pset_chunk(dcpl.get(), static_cast<int>(options.chunk_dims.size()), options.chunk_dims.data()) >= 0;
    if (ok && options.shuffle) ok = H5Pset_shuffle(dcpl.get()) >= 0;
    if (ok && options.deflate_level >= 0) ok = H5Pset_deflate(dcpl.get(), options.deflate_level) >= 0;
    if (!ok) throw parent.error(field, with_detail("cannot set chunking/compression"));
  }
  Handle dataset(H5Dcreate2(parent.id(), name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT));
  if (!dataset.valid()) throw parent.error(field, with_detail("cannot create dataset " + shape_string(dims)));
  if (elements > 0 && H5Dwrite(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    throw parent.error(field, with_detail("cannot write dataset " + shape_string(dims)));
  }
}

Dataset::Dataset(const Node& parent, const std::string& name) : file_(parent.file()), field_(parent.child(name)) {
  if (!has_link(parent, name)) throw file_error(file_, field_, "missing dataset");
  H5O_info_t info;
  if (H5Oget_info_by_name(parent.id(), name.c_str(), &info, H5P_DEFAULT) < 0) {
    throw file_error(file_, field_, with_detail("cannot read the object's header (damaged file?)"));
  }
  if (info.type != H5O_TYPE_DATASET) throw file_error(file_, field_, "expected a dataset");
  handle_ = Handle(H5Dopen2(parent.id(), name.c_str(), H5P_DEFAULT));
  if (!handle_.valid()) throw file_error(file_, field_, with_detail("cannot open dataset"));
  Handle space(H5Dget_space(handle_.get()));
  const int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
  if (rank < 0) throw file_error(file_, field_, with_detail("cannot read the dataset's shape"));
  shape_.resize(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), shape_.data(), nullptr);
}

void Dataset::expect_shape(const std::vector<Dim>& expected) const {
  bool ok = expected.size() == shape_.size();
  std::string because;  // when a named size (N) is what differs, say what it stands for
  for (std::size_t i = 0; ok && i < expected.size(); ++i) {
    if (expected[i].size == Dim::kAny || expected[i].size == shape_[i]) continue;
    ok = false;
    if (expected[i].symbol != nullptr)
      because = std::string(" with ") + expected[i].symbol + " = " + std::to_string(expected[i].size);
  }
  if (ok) return;
  std::string want = "(";
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (i > 0) want += ", ";
    if (expected[i].symbol != nullptr) {
      want += expected[i].symbol;
    } else if (expected[i].size == Dim::kAny) {
      want += "*";
    } else {
      want += std::to_string(expected[i].size);
    }
  }
  want += expected.size() == 1 ? ",)" : ")";
  throw file_error(file_, field_, "expected shape " + want + because + ", got " + shape_string(shape_));
}

void Dataset::expect_integer(std::size_t bytes, bool is_signed) const {
  auto name = [](bool sign, std::size_t size) { return std::string(sign ? "int" : "uint") + std::to_string(8 * size); };
  Handle type(H5Dget_type(handle_.get()));
  const H5T_class_t type_class = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  const std::size_t size = type.valid() ? H5Tget_size(type.get()) : 0;
  if (type_class != H5T_INTEGER) {
    throw file_error(file_, field_, "expected dtype " + name(is_signed, bytes) + ", got " + class_name(type_class));
  }
  const bool sign = H5Tget_sign(type.get()) == H5T_SGN_2;
  if (size != bytes || sign != is_signed) {
    throw file_error(file_, field_, "expected dtype " + name(is_signed, bytes) + ", got " + name(sign, size));
  }
}

namespace {

std::string fmt_bytes(double bytes) {
  char text[32];
  std::snprintf(text, sizeof text, bytes < 1e6 ? "%.0f bytes" : "%.3g bytes", bytes);
  return text;
}

}  // namespace

std::size_t Dataset::num_elements(std::size_t element_bytes) const {
  std::size_t n = 1;
  for (hsize_t d : shape_) {
    if (d != 0 && n > std::numeric_limits<std::size_t>::max() / d) {
      throw file_error(file_, field_, "its shape " + shape_string(shape_) + " overflows (damaged file?)");
    }
    n *= static_cast<std::size_t>(d);
  }
  if (n == 0) return 0;
  // What is stored lies in the file, and deflate (seil's only compression, with shuffle)
  // expands at most 1032-fold; 1 MiB more for datasets made of their fill value.
  std::error_code ec;
  const std::uintmax_t file_bytes = std::filesystem::file_size(file_, ec);
  const double stored = static_cast<double>(
      std::min<std::uintmax_t>(H5Dget_storage_size(handle_.get()), ec ? ~std::uintmax_t{0} : file_bytes));
  const double claimed = static_cast<double>(n) * static_cast<double>(element_bytes);
  if (claimed > stored * 1032 + (1 << 20)) {
    throw file_error(file_, field_,
                     "its shape " + shape_string(shape_) + " claims " + fmt_bytes(claimed) + ", more than its " +
                         fmt_bytes(stored) + " in the file can hold (damaged file?)");
  }
  return n;
}

void Dataset::read_stored(hid_t file_type, void* out) const {
  if (read_chunked(handle_.get(), shape_, file_type, out, file_, field_)) return;
  if (H5Dread(handle_.get(), file_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0) {
    throw file_error(file_, field_, with_detail("cannot read dataset " + shape_string(shape_)));
  }
}

void Dataset::read_raw(hid_t memory_type, void* out) const {
  Handle type(H5Dget_type(handle_.get()));
  const H5T_class_t type_class = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) {
    throw file_error(file_, field_, "expected a numeric dataset, got " + class_name(type_class));
  }
  const std::size_t file_bytes = H5Tget_size(type.get()), memory_bytes = H5Tget_size(memory_type);
  // A damaged type of gigabytes per number would have HDF5 fill and convert gigabytes for it.
  if (file_bytes == 0 || file_bytes > 16) {
    throw file_error(file_, field_,
                     "its numbers are " + std::to_string(file_bytes) + " bytes each, not 1 to 16 (damaged file?)");
  }
  const std::size_t n = num_elements(std::max(file_bytes, memory_bytes));
  if (n == 0) return;
  // In the file's layout first, then converted in place (which needs room for the larger type).
  std::vector<unsigned char> staged(file_bytes == memory_bytes ? 0 : n * std::max(file_bytes, memory_bytes));
  void* buffer = staged.empty() ? out : staged.data();
  read_stored(type.get(), buffer);
  if (H5Tconvert(type.get(), memory_type, n, buffer, nullptr, H5P_DEFAULT) < 0) {
    throw file_error(file_, field_, with_detail("cannot convert the dataset's elements"));
  }
  if (!staged.empty()) std::memcpy(out, staged.data(), n * memory_bytes);
}

std::vector<std::uint8_t> Dataset::read_bytes() const {
  Handle type(H5Dget_type(handle_.get()));
  if (!type.valid()) throw file_error(file_, field_, with_detail("cannot read the dataset's type"));
  const std::size_t element_bytes = H5Tget_size(type.get());
  std::vector<std::uint8_t> bytes(num_elements(element_bytes) * element_bytes);
  if (!bytes.empty()) read_stored(type.get(), bytes.data());
  return bytes;
}

// ---- attributes ----

namespace {

Handle create_attr(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                   hid_t file_type, hid_t space) {
  // Rewriting an attribute (editing a file) replaces it.
  if (H5Aexists(loc, name.c_str()) > 0) H5Adelete(loc, name.c_str());
  Handle attr(H5Acreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT));
  if (!attr.valid()) throw file_error(file, attr_field_of(field, name), with_detail("cannot create attribute"));
  return attr;
}

Handle open_attr(hid_t loc, const std::string& file, const std::string& field, const std::string& name) {
  if (H5Aexists(loc, name.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw file_error(file, attr_field_of(field, name), "missing attribute");
  }
  Handle attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT));
  if (!attr.valid()) throw file_error(file, attr_field_of(field, name), with_detail("cannot open attribute"));
  return attr;
}

}  // namespace

void write_attr_string(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                       const std::string& value, StringKind kind) {
  const bool variable = kind == StringKind::kVariable;
  Handle type(H5Tcopy(H5T_C_S1));
  const std::size_t size = variable ? H5T_VARIABLE : std::max<std::size_t>(1, value.size());
  if (!type.valid() || H5Tset_size(type.get(), size) < 0 || H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0 ||
      (!variable && H5Tset_strpad(type.get(), H5T_STR_NULLPAD) < 0)) {
    throw file_error(file, attr_field_of(field, name), with_detail("cannot create string type"));
  }
  Handle space(H5Screate(H5S_SCALAR));
  Handle attr = create_attr(loc, file, field, name, type.get(), space.get());
  const char* text = value.c_str();
  const herr_t written = variable ? H5Awrite(attr.get(), type.get(), &text) : H5Awrite(attr.get(), type.get(), text);
  if (written < 0) throw file_error(file, attr_field_of(field, name), with_detail("cannot write attribute"));
}

void write_attr_raw(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                    hid_t file_type, hid_t memory_type, const void* data, hsize_t count, bool scalar) {
  Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr));
  Handle attr = create_attr(loc, file, field, name, file_type, space.get());
  if (H5Awrite(attr.get(), memory_type, data) < 0) {
    throw file_error(file, attr_field_of(field, name), with_detail("cannot write attribute"));
  }
}

bool has_attr(hid_t loc, const std::string& name) {
  const htri_t exists = H5Aexists(loc, name.c_str());
  if (exists < 0) H5Eclear2(H5E_DEFAULT);
  return exists > 0;
}

std::string read_attr_string(hid_t loc, const std::string& file, const std::string& field, const std::string& name) {
  const std::string where = attr_field_of(field, name);
  Handle attr = open_attr(loc, file, field, name);
  Handle type(H5Aget_type(attr.get()));
  Handle space(H5Aget_space(attr.get()));
  if (!type.valid() || H5Tget_class(type.get()) != H5T_STRING) throw file_error(file, where, "expected a string");
  if (H5Sget_simple_extent_npoints(space.get()) != 1) throw file_error(file, where, "expected a single string");
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle memory(H5Tcopy(H5T_C_S1));
    H5Tset_size(memory.get(), H5T_VARIABLE);
    H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
    char* text = nullptr;
    if (H5Aread(attr.get(), memory.get(), &text) < 0) throw file_error(file, where, with_detail("cannot read"));
    std::string value = text ? text : "";
    H5free_memory(text);
    return value;
  }
  // seil writes fixed-length strings below HDF5's 64 KiB limit for compact attributes (longer
  // values are variable-length): a larger size is a damaged type, not an allocation to make.
  const std::size_t size = H5Tget_size(type.get());
  if (size > (std::size_t{1} << 20)) {
    throw file_error(file, where, "a fixed-length string of " + std::to_string(size) + " bytes (damaged file?)");
  }
  std::string value(size, '\0');
  if (H5Aread(attr.get(), type.get(), value.data()) < 0) throw file_error(file, where, with_detail("cannot read"));
  value.resize(std::strlen(value.c_str()));  // fixed-length strings are NUL- or space-padded
  while (!value.empty() && value.back() == ' ') value.pop_back();
  return value;
}

void read_attr_raw(hid_t loc, const std::string& file, const std::string& field, const std::string& name,
                   hid_t memory_type, void* out, hsize_t count) {
  const std::string where = attr_field_of(field, name);
  Handle attr = open_attr(loc, file, field, name);
  Handle type(H5Aget_type(attr.get()));
  Handle space(H5Aget_space(attr.get()));
  const H5T_class_t type_class = type.valid() ? H5Tget_class(type.get()) : H5T_NO_CLASS;
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT) {
    throw file_error(file, where, "expected a number, got " + class_name(type_class));
  }
  const hssize_t points = H5Sget_simple_extent_npoints(space.get());
  if (points != static_cast<hssize_t>(count)) {
    throw file_error(
        file, where,
        "expected " + std::to_string(count) + " value(s), got " + std::to_string(static_cast<long>(points)));
  }
  if (H5Aread(attr.get(), memory_type, out) < 0) throw file_error(file, where, with_detail("cannot read"));
}

}  // namespace seil::data::h5
