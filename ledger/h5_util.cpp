#include "ledger/h5_util.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>
#include <mutex>

namespace jamlab::ledger::h5 {

void init() {
  static std::once_flag once;
  std::call_once(once, [] { H5open(); });
  // Per thread in a thread-safe HDF5 build, hence on every entry, not once.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

namespace {
herr_t innermost(unsigned n, const H5E_error2_t* e, void* out) {
  // Walking upward, entry 0 is the innermost (root-cause) error.
  if (n == 0 && e && e->desc) *static_cast<std::string*>(out) = e->desc;
  return 0;
}
}  // namespace

std::string take_error() {
  std::string msg;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg;
}

void fail(const std::string& object, const std::string& what) {
  std::string e = take_error();
  throw Failure(object, e.empty() ? what : what + ": " + e);
}

void Handle::reset() {
  if (id_ < 0) return;
  switch (kind_) {
    case Kind::File: H5Fclose(id_); break;
    case Kind::Group: H5Gclose(id_); break;
    case Kind::Dataset: H5Dclose(id_); break;
    case Kind::Dataspace: H5Sclose(id_); break;
    case Kind::Datatype: H5Tclose(id_); break;
    case Kind::Attribute: H5Aclose(id_); break;
    case Kind::Plist: H5Pclose(id_); break;
  }
  id_ = H5I_INVALID_HID;
}

void Handle::close_checked(const std::string& object) {
  if (id_ < 0) return;
  herr_t rc = 0;
  switch (kind_) {
    case Kind::File: rc = H5Fclose(id_); break;
    case Kind::Group: rc = H5Gclose(id_); break;
    case Kind::Dataset: rc = H5Dclose(id_); break;
    case Kind::Dataspace: rc = H5Sclose(id_); break;
    case Kind::Datatype: rc = H5Tclose(id_); break;
    case Kind::Attribute: rc = H5Aclose(id_); break;
    case Kind::Plist: rc = H5Pclose(id_); break;
  }
  id_ = H5I_INVALID_HID;
  if (rc < 0) fail(object, "close failed");
}

Handle check(hid_t id, Handle::Kind kind, const std::string& object, const std::string& what) {
  if (id < 0) fail(object, what);
  return Handle(id, kind);
}

void check(herr_t rc, const std::string& object, const std::string& what) {
  if (rc < 0) fail(object, what);
}

namespace {
using K = Handle::Kind;

Handle plist(hid_t cls, const std::string& what) { return check(H5Pcreate(cls), K::Plist, "", what); }

Handle file_access(bool core_image) {
  Handle fapl = plist(H5P_FILE_ACCESS, "file access property list");
  // 1.10 object format: superblock v3, v2 object headers, checksummed chunk
  // indexes; everything HDF5 reads back is verified by its own checksums.
  check(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST), "", "libver bounds");
  if (core_image) check(H5Pset_fapl_core(fapl.get(), 1 << 20, 0), "", "core driver");
  // Ledger files are immutable once renamed into place and the ledger has its
  // own writer lock, so HDF5's flock-based locking only adds failure modes
  // (NFS, read-only media).
  check(H5Pset_file_locking(fapl.get(), 0, 1), "", "file locking");
  return fapl;
}

hid_t file_type(Type t) {
  switch (t) {
    case Type::F64: return H5T_IEEE_F64LE;
    case Type::I64: return H5T_STD_I64LE;
    case Type::U64: return H5T_STD_U64LE;
    case Type::I32: return H5T_STD_I32LE;
    case Type::U32: return H5T_STD_U32LE;
    case Type::I8: return H5T_STD_I8LE;
  }
  return H5T_IEEE_F64LE;
}
hid_t mem_type(Type t) {
  switch (t) {
    case Type::F64: return H5T_NATIVE_DOUBLE;
    case Type::I64: return H5T_NATIVE_INT64;
    case Type::U64: return H5T_NATIVE_UINT64;
    case Type::I32: return H5T_NATIVE_INT32;
    case Type::U32: return H5T_NATIVE_UINT32;
    case Type::I8: return H5T_NATIVE_INT8;
  }
  return H5T_NATIVE_DOUBLE;
}
std::size_t type_size(Type t) {
  if (t == Type::I8) return 1;
  return (t == Type::I32 || t == Type::U32) ? 4 : 8;
}
const char* type_name(Type t) {
  switch (t) {
    case Type::F64: return "float64";
    case Type::I64: return "int64";
    case Type::U64: return "uint64";
    case Type::I32: return "int32";
    case Type::U32: return "uint32";
    case Type::I8: return "int8";
  }
  return "?";
}

Handle string_type(std::size_t chars) {
  Handle t = check(H5Tcopy(H5T_C_S1), K::Datatype, "", "string type");
  check(H5Tset_size(t.get(), std::max<std::size_t>(chars, 1)), "", "string size");
  check(H5Tset_strpad(t.get(), H5T_STR_NULLPAD), "", "string padding");
  check(H5Tset_cset(t.get(), H5T_CSET_UTF8), "", "string charset");
  return t;
}

Handle simple_space(const std::vector<hsize_t>& dims, const std::string& obj) {
  if (dims.empty()) return check(H5Screate(H5S_SCALAR), K::Dataspace, obj, "scalar dataspace");
  return check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), K::Dataspace, obj, "dataspace");
}

