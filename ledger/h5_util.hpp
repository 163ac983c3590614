#pragma once
/// \file h5_util.hpp
/// Internal: RAII handles and checked helpers over the HDF5 C API. This is the
/// only header that includes hdf5.h; it is never included by a public header.
///
/// Every helper checks every HDF5 return value and throws h5::Failure naming
/// the object path and the innermost HDF5 error message; callers turn that
/// into a ledger::Error or a verify() Problem with the step and file added.
/// HDF5's automatic error-stack printing is switched off (h5::init) so a
/// damaged file never spams stderr.
#include <hdf5.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace jamlab::ledger::h5 {

/// A failed HDF5 operation on one object of a file.
struct Failure : std::runtime_error {
  /// `object`: HDF5 path ("/particles/grains/position/value"); `what`: the reason.
  Failure(std::string object, const std::string& what) : std::runtime_error(what), object(std::move(object)) {}
  std::string object;  ///< HDF5 path of the object involved ("" for the file itself)
};

/// Initialise the library once and switch off error printing for this thread
/// (HDF5 is built thread-safe on Debian, where the setting is per thread).
void init();

/// The innermost message of the current HDF5 error stack (then cleared), or "".
std::string take_error();

/// Throw Failure(object, what + ": " + take_error()).
[[noreturn]] void fail(const std::string& object, const std::string& what);

/// Owning HDF5 identifier; closes with the matching H5*close. Move-only.
class Handle {
 public:
  /// Kinds of identifier, selecting the close function.
  enum class Kind { File, Group, Dataset, Dataspace, Datatype, Attribute, Plist };
  Handle() = default;
  /// Take ownership of `id` (negative ids are rejected by callers before this).
  Handle(hid_t id, Kind kind) : id_(id), kind_(kind) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), kind_(o.kind_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) { reset(); id_ = o.id_; kind_ = o.kind_; o.id_ = H5I_INVALID_HID; }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  /// The raw identifier.
  hid_t get() const { return id_; }
  /// Close now; errors are ignored (used on unwinding).
  void reset();
  /// Close now and throw Failure when HDF5 reports an error (files: flush errors).
  void close_checked(const std::string& object);

 private:
  hid_t id_ = H5I_INVALID_HID;
  Kind kind_ = Kind::Plist;
};

/// Check an identifier-returning call: throws Failure(object, what) when id < 0.
Handle check(hid_t id, Handle::Kind kind, const std::string& object, const std::string& what);
/// Check a herr_t-returning call.
void check(herr_t rc, const std::string& object, const std::string& what);

// ---- files ------------------------------------------------------------------
/// Create (truncate) a file with a user block of `userblock` bytes and the
/// HDF5 1.10 object format (checksummed metadata).
Handle create_file(const std::filesystem::path& p, std::uint64_t userblock);
/// Open a file read-only from disk (no HDF5 file locking: ledger files are immutable).
Handle open_file(const std::filesystem::path& p);
/// Open an in-memory copy of a file read-only (the bytes that were checksummed).
Handle open_image(const std::vector<std::uint8_t>& bytes, const std::string& name);
/// True when the file carries an HDF5 signature (at 0, 512, 1024, ...).
bool is_hdf5(const std::filesystem::path& p);

// ---- groups and links -------------------------------------------------------
/// Create a group `name` under `loc`.
Handle create_group(hid_t loc, const std::string& name);
/// Open the group at `path` relative to `loc`.
Handle open_group(hid_t loc, const std::string& path);
/// True when every component of `path` exists (no error when one is missing).
bool exists(hid_t loc, const std::string& path);
/// What read_table reports when a table's compound type is not the expected
/// one (for index.h5: written by a build with other record fields).
inline constexpr const char* kTableColumnsDiffer = "table columns differ from this build's";
/// True when `loc` carries an attribute of this name.
bool attr_exists(hid_t loc, const std::string& name);
/// A hard link `name` under `loc` to the object at absolute `target`.
void hard_link(hid_t loc, const std::string& target, const std::string& name);
/// An external link `name` under `loc` to `object` in `file` (relative paths are
/// resolved by HDF5 relative to the linking file's folder).
void external_link(hid_t loc, const std::string& name, const std::string& file, const std::string& object);

