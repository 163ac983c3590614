#include "ledger/index.hpp"

#include <cstring>
#include <type_traits>

#include "ledger/file_seal.hpp"
#include "ledger/fs_util.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/record_fields.hpp"
#include "ledger/step_file.hpp"
#include "ledger/step_hash.hpp"

namespace jamlab::ledger::detail {

namespace {
/// Columns of the /steps table: every fixed-size record field, packed.
struct Layout {
  std::vector<h5::Member> members;
  std::size_t row = 0;
};

const Layout& layout() {
  static const Layout l = [] {
    Layout out;
    StepRecord dummy;
    visit_record_fields(
        [&](const char* name, const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, std::string>) {
            return;  // strings stay in the step files
          } else if constexpr (std::is_same_v<T, Hash128>) {
            out.members.push_back({name, out.row, h5::Type::I8, 32});
            out.row += 32;
          } else {
            h5::Type t = std::is_same_v<T, bool> ? h5::Type::I8
                         : std::is_same_v<T, double> ? h5::Type::F64
                         : std::is_same_v<T, std::int64_t> ? h5::Type::I64
                                                           : h5::Type::U64;
            out.members.push_back({name, out.row, t, 0});
            out.row += sizeof(T);
          }
        },
        dummy);
    return out;
  }();
  return l;
}

void pack(const StepRecord& r, std::uint8_t* row) {
  visit_record_fields(
      [&](const char*, const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>) {
          return;
        } else if constexpr (std::is_same_v<T, Hash128>) {
          const std::string h = v.hex();
          std::memcpy(row, h.data(), 32);
          row += 32;
        } else if constexpr (std::is_same_v<T, bool>) {
          *row++ = v ? 1 : 0;
        } else {
          std::memcpy(row, &v, sizeof(T));  // little-endian host (see state_hash.cpp)
          row += sizeof(T);
        }
      },
      r);
}

bool unpack(const std::uint8_t* row, StepRecord& r) {
  bool ok = true;
  visit_record_fields(
      [&](const char*, auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>) {
          return;
        } else if constexpr (std::is_same_v<T, Hash128>) {
          ok = parse_hash(std::string_view(reinterpret_cast<const char*>(row), 32), v) && ok;
          row += 32;
        } else if constexpr (std::is_same_v<T, bool>) {
          ok = (*row == 0 || *row == 1) && ok;
          v = *row++ == 1;
        } else {
          std::memcpy(&v, row, sizeof(T));
          row += sizeof(T);
        }
      },
      r);
  return ok;
}

h5::Handle row_type() { return h5::compound_type(layout().members, layout().row, true); }

struct LinkWalk {
  std::vector<std::pair<std::string, std::string>>* out;
  bool failed = false;
};

herr_t visit_link_impl(hid_t g, const char* name, const H5L_info_t* info, LinkWalk* w) {
  if (info->type != H5L_TYPE_EXTERNAL) {
    w->out->emplace_back(std::string("states/") + name, "");
    return 0;
  }
  std::vector<char> buf(info->u.val_size + 1, '\0');
  if (H5Lget_val(g, name, buf.data(), buf.size(), H5P_DEFAULT) < 0) { w->failed = true; return -1; }
  const char* file = nullptr;
  const char* obj = nullptr;
  unsigned flags = 0;
  if (H5Lunpack_elink_val(buf.data(), info->u.val_size, &flags, &file, &obj) < 0) { w->failed = true; return -1; }
  w->out->emplace_back(std::string("states/") + name, std::string(file) + ":" + obj);
  return 0;
}

/// HDF5 calls this from C: no exception may cross it.
herr_t visit_link(hid_t g, const char* name, const H5L_info_t* info, void* data) noexcept {
  auto* w = static_cast<LinkWalk*>(data);
  try {
    return visit_link_impl(g, name, info, w);
  } catch (...) {
    w->failed = true;
    return -1;
  }
}
}  // namespace

void write_index(const std::filesystem::path& p, const std::string& ledger_id, const std::vector<StepRecord>& recs) {
  h5::init();
  try {
    h5::Handle f = h5::create_file(p, seal::kSmallUserblock);
    h5::write_attr(f.get(), "jamlab_format", static_cast<std::int32_t>(seal::kFormatVersion));
    h5::write_attr(f.get(), "jamlab_kind", std::string("index"));
    h5::write_attr(f.get(), "ledger_id", ledger_id);
    h5::write_attr(f.get(), "steps", static_cast<std::int64_t>(recs.size()));
    std::vector<std::uint8_t> rows(recs.size() * layout().row);
    for (std::size_t k = 0; k < recs.size(); ++k) pack(recs[k], rows.data() + k * layout().row);
    h5::Handle t = row_type();
    h5::write_table(f.get(), "steps", t.get(), rows.data(), recs.size());
    h5::Handle states = h5::create_group(f.get(), "states");
    for (const auto& r : recs) {
      const std::string name = fs::step_file_name(r.step);
      h5::external_link(states.get(), name.substr(0, name.size() - 3), "steps/" + name, "/");
    }
    h5::external_link(f.get(), "ledger", "ledger.h5", "/");
    f.close_checked("/");
  } catch (const h5::Failure& e) {
    throw Error(ErrorKind::Io, "cannot write " + p.string() + " (" + e.object + "): " + e.what());
  }
  seal::write(p, "index", seal::kSmallUserblock, {});
}

std::vector<StepRecord> read_index(const std::filesystem::path& p, const std::string& display, std::string& ledger_id) {
  h5::init();
  const auto chk = seal::check(p, "index", true);
  if (!chk.ok) throw FileError(chk.error, display, chk.field, chk.message);
  std::vector<StepRecord> out;
  try {
    h5::Handle f = h5::open_image(chk.bytes, display);
    if (h5::read_attr_str(f.get(), "jamlab_kind", "/") != "index")
      throw h5::Failure("/ attribute jamlab_kind", "not an index file");
    ledger_id = h5::read_attr_str(f.get(), "ledger_id", "/");
    h5::Handle t = row_type();
    hsize_t n = 0;
    const auto rows = h5::read_table(f.get(), "steps", t.get(), n, "/steps");
    if (static_cast<std::int64_t>(n) != h5::read_attr_i64(f.get(), "steps", "/"))
      throw h5::Failure("/ attribute steps", "disagrees with the /steps table");
    out.resize(n);
    for (hsize_t k = 0; k < n; ++k)
      if (!unpack(rows.data() + k * layout().row, out[k])) throw h5::Failure("/steps", "malformed row " + std::to_string(k));
  } catch (const h5::Failure& e) {
    throw FileError(ErrorKind::Damaged, display, e.object, e.what());
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> index_links(const std::filesystem::path& p, const std::string& display) {
  h5::init();
  const auto chk = seal::check(p, "index", true);
  if (!chk.ok) throw FileError(chk.error, display, chk.field, chk.message);
  std::vector<std::pair<std::string, std::string>> out;
  try {
    h5::Handle f = h5::open_image(chk.bytes, display);
    h5::Handle g = h5::open_group(f.get(), "states");
    LinkWalk w{&out};
    if (H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, visit_link, &w) < 0 || w.failed)
      h5::fail("/states", "cannot list links");
  } catch (const h5::Failure& e) {
    throw FileError(ErrorKind::Damaged, display, e.object, e.what());
  }
  return out;
}

}  // namespace jamlab::ledger::detail