void write_attr_raw(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype, const void* data,
                    const std::vector<hsize_t>& dims) {
  Handle space = simple_space(dims, name);
  Handle a = check(H5Acreate2(loc, name.c_str(), ftype, space.get(), H5P_DEFAULT, H5P_DEFAULT), K::Attribute,
                   name, "create attribute");
  check(H5Awrite(a.get(), mtype, data), name, "write attribute");
  a.close_checked(name);
}

/// Open attribute `name`, check that its file type equals `expect` and that it
/// holds `count` elements (0: any count, returned).
Handle open_attr(hid_t loc, const std::string& name, const std::string& obj, hid_t expect, hsize_t& count,
                 const char* what) {
  const std::string where = obj + " attribute " + name;
  const htri_t ex = H5Aexists(loc, name.c_str());
  if (ex < 0) fail(where, "cannot query attribute");
  if (ex == 0) throw Failure(where, "attribute missing");
  Handle a = check(H5Aopen(loc, name.c_str(), H5P_DEFAULT), K::Attribute, where, "cannot open attribute");
  Handle t = check(H5Aget_type(a.get()), K::Datatype, where, "attribute type");
  if (expect >= 0 && H5Tequal(t.get(), expect) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Failure(where, std::string("attribute is not ") + what);
  }
  Handle s = check(H5Aget_space(a.get()), K::Dataspace, where, "attribute dataspace");
  const hssize_t n = H5Sget_simple_extent_npoints(s.get());
  if (n < 0) fail(where, "attribute extent");
  if (count != 0 && static_cast<hsize_t>(n) != count)
    throw Failure(where, "attribute has " + std::to_string(n) + " elements, expected " + std::to_string(count));
  count = static_cast<hsize_t>(n);
  return a;
}

template <class T>
T read_scalar_attr(hid_t loc, const std::string& name, const std::string& obj, hid_t ftype, hid_t mtype,
                   const char* what) {
  hsize_t n = 1;
  Handle a = open_attr(loc, name, obj, ftype, n, what);
  T v{};
  check(H5Aread(a.get(), mtype, &v), obj + " attribute " + name, "read attribute");
  return v;
}
}  // namespace

// ---- files --------------------------------------------------------------------

Handle create_file(const std::filesystem::path& p, std::uint64_t userblock) {
  Handle fcpl = plist(H5P_FILE_CREATE, "file creation property list");
  if (userblock) check(H5Pset_userblock(fcpl.get(), userblock), "", "user block");
  Handle fapl = file_access(false);
  return check(H5Fcreate(p.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), K::File, "", "cannot create HDF5 file");
}