// ---- attributes -------------------------------------------------------------
void write_attr(hid_t loc, const std::string& name, std::int64_t v);   ///< int64 scalar
void write_attr(hid_t loc, const std::string& name, std::uint64_t v);  ///< uint64 scalar
void write_attr(hid_t loc, const std::string& name, std::int32_t v);   ///< int32 scalar
void write_attr(hid_t loc, const std::string& name, double v);         ///< float64 scalar
void write_attr_bool(hid_t loc, const std::string& name, bool v);      ///< int8 scalar 0/1
void write_attr(hid_t loc, const std::string& name, const std::string& v); ///< fixed-length UTF-8 string
void write_attr(hid_t loc, const std::string& name, const std::vector<std::int32_t>& v); ///< int32[n]
void write_attr(hid_t loc, const std::string& name, const std::vector<double>& v);       ///< float64[n]
void write_attr(hid_t loc, const std::string& name, const std::vector<std::string>& v);  ///< fixed-length string[n]

// Readers: the stored type must be exactly the one written above (no
// conversion), else Failure naming "<object> attribute <name>".
std::int64_t read_attr_i64(hid_t loc, const std::string& name, const std::string& object);   ///< int64 scalar
std::uint64_t read_attr_u64(hid_t loc, const std::string& name, const std::string& object);  ///< uint64 scalar
std::int32_t read_attr_i32(hid_t loc, const std::string& name, const std::string& object);   ///< int32 scalar
double read_attr_f64(hid_t loc, const std::string& name, const std::string& object);         ///< float64 scalar
bool read_attr_bool(hid_t loc, const std::string& name, const std::string& object);          ///< int8 0/1
std::string read_attr_str(hid_t loc, const std::string& name, const std::string& object);    ///< fixed-length string
std::vector<double> read_attr_f64s(hid_t loc, const std::string& name, const std::string& object);       ///< float64[n]
std::vector<std::int32_t> read_attr_i32s(hid_t loc, const std::string& name, const std::string& object); ///< int32[n]
/// True when `loc` has an attribute `name`.
bool has_attr(hid_t loc, const std::string& name);

// ---- datasets -----------------------------------------------------------------
/// Element types the ledger stores (little-endian in the file, native in memory).
enum class Type { F64, I64, U64, I32, U32, I8 };

/// Storage options of a dataset.
struct DatasetOptions {
  bool compress = true;          ///< chunked + shuffle + deflate + Fletcher-32 (non-empty only)
  bool fill_minus_one = false;   ///< declare -1 as fill value (H5MD `id`)
};

/// Write an array of `dims` elements of `type` from `data` (row-major).
void write_array(hid_t loc, const std::string& name, Type type, const void* data,
                 const std::vector<hsize_t>& dims, const DatasetOptions& opt = {});
/// Read a whole array whose file type is exactly `type` (no conversion, so
/// the bits are the stored bits) and whose shape is `dims`; throws Failure
/// naming `object` otherwise. `data` must hold the product of dims elements.
void read_array(hid_t loc, const std::string& name, Type type, void* data, const std::vector<hsize_t>& dims,
                const std::string& object);
/// Shape of a dataset (throws when absent).
std::vector<hsize_t> dataset_dims(hid_t loc, const std::string& name, const std::string& object);
/// A scalar dataset holding one fixed-length UTF-8 string (JSON texts).
void write_text(hid_t loc, const std::string& name, const std::string& text);
/// Read a text written by write_text.
std::string read_text(hid_t loc, const std::string& name, const std::string& object);

// ---- compound table (the index) --------------------------------------------
/// One member of a compound row type.
struct Member {
  std::string name;  ///< column name
  std::size_t offset;///< byte offset in the in-memory row
  Type type;         ///< numeric member (when hash_chars == 0)
  std::size_t hash_chars = 0; ///< > 0: fixed-length string of this many chars
};
/// Build the compound datatype for rows of `row_size` bytes (file = memory layout, packed).
Handle compound_type(const std::vector<Member>& members, std::size_t row_size, bool file_layout);

/// Write `n` rows of compound `type` (its file layout equals its memory layout).
void write_table(hid_t loc, const std::string& name, hid_t type, const void* rows, hsize_t n);
/// Read a 1-D table whose datatype equals `type` exactly; returns the rows' bytes.
std::vector<std::uint8_t> read_table(hid_t loc, const std::string& name, hid_t type, hsize_t& n,
                                     const std::string& object);

// ---- byte ranges of stored data (for the seal's per-object checksums) -------
/// A byte range of the file that belongs to one object.
struct ObjectRange {
  std::string name;          ///< HDF5 path, with " (header)" for object headers
  std::uint64_t offset = 0;  ///< absolute file offset (user block included)
  std::uint64_t length = 0;  ///< bytes
};
/// Data ranges of every dataset (all chunks coalesced into one span) and the
/// object headers stored in one piece, for a file opened read-only.
std::vector<ObjectRange> object_ranges(hid_t file, std::uint64_t base_offset);

/// The HDF5 library version, "1.10.8".
std::string library_version();

}  // namespace jamlab::ledger::h5