Handle open_file(const std::filesystem::path& p) {
  Handle fapl = file_access(false);
  return check(H5Fopen(p.c_str(), H5F_ACC_RDONLY, fapl.get()), K::File, "", "cannot open as HDF5");
}

Handle open_image(const std::vector<std::uint8_t>& bytes, const std::string& name) {
  Handle fapl = file_access(true);
  // The image is copied by HDF5, so `bytes` need not outlive the handle.
  check(H5Pset_file_image(fapl.get(), const_cast<std::uint8_t*>(bytes.data()), bytes.size()), "", "file image");
  // The core driver refuses a name that exists on disk when given an image,
  // and treats two open images of one name as the same file: use a unique
  // name that can never exist ("/dev/null/..." is never a folder).
  static std::atomic<std::uint64_t> serial{0};
  const std::string image_name = "/dev/null/jamlab-image-" + std::to_string(serial++) + "/" + name;
  return check(H5Fopen(image_name.c_str(), H5F_ACC_RDONLY, fapl.get()), K::File, "", "cannot open as HDF5");
}

bool is_hdf5(const std::filesystem::path& p) {
  const htri_t r = H5Fis_hdf5(p.c_str());
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

// ---- groups and links ---------------------------------------------------------

Handle create_group(hid_t loc, const std::string& name) {
  return check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), K::Group, name,
               "create group");
}

Handle open_group(hid_t loc, const std::string& path) {
  if (!exists(loc, path)) throw Failure(path, "group missing");
  return check(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), K::Group, path, "cannot open group");
}

bool attr_exists(hid_t loc, const std::string& name) {
  const htri_t r = H5Aexists(loc, name.c_str());
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

bool exists(hid_t loc, const std::string& path) {
  // H5Lexists fails (rather than returning false) when an intermediate group
  // is missing, so test each prefix in turn.
  std::size_t pos = path.front() == '/' ? 1 : 0;
  while (pos <= path.size()) {
    const std::size_t next = path.find('/', pos);
    const std::string prefix = path.substr(0, next == std::string::npos ? path.size() : next);
    if (!prefix.empty() && prefix != "/") {
      const htri_t r = H5Lexists(loc, prefix.c_str(), H5P_DEFAULT);
      if (r <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
      const htri_t o = H5Oexists_by_name(loc, prefix.c_str(), H5P_DEFAULT);
      if (o <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
    }
    if (next == std::string::npos) break;
    pos = next + 1;
  }
  return true;
}

void hard_link(hid_t loc, const std::string& target, const std::string& name) {
  check(H5Lcreate_hard(loc, target.c_str(), loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT), name, "hard link");
}

void external_link(hid_t loc, const std::string& name, const std::string& file, const std::string& object) {
  check(H5Lcreate_external(file.c_str(), object.c_str(), loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT), name,
        "external link");
}

// ---- attributes -----------------------------------------------------------------

void write_attr(hid_t loc, const std::string& name, std::int64_t v) {
  write_attr_raw(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v, {});
}
void write_attr(hid_t loc, const std::string& name, std::uint64_t v) {
  write_attr_raw(loc, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &v, {});
}
void write_attr(hid_t loc, const std::string& name, std::int32_t v) {
  write_attr_raw(loc, name, H5T_STD_I32LE, H5T_NATIVE_INT32, &v, {});
}
void write_attr(hid_t loc, const std::string& name, double v) {
  write_attr_raw(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, {});
}
void write_attr_bool(hid_t loc, const std::string& name, bool v) {
  const std::int8_t b = v ? 1 : 0;
  write_attr_raw(loc, name, H5T_STD_I8LE, H5T_NATIVE_INT8, &b, {});
}
void write_attr(hid_t loc, const std::string& name, const std::string& v) {
  Handle t = string_type(v.size());
  std::string buf = v.empty() ? std::string(1, '\0') : v;
  write_attr_raw(loc, name, t.get(), t.get(), buf.data(), {});
}
void write_attr(hid_t loc, const std::string& name, const std::vector<std::int32_t>& v) {
  write_attr_raw(loc, name, H5T_STD_I32LE, H5T_NATIVE_INT32, v.data(), {v.size()});
}
void write_attr(hid_t loc, const std::string& name, const std::vector<double>& v) {
  write_attr_raw(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), {v.size()});
}
void write_attr(hid_t loc, const std::string& name, const std::vector<std::string>& v) {
  std::size_t w = 1;
  for (const auto& s : v) w = std::max(w, s.size());
  std::string buf(w * v.size(), '\0');
  for (std::size_t i = 0; i < v.size(); ++i) std::memcpy(&buf[i * w], v[i].data(), v[i].size());
  Handle t = string_type(w);
  write_attr_raw(loc, name, t.get(), t.get(), buf.data(), {v.size()});
}

bool has_attr(hid_t loc, const std::string& name) {
  const htri_t r = H5Aexists(loc, name.c_str());
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

std::int64_t read_attr_i64(hid_t loc, const std::string& name, const std::string& obj) {
  return read_scalar_attr<std::int64_t>(loc, name, obj, H5T_STD_I64LE, H5T_NATIVE_INT64, "int64");
}
std::uint64_t read_attr_u64(hid_t loc, const std::string& name, const std::string& obj) {
  return read_scalar_attr<std::uint64_t>(loc, name, obj, H5T_STD_U64LE, H5T_NATIVE_UINT64, "uint64");
}
std::int32_t read_attr_i32(hid_t loc, const std::string& name, const std::string& obj) {
  return read_scalar_attr<std::int32_t>(loc, name, obj, H5T_STD_I32LE, H5T_NATIVE_INT32, "int32");
}
double read_attr_f64(hid_t loc, const std::string& name, const std::string& obj) {
  return read_scalar_attr<double>(loc, name, obj, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, "float64");
}
bool read_attr_bool(hid_t loc, const std::string& name, const std::string& obj) {
  const auto v = read_scalar_attr<std::int8_t>(loc, name, obj, H5T_STD_I8LE, H5T_NATIVE_INT8, "int8");
  if (v != 0 && v != 1) throw Failure(obj + " attribute " + name, "boolean attribute is " + std::to_string(v));
  return v == 1;
}

std::string read_attr_str(hid_t loc, const std::string& name, const std::string& obj) {
  const std::string where = obj + " attribute " + name;
  hsize_t n = 1;
  Handle a = open_attr(loc, name, obj, -1, n, "a string");
  Handle t = check(H5Aget_type(a.get()), K::Datatype, where, "attribute type");
  if (H5Tget_class(t.get()) != H5T_STRING || H5Tis_variable_str(t.get()) != 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Failure(where, "attribute is not a fixed-length string");
  }
  const std::size_t size = H5Tget_size(t.get());
  if (size == 0 || size > (std::size_t{1} << 30)) throw Failure(where, "implausible string size");
  std::string buf(size, '\0');
  check(H5Aread(a.get(), t.get(), buf.data()), where, "read attribute");
  buf.resize(std::strlen(buf.c_str()));
  return buf;
}

std::vector<double> read_attr_f64s(hid_t loc, const std::string& name, const std::string& obj) {
  hsize_t n = 0;
  Handle a = open_attr(loc, name, obj, H5T_IEEE_F64LE, n, "float64");
  std::vector<double> v(n);
  check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()), obj + " attribute " + name, "read attribute");
  return v;
}

std::vector<std::int32_t> read_attr_i32s(hid_t loc, const std::string& name, const std::string& obj) {
  hsize_t n = 0;
  Handle a = open_attr(loc, name, obj, H5T_STD_I32LE, n, "int32");
  std::vector<std::int32_t> v(n);
  check(H5Aread(a.get(), H5T_NATIVE_INT32, v.data()), obj + " attribute " + name, "read attribute");
  return v;
}

// ---- datasets -------------------------------------------------------------------

void write_array(hid_t loc, const std::string& name, Type type, const void* data, const std::vector<hsize_t>& dims,
                 const DatasetOptions& opt) {
  Handle space = simple_space(dims, name);
  Handle dcpl = plist(H5P_DATASET_CREATE, "dataset creation property list");
  hsize_t total = 1;
  for (hsize_t d : dims) total *= d;
  if (opt.compress && total > 0 && !dims.empty()) {
    // Chunks of at most ~1 MiB along the particle axis (the largest one).
    // Shuffle groups the bytes of each significance, so exponents and high
    // mantissa bytes compress; Fletcher-32 makes a flipped bit a read error
    // naming this dataset instead of silently wrong numbers.
    std::vector<hsize_t> chunk = dims;
    std::size_t axis = 0;
    for (std::size_t i = 0; i < dims.size(); ++i)
      if (dims[i] > dims[axis]) axis = i;
    hsize_t row = type_size(type);
    for (std::size_t i = 0; i < dims.size(); ++i)
      if (i != axis) row *= dims[i];
    const hsize_t max_rows = std::max<hsize_t>(1, (hsize_t{1} << 20) / row);
    chunk[axis] = std::min(dims[axis], max_rows);
    check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()), name, "chunk");
    check(H5Pset_shuffle(dcpl.get()), name, "shuffle filter");
    check(H5Pset_deflate(dcpl.get(), 6), name, "deflate filter");
    check(H5Pset_fletcher32(dcpl.get()), name, "fletcher32 filter");
  }
  if (opt.fill_minus_one) {
    const std::int64_t fill = -1;
    check(H5Pset_fill_value(dcpl.get(), H5T_NATIVE_INT64, &fill), name, "fill value");
  }
  Handle d = check(H5Dcreate2(loc, name.c_str(), file_type(type), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                   K::Dataset, name, "create dataset");
  if (total > 0) check(H5Dwrite(d.get(), mem_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name, "write dataset");
  d.close_checked(name);
}

std::vector<hsize_t> dataset_dims(hid_t loc, const std::string& name, const std::string& obj) {
  if (!exists(loc, name)) throw Failure(obj, "dataset missing");
  Handle d = check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), K::Dataset, obj, "cannot open dataset");
  Handle s = check(H5Dget_space(d.get()), K::Dataspace, obj, "dataspace");
  const int rank = H5Sget_simple_extent_ndims(s.get());
  if (rank < 0 || rank > 8) fail(obj, "bad rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(s.get(), dims.data(), nullptr) < 0) fail(obj, "dims");
  return dims;
}

void read_array(hid_t loc, const std::string& name, Type type, void* data, const std::vector<hsize_t>& dims,
                const std::string& obj) {
  if (!exists(loc, name)) throw Failure(obj, "dataset missing");
  Handle d = check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), K::Dataset, obj, "cannot open dataset");
  Handle t = check(H5Dget_type(d.get()), K::Datatype, obj, "datatype");
  if (H5Tequal(t.get(), file_type(type)) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Failure(obj, std::string("dataset is not little-endian ") + type_name(type));
  }
  Handle s = check(H5Dget_space(d.get()), K::Dataspace, obj, "dataspace");
  const int rank = H5Sget_simple_extent_ndims(s.get());
  if (rank != static_cast<int>(dims.size())) {
    H5Eclear2(H5E_DEFAULT);
    throw Failure(obj, "dataset has rank " + std::to_string(rank) + ", expected " + std::to_string(dims.size()));
  }
  std::vector<hsize_t> got(dims.size());
  if (rank > 0 && H5Sget_simple_extent_dims(s.get(), got.data(), nullptr) < 0) fail(obj, "dims");
  if (got != dims) {
    auto str = [](const std::vector<hsize_t>& v) {
      std::string r = "(";
      for (std::size_t i = 0; i < v.size(); ++i) r += (i ? ", " : "") + std::to_string(v[i]);
      return r + ")";
    };
    throw Failure(obj, "dataset has shape " + str(got) + ", expected " + str(dims));
  }
  hsize_t total = 1;
  for (hsize_t x : dims) total *= x;
  if (total == 0) return;
  check(H5Dread(d.get(), mem_type(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), obj, "cannot read dataset");
}

void write_text(hid_t loc, const std::string& name, const std::string& text) {
  Handle t = string_type(text.size());
  Handle space = simple_space({}, name);
  Handle d = check(H5Dcreate2(loc, name.c_str(), t.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   K::Dataset, name, "create text dataset");
  std::string buf = text.empty() ? std::string(1, '\0') : text;
  check(H5Dwrite(d.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), name, "write text");
  d.close_checked(name);
}

std::string read_text(hid_t loc, const std::string& name, const std::string& obj) {
  if (!exists(loc, name)) throw Failure(obj, "dataset missing");
  Handle d = check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), K::Dataset, obj, "cannot open dataset");
  Handle t = check(H5Dget_type(d.get()), K::Datatype, obj, "datatype");
  if (H5Tget_class(t.get()) != H5T_STRING || H5Tis_variable_str(t.get()) != 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Failure(obj, "dataset is not a fixed-length string");
  }
  Handle s = check(H5Dget_space(d.get()), K::Dataspace, obj, "dataspace");
  if (H5Sget_simple_extent_type(s.get()) != H5S_SCALAR) throw Failure(obj, "text dataset is not scalar");
  const std::size_t size = H5Tget_size(t.get());
  if (size == 0 || size > (std::size_t{1} << 30)) throw Failure(obj, "implausible string size");
  std::string buf(size, '\0');
  check(H5Dread(d.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), obj, "cannot read text");
  buf.resize(std::strlen(buf.c_str()));
  return buf;
}

// ---- compound -------------------------------------------------------------------

Handle compound_type(const std::vector<Member>& members, std::size_t row_size, bool file_layout) {
  Handle t = check(H5Tcreate(H5T_COMPOUND, row_size), K::Datatype, "", "compound type");
  for (const auto& m : members) {
    if (m.hash_chars) {
      Handle s = string_type(m.hash_chars);
      check(H5Tinsert(t.get(), m.name.c_str(), m.offset, s.get()), m.name, "compound member");
    } else {
      check(H5Tinsert(t.get(), m.name.c_str(), m.offset, file_layout ? file_type(m.type) : mem_type(m.type)),
            m.name, "compound member");
    }
  }
  return t;
}

void write_table(hid_t loc, const std::string& name, hid_t type, const void* rows, hsize_t n) {
  Handle space = simple_space({n}, name);
  Handle dcpl = plist(H5P_DATASET_CREATE, "dataset creation property list");
  if (n > 0) {
    const hsize_t chunk = std::min<hsize_t>(n, 4096);
    check(H5Pset_chunk(dcpl.get(), 1, &chunk), name, "chunk");
    check(H5Pset_shuffle(dcpl.get()), name, "shuffle filter");
    check(H5Pset_deflate(dcpl.get(), 6), name, "deflate filter");
    check(H5Pset_fletcher32(dcpl.get()), name, "fletcher32 filter");
  }
  Handle d = check(H5Dcreate2(loc, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                   K::Dataset, name, "create table");
  if (n > 0) check(H5Dwrite(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, rows), name, "write table");
  d.close_checked(name);
}

std::vector<std::uint8_t> read_table(hid_t loc, const std::string& name, hid_t type, hsize_t& n,
                                     const std::string& obj) {
  if (!exists(loc, name)) throw Failure(obj, "dataset missing");
  Handle d = check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), K::Dataset, obj, "cannot open dataset");
  Handle t = check(H5Dget_type(d.get()), K::Datatype, obj, "datatype");
  if (H5Tequal(t.get(), type) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Failure(obj, kTableColumnsDiffer);
  }
  Handle s = check(H5Dget_space(d.get()), K::Dataspace, obj, "dataspace");
  if (H5Sget_simple_extent_ndims(s.get()) != 1) throw Failure(obj, "table is not 1-D");
  if (H5Sget_simple_extent_dims(s.get(), &n, nullptr) < 0) fail(obj, "dims");
  const std::size_t row = H5Tget_size(type);
  if (n > (hsize_t{1} << 32)) throw Failure(obj, "implausible row count");
  std::vector<std::uint8_t> out(static_cast<std::size_t>(n) * row);
  if (n > 0) check(H5Dread(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), obj, "cannot read table");
  return out;
}

// ---- object ranges --------------------------------------------------------------

namespace {
struct RangeWalk {
  std::vector<ObjectRange>* out;
  std::uint64_t base;
  bool failed = false;
  std::string where;  ///< object and call that failed
};

herr_t visit_object_impl(hid_t root, const char* name, const H5O_info_t* info, RangeWalk* w) {
  const std::string path = std::string(name) == "." ? "/" : "/" + std::string(name);
  if (info->hdr.nchunks == 1 && info->addr != HADDR_UNDEF)
    w->out->push_back({path + " (object header)", w->base + info->addr, info->hdr.space.total});
  if (info->type != H5O_TYPE_DATASET) return 0;
  hid_t d = H5Dopen2(root, name, H5P_DEFAULT);
  if (d < 0) { w->failed = true; w->where = path + ": open"; return -1; }
  Handle dh(d, K::Dataset);
  Handle dcpl = check(H5Dget_create_plist(d), K::Plist, path, "dcpl");
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_CONTIGUOUS) {
    const haddr_t a = H5Dget_offset(d);  // absolute (includes the user block)
    const hsize_t n = H5Dget_storage_size(d);
    H5Eclear2(H5E_DEFAULT);
    if (a != HADDR_UNDEF && n > 0) w->out->push_back({path, a, n});
  } else if (layout == H5D_CHUNKED) {
    hsize_t nchunks = 0;
    // 1.10's chunk queries want the dataset's own dataspace, not H5S_ALL.
    const hid_t sp = H5Dget_space(d);
    if (sp < 0) { w->failed = true; w->where = path + ": dataspace"; return -1; }
    Handle space(sp, K::Dataspace);
    if (H5Dget_num_chunks(d, sp, &nchunks) < 0) { w->failed = true; w->where = path + ": chunk count"; return -1; }
    std::uint64_t lo = std::numeric_limits<std::uint64_t>::max(), hi = 0;
    for (hsize_t i = 0; i < nchunks; ++i) {
      hsize_t off[8];
      unsigned mask = 0;
      haddr_t addr = HADDR_UNDEF;
      hsize_t size = 0;
      if (H5Dget_chunk_info(d, sp, i, off, &mask, &addr, &size) < 0) {
        w->failed = true;
        w->where = path + ": chunk info";
        return -1;
      }
      if (addr == HADDR_UNDEF) continue;
      lo = std::min<std::uint64_t>(lo, w->base + addr);
      hi = std::max<std::uint64_t>(hi, w->base + addr + size);
    }
    if (hi > lo) w->out->push_back({path, lo, hi - lo});
  }
  return 0;
}

/// HDF5 calls this from C: no exception may cross it.
herr_t visit_object(hid_t root, const char* name, const H5O_info_t* info, void* data) noexcept {
  auto* w = static_cast<RangeWalk*>(data);
  try {
    return visit_object_impl(root, name, info, w);
  } catch (const std::exception& e) {
    w->failed = true;
    w->where = std::string(name) + ": " + e.what();
    return -1;
  }
}
}  // namespace

std::vector<ObjectRange> object_ranges(hid_t file, std::uint64_t base) {
  std::vector<ObjectRange> out;
  RangeWalk w{&out, base, false, {}};
  if (H5Ovisit2(file, H5_INDEX_NAME, H5_ITER_INC, visit_object, &w, H5O_INFO_BASIC | H5O_INFO_HDR) < 0 || w.failed)
    fail(w.where.empty() ? "/" : w.where, "cannot walk objects");
  return out;
}

std::string library_version() {
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  return std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel);
}

}  // namespace jamlab::ledger::h5
