#include "ledger/step_file.hpp"

#include <cstring>
#include <string_view>
#include <type_traits>

#include "ledger/file_seal.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/record_fields.hpp"
#include "ledger/step_hash.hpp"

namespace jamlab::ledger::detail {

// The arrays are written straight from core's vectors: these layouts are what
// the file format says (3 or 4 packed doubles, scalar-first quaternions).
static_assert(sizeof(core::Vec3) == 3 * sizeof(double) && std::is_trivially_copyable_v<core::Vec3>);
static_assert(sizeof(core::Quat) == 4 * sizeof(double) && offsetof(core::Quat, w) == 0);
static_assert(sizeof(core::GrainId) == 8);

namespace {
using h5::Type;
const char* kGrains = "/particles/grains";

/// Where the format keeps a per-grain array of the schema (core::for_each_grain_array):
/// by default the H5MD element /particles/grains/NAME with the field's unit. The
/// exceptions are names and places that format 1 fixed.
struct Place {
  const char* element = nullptr;  ///< element name; nullptr: the dataset /restart/NAME (no unit attribute)
  int image_column = -1;          ///< image_x, image_y: column 0, 1 of the element `image` (x, y, 0)
  bool fill_minus_one = false;    ///< H5MD `id`: -1 declared as fill value
};

Place place_of(const core::GrainField& f) {
  const std::string_view n = f.name;
  if (n == "force" || n == "torque") return {};
  if (n == "inertia") return {"moment_of_inertia"};
  if (n == "image_x") return {"image", 0};
  if (n == "image_y") return {"image", 1};
  if (n == "id") return {"id", -1, true};
  return {f.name};
}

/// The element carrying the shared step and time datasets (H5MD): written first.
constexpr std::string_view kAnchor = "position";

template <class T>
inline constexpr bool kUnsupported = false;

/// File type of an array's numbers (ids are H5MD's signed integers; their bits are the uint64's).
template <class T>
constexpr Type file_type() {
  if constexpr (std::is_same_v<T, double> || std::is_same_v<T, core::Vec3> || std::is_same_v<T, core::Quat>)
    return Type::F64;
  else if constexpr (std::is_same_v<T, std::int32_t>) return Type::I32;
  else if constexpr (std::is_same_v<T, core::GrainId>) return Type::I64;
  else static_assert(kUnsupported<T>, "a per-grain array of this element type needs a file type here");
}

/// Dimensions of a /restart array of n elements of T.
template <class T>
std::vector<hsize_t> restart_dims(hsize_t n) {
  constexpr int w = core::element_width<T>();
  if constexpr (w > 1) return {n, static_cast<hsize_t>(w)};
  else return {n};
}

/// An H5MD time-dependent element with one frame: group NAME with value[1][N](...), step, time.
void write_element(hid_t grains, const std::string& name, Type type, const void* data, hsize_t n, hsize_t width,
                   const char* unit, bool first, bool fill = false) {
  h5::Handle g = h5::create_group(grains, name);
  std::vector<hsize_t> dims = {1, n};
  if (width > 1) dims.push_back(width);
  h5::DatasetOptions opt;
  opt.fill_minus_one = fill;
  h5::write_array(g.get(), "value", type, data, dims, opt);
  if (unit) {
    h5::Handle d = h5::check(H5Dopen2(g.get(), "value", H5P_DEFAULT), h5::Handle::Kind::Dataset, name, "open value");
    h5::write_attr(d.get(), "unit", std::string(unit));
  }
  if (!first) {
    // H5MD: elements sampled together share step and time by hard links.
    h5::hard_link(g.get(), std::string(kGrains) + "/position/step", "step");
    h5::hard_link(g.get(), std::string(kGrains) + "/position/time", "time");
  }
}

void write_record(hid_t file, const StepRecord& rec) {
  h5::Handle g = h5::create_group(file, "record");
  visit_record_fields(
      [&](const char* name, const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, bool>) h5::write_attr_bool(g.get(), name, v);
        else if constexpr (std::is_same_v<T, Hash128>) h5::write_attr(g.get(), name, v.hex());
        else h5::write_attr(g.get(), name, v);
      },
      rec);
  h5::write_text(g.get(), "parameters", rec.parameters);
}

/// Record fields added after format 1 was first written: a step file without
/// one is older, not damaged, and the field reads as not computed.
bool added_later(const char* name) {
  return std::strcmp(name, "free_force_ratio") == 0 || std::strncmp(name, "window_", 7) == 0 ||
         std::strcmp(name, "displacement_avg_constrained") == 0;
}

StepRecord read_record(hid_t file) {
  StepRecord rec;
  const std::string o = "/record";
  h5::Handle g = h5::open_group(file, "record");
  visit_record_fields(
      [&](const char* name, auto& v) {
        using T = std::decay_t<decltype(v)>;
        if (added_later(name) && !h5::attr_exists(g.get(), name)) return;  // keeps the default
        if constexpr (std::is_same_v<T, bool>) v = h5::read_attr_bool(g.get(), name, o);
        else if constexpr (std::is_same_v<T, Hash128>) {
          if (!parse_hash(h5::read_attr_str(g.get(), name, o), v))
            throw h5::Failure(o + "/" + name, "malformed hash");
        } else if constexpr (std::is_same_v<T, std::string>) v = h5::read_attr_str(g.get(), name, o);
        else if constexpr (std::is_same_v<T, double>) v = h5::read_attr_f64(g.get(), name, o);
        else if constexpr (std::is_same_v<T, std::int64_t>) v = h5::read_attr_i64(g.get(), name, o);
        else v = h5::read_attr_u64(g.get(), name, o);
      },
      rec);
  rec.parameters = h5::read_text(g.get(), "parameters", o + "/parameters");
  return rec;
}

StepIdentity read_identity(hid_t file) {
  const std::int32_t fmt = h5::read_attr_i32(file, "jamlab_format", "/");
  if (fmt != seal::kFormatVersion)
    throw h5::Failure("/ attribute jamlab_format", "format " + std::to_string(fmt) + " disagrees with the seal");
  if (h5::read_attr_str(file, "jamlab_kind", "/") != "step")
    throw h5::Failure("/ attribute jamlab_kind", "not a step file");
  StepIdentity id;
  id.ledger_id = h5::read_attr_str(file, "ledger_id", "/");
  id.step = h5::read_attr_i64(file, "step", "/");
  id.has_contact_number = h5::exists(file, "/particles/grains/contact_number");
  id.has_displacement = h5::exists(file, "/particles/grains/displacement");
  return id;
}

/// Translate an HDF5 failure into a FileError for `display`.
[[noreturn]] void rethrow(const h5::Failure& e, const std::string& display) {
  throw FileError(ErrorKind::Damaged, display, e.object.empty() ? "/" : e.object, e.what());
}
}  // namespace

void write_step_file(const std::filesystem::path& p, const core::Checkpoint& cp, const StepRecord& rec,
                     const GrainObservables& obs, const StepMeta& meta) {
  h5::init();
  const auto& g = cp.grains;
  const hsize_t n = g.size();
  try {
    h5::Handle f = h5::create_file(p, seal::kStepUserblock);
    h5::write_attr(f.get(), "jamlab_format", static_cast<std::int32_t>(seal::kFormatVersion));
    h5::write_attr(f.get(), "jamlab_kind", std::string("step"));
    h5::write_attr(f.get(), "ledger_id", meta.ledger_id);
    h5::write_attr(f.get(), "step", rec.step);

    // --- /h5md: what generic H5MD readers check first.
    {
      h5::Handle m = h5::create_group(f.get(), "h5md");
      h5::write_attr(m.get(), "version", std::vector<std::int32_t>{1, 1});
      h5::Handle a = h5::create_group(m.get(), "author");
      h5::write_attr(a.get(), "name", meta.author.empty() ? std::string("unknown") : meta.author);
      h5::Handle c = h5::create_group(m.get(), "creator");
      h5::write_attr(c.get(), "name", std::string("jamlab"));
      h5::write_attr(c.get(), "version", meta.creator_version);
      h5::Handle mods = h5::create_group(m.get(), "modules");
      h5::Handle u = h5::create_group(mods.get(), "units");
      h5::write_attr(u.get(), "version", std::vector<std::int32_t>{1, 0});
      h5::write_attr(u.get(), "system", std::string("SI"));
      h5::Handle d = h5::create_group(mods.get(), "dem");
      h5::write_attr(d.get(), "version", std::vector<std::int32_t>{1, 0});
    }

    // --- /particles/grains: the H5MD particle group (one frame).
    {
      h5::Handle parts = h5::create_group(f.get(), "particles");
      h5::Handle gr = h5::create_group(parts.get(), "grains");
      {
        h5::Handle box = h5::create_group(gr.get(), "box");
        h5::write_attr(box.get(), "dimension", static_cast<std::int32_t>(3));
        std::vector<std::string> b;
        bool any = false;
        for (bool per : meta.box.periodic) {
          b.push_back(per ? "periodic" : "none");
          any = any || per;
        }
        h5::write_attr(box.get(), "boundary", b);
        if (any) {
          h5::write_array(box.get(), "edges", Type::F64, meta.box.edges.data(), {3}, {false, false});
          h5::write_attr(box.get(), "jamlab_lower",
                         std::vector<double>(meta.box.lower.begin(), meta.box.lower.end()));
        }
      }
      // The anchor element first, then the rest in schema order; image_x and image_y share `image`.
      std::vector<std::int32_t> image(3 * n, 0);
      bool any_image = false;
      auto write_grain_array = [&](const core::GrainField& field, const auto& v) {
        using T = typename std::decay_t<decltype(v)>::value_type;
        const Place pl = place_of(field);
        const bool anchor = field.name == kAnchor;
        if (pl.element == nullptr || !g.carries(field.presence)) return;
        if (pl.image_column >= 0) {
          if constexpr (std::is_same_v<T, std::int32_t>)
            for (hsize_t i = 0; i < n; ++i) image[3 * i + static_cast<hsize_t>(pl.image_column)] = v[i];
          any_image = true;
          return;
        }
        write_element(gr.get(), pl.element, file_type<T>(), v.data(), n, core::element_width<T>(), field.unit, anchor,
                      pl.fill_minus_one);
        if (anchor) {
          h5::Handle pos = h5::open_group(gr.get(), pl.element);
          h5::write_array(pos.get(), "step", Type::I64, &cp.step, {1}, {false, false});
          h5::write_array(pos.get(), "time", Type::F64, &cp.time, {1}, {false, false});
          h5::Handle t = h5::check(H5Dopen2(pos.get(), "time", H5P_DEFAULT), h5::Handle::Kind::Dataset, "time", "open");
          h5::write_attr(t.get(), "unit", std::string("s"));
        }
      };
      core::for_each_grain_array(g, [&](const core::GrainField& field, const auto& v) {
        if (field.name == kAnchor) write_grain_array(field, v);
      });
      core::for_each_grain_array(g, [&](const core::GrainField& field, const auto& v) {
        if (field.name != kAnchor) write_grain_array(field, v);
      });
      if (any_image) write_element(gr.get(), "image", Type::I32, image.data(), n, 3, nullptr, false);
      if (!obs.contact_number.empty())
        write_element(gr.get(), "contact_number", Type::I32, obs.contact_number.data(), n, 1, nullptr, false);
      if (!obs.displacement.empty())
        write_element(gr.get(), "displacement", Type::F64, obs.displacement.data(), n, 3, "m", false);
    }

    // --- /narrow_phase: contact-solver outcomes of this step (non-spherical grains only).
    if (obs.narrow_phase.present) {
      const NarrowPhaseSummary& np = obs.narrow_phase;
      h5::Handle g = h5::create_group(f.get(), "narrow_phase");
      h5::write_attr(g.get(), "calls", np.calls);
      h5::write_attr(g.get(), "warm_rejected", np.warm_rejected);
      h5::write_attr(g.get(), "fallbacks", np.fallbacks);
      h5::write_attr(g.get(), "failures", np.failures);
      const hsize_t m = np.failed_contacts.size();
      std::vector<std::uint64_t> rows(4 * m);
      for (hsize_t i = 0; i < m; ++i) {
        const auto& c = np.failed_contacts[i];
        rows[4 * i] = c.a;
        rows[4 * i + 1] = c.b;
        rows[4 * i + 2] = c.wall;
        rows[4 * i + 3] = c.with_wall ? 1 : 0;
      }
      h5::write_array(g.get(), "failed_contacts", Type::U64, rows.data(), {m, 4});
    }

    // --- /restart: everything else the integrator needs to continue exactly.
    {
      h5::Handle r = h5::create_group(f.get(), "restart");
      h5::write_attr(r.get(), "integrator_step", cp.step);
      h5::write_attr(r.get(), "time", cp.time);
      h5::write_attr(r.get(), "dt", cp.dt);
      // Only an adaptive step grown above its base writes one (docs/ledger-format.md).
      if (cp.base_dt > 0.0) h5::write_attr(r.get(), "base_dt", cp.base_dt);
      h5::write_attr(r.get(), "next_id", static_cast<std::uint64_t>(cp.next_id));
      h5::write_attr(r.get(), "rng_seed", rec.rng.seed);
      h5::write_attr(r.get(), "rng_purpose", rec.rng.purpose);
      h5::write_attr(r.get(), "grains", static_cast<std::int64_t>(n));
      core::for_each_grain_array(g, [&](const core::GrainField& field, const auto& v) {
        using T = typename std::decay_t<decltype(v)>::value_type;
        if (place_of(field).element == nullptr && g.carries(field.presence))
          h5::write_array(r.get(), field.name, file_type<T>(), v.data(), restart_dims<T>(n));
      });
      // The active set's per-grain state, only in runs with one (docs/ledger-format.md).
      if (!cp.activity.empty()) {
        h5::write_array(r.get(), "activity", Type::I32, cp.activity.data(), {n});
        h5::write_array(r.get(), "rest_anchor", Type::F64, cp.rest_anchor.data(), {n, 3});
        if (!cp.rest_orientation.empty())
          h5::write_array(r.get(), "rest_orientation", file_type<core::Quat>(), cp.rest_orientation.data(),
                          restart_dims<core::Quat>(n));
      }
      // The contact lists: a group each, with the key columns (ids (M, 2), or
      // id (W) and wall (W)) and the vector column (M, 3).
      core::for_each_restart_list(cp, [&](const core::RestartList& list, const auto& v, auto vector) {
        using E = typename std::decay_t<decltype(v)>::value_type;
        if (!cp.carries(list.presence)) return;
        const hsize_t m = v.size();
        std::vector<core::Vec3> vec(m);
        for (hsize_t i = 0; i < m; ++i) vec[i] = v[i].*vector;
        h5::Handle lg = h5::create_group(r.get(), list.name);
        if constexpr (core::kPairEntry<E>) {
          std::vector<std::uint64_t> ids(2 * m);
          for (hsize_t i = 0; i < m; ++i) {
            ids[2 * i] = v[i].id_a;
            ids[2 * i + 1] = v[i].id_b;
          }
          h5::write_array(lg.get(), "ids", Type::U64, ids.data(), {m, 2});
        } else {
          std::vector<std::uint64_t> id(m);
          std::vector<std::uint32_t> wall(m);
          for (hsize_t i = 0; i < m; ++i) {
            id[i] = v[i].id;
            wall[i] = v[i].wall;
          }
          h5::write_array(lg.get(), "id", Type::U64, id.data(), {m});
          h5::write_array(lg.get(), "wall", Type::U32, wall.data(), {m});
        }
        h5::write_array(lg.get(), list.vector, Type::F64, vec.data(), {m, 3});
      });
    }

    write_record(f.get(), rec);
    f.close_checked("/");
  } catch (const h5::Failure& e) {
    throw Error(ErrorKind::Io, "cannot write " + p.string() + " (" + e.object + "): " + e.what());
  }

  // Map every dataset and object header to its bytes, for the seal.
  std::vector<seal::Range> ranges;
  try {
    h5::Handle f = h5::open_file(p);
    for (auto& r : h5::object_ranges(f.get(), seal::kStepUserblock)) ranges.push_back({r.name, r.offset, r.length, 0});
    f.close_checked("/");
  } catch (const h5::Failure& e) {
    throw Error(ErrorKind::Io, "cannot re-read " + p.string() + " to seal it (" + e.object + "): " + e.what());
  }
  seal::write(p, "step", seal::kStepUserblock, std::move(ranges));
}

StepRecord read_step_record(const std::filesystem::path& p, const std::string& display, StepIdentity& id) {
  h5::init();
  // Full seal check even for the record alone: HDF5 only ever parses bytes
  // that match their seal, so a damaged file cannot reach (and crash, or
  // leak inside) the HDF5 library. Costs one read + XXH3 of the file.
  const auto chk = seal::check(p, "step", true);
  if (!chk.ok) throw FileError(chk.error, display, chk.field, chk.message);
  try {
    h5::Handle f = h5::open_image(chk.bytes, display);
    id = read_identity(f.get());
    return read_record(f.get());
  } catch (const h5::Failure& e) {
    rethrow(e, display);
  }
}

StepData read_step_file(const std::filesystem::path& p, const std::string& display) {
  h5::init();
  auto chk = seal::check(p, "step", true);
  if (!chk.ok) throw FileError(chk.error, display, chk.field, chk.message);
  StepData out;
  try {
    h5::Handle f = h5::open_image(chk.bytes, display);
    chk.bytes.clear();
    chk.bytes.shrink_to_fit();
    out.identity = read_identity(f.get());
    out.record = read_record(f.get());
    auto& cp = out.state;
    auto& g = cp.grains;
    h5::Handle r = h5::open_group(f.get(), "restart");
    const std::string ro = "/restart";
    cp.step = h5::read_attr_i64(r.get(), "integrator_step", ro);
    cp.time = h5::read_attr_f64(r.get(), "time", ro);
    cp.dt = h5::read_attr_f64(r.get(), "dt", ro);
    cp.base_dt = h5::has_attr(r.get(), "base_dt") ? h5::read_attr_f64(r.get(), "base_dt", ro) : 0.0;
    cp.next_id = h5::read_attr_u64(r.get(), "next_id", ro);
    const std::int64_t ng = h5::read_attr_i64(r.get(), "grains", ro);
    if (ng < 0 || ng > (std::int64_t{1} << 40)) throw h5::Failure(ro + " attribute grains", "implausible grain count");
    if (out.record.rng.seed != h5::read_attr_u64(r.get(), "rng_seed", ro) ||
        out.record.rng.purpose != h5::read_attr_u64(r.get(), "rng_purpose", ro))
      throw h5::Failure(ro + " attribute rng_seed", "RNG key disagrees with /record");
    const hsize_t n = static_cast<hsize_t>(ng);
    h5::Handle gr = h5::open_group(f.get(), "particles/grains");
    auto el = [&](const char* name, Type t, void* data, hsize_t width) {
      std::vector<hsize_t> dims = {1, n};
      if (width > 1) dims.push_back(width);
      h5::read_array(gr.get(), std::string(name) + "/value", t, data, dims, std::string(kGrains) + "/" + name + "/value");
    };
    // A state has the shape arrays when its file has their elements.
    bool shapes = false;
    core::for_each_grain_array(g, [&](const core::GrainField& field, const auto&) {
      const Place pl = place_of(field);
      if (field.presence == core::Presence::WithShapes && pl.element && h5::exists(gr.get(), pl.element)) shapes = true;
    });
    std::vector<std::int32_t> image;
    core::for_each_grain_array(g, [&](const core::GrainField& field, auto& v) {
      using T = typename std::decay_t<decltype(v)>::value_type;
      if (field.presence != core::Presence::Always && !shapes) return;
      v.resize(n);
      const Place pl = place_of(field);
      if (pl.element == nullptr) return;  // a /restart array, read below
      if (pl.image_column >= 0) {
        if (image.empty()) {
          image.resize(3 * n);
          el(pl.element, Type::I32, image.data(), 3);
        }
        if constexpr (std::is_same_v<T, std::int32_t>)
          for (hsize_t i = 0; i < n; ++i) v[i] = image[3 * i + static_cast<hsize_t>(pl.image_column)];
        return;
      }
      el(pl.element, file_type<T>(), v.data(), core::element_width<T>());
    });
    if (h5::exists(gr.get(), "contact_number")) {
      out.observables.contact_number.resize(n);
      el("contact_number", Type::I32, out.observables.contact_number.data(), 1);
    }
    if (h5::exists(gr.get(), "displacement")) {
      out.observables.displacement.resize(n);
      el("displacement", Type::F64, out.observables.displacement.data(), 3);
    }
    if (h5::exists(f.get(), "narrow_phase")) {
      const std::string no = "/narrow_phase";
      h5::Handle g = h5::open_group(f.get(), "narrow_phase");
      NarrowPhaseSummary& np = out.observables.narrow_phase;
      np.present = true;
      np.calls = h5::read_attr_i64(g.get(), "calls", no);
      np.warm_rejected = h5::read_attr_i64(g.get(), "warm_rejected", no);
      np.fallbacks = h5::read_attr_i64(g.get(), "fallbacks", no);
      np.failures = h5::read_attr_i64(g.get(), "failures", no);
      const auto d = h5::dataset_dims(g.get(), "failed_contacts", no + "/failed_contacts");
      if (d.size() != 2 || d[1] != 4) throw h5::Failure(no + "/failed_contacts", "shape must be (K, 4)");
      std::vector<std::uint64_t> rows(4 * d[0]);
      h5::read_array(g.get(), "failed_contacts", Type::U64, rows.data(), {d[0], 4}, no + "/failed_contacts");
      for (hsize_t i = 0; i < d[0]; ++i)
        np.failed_contacts.push_back({rows[4 * i], rows[4 * i + 1], static_cast<std::uint32_t>(rows[4 * i + 2]),
                                      rows[4 * i + 3] != 0});
    }
    core::for_each_grain_array(g, [&](const core::GrainField& field, auto& v) {
      using T = typename std::decay_t<decltype(v)>::value_type;
      if (place_of(field).element == nullptr && g.carries(field.presence))
        h5::read_array(r.get(), field.name, file_type<T>(), v.data(), restart_dims<T>(n), ro + "/" + field.name);
    });
    if (h5::exists(r.get(), "activity")) {
      cp.activity.resize(n);
      h5::read_array(r.get(), "activity", Type::I32, cp.activity.data(), {n}, ro + "/activity");
      for (const std::int32_t a : cp.activity)
        if (a < core::kFrozen) throw h5::Failure(ro + "/activity", "entries must be >= -1");
      cp.rest_anchor.resize(n);
      h5::read_array(r.get(), "rest_anchor", Type::F64, cp.rest_anchor.data(), {n, 3}, ro + "/rest_anchor");
      if (h5::exists(r.get(), "rest_orientation")) {
        cp.rest_orientation.resize(n);
        h5::read_array(r.get(), "rest_orientation", file_type<core::Quat>(), cp.rest_orientation.data(),
                       restart_dims<core::Quat>(n), ro + "/rest_orientation");
      }
    }

    core::for_each_restart_list(cp, [&](const core::RestartList& list, auto& v, auto vector) {
      using E = typename std::decay_t<decltype(v)>::value_type;
      if (list.presence != core::ListPresence::Always && !h5::exists(r.get(), list.name)) return;
      const std::string lo = ro + "/" + list.name;
      const std::string key = std::string(list.name) + (core::kPairEntry<E> ? "/ids" : "/id");
      const auto dims = h5::dataset_dims(r.get(), key, ro + "/" + key);
      if (core::kPairEntry<E> ? (dims.size() != 2 || dims[1] != 2) : dims.size() != 1)
        throw h5::Failure(ro + "/" + key, core::kPairEntry<E> ? "shape must be (M, 2)" : "shape must be (W,)");
      const hsize_t m = dims[0];
      v.resize(m);
      std::vector<core::Vec3> vec(m);
      if constexpr (core::kPairEntry<E>) {
        std::vector<std::uint64_t> ids(2 * m);
        h5::read_array(r.get(), key, Type::U64, ids.data(), {m, 2}, ro + "/" + key);
        for (hsize_t i = 0; i < m; ++i) {
          v[i].id_a = ids[2 * i];
          v[i].id_b = ids[2 * i + 1];
        }
      } else {
        std::vector<std::uint64_t> id(m);
        std::vector<std::uint32_t> wall(m);
        h5::read_array(r.get(), key, Type::U64, id.data(), {m}, ro + "/" + key);
        h5::read_array(r.get(), std::string(list.name) + "/wall", Type::U32, wall.data(), {m}, lo + "/wall");
        for (hsize_t i = 0; i < m; ++i) {
          v[i].id = id[i];
          v[i].wall = wall[i];
        }
      }
      const std::string vname = std::string(list.name) + "/" + list.vector;
      h5::read_array(r.get(), vname, Type::F64, vec.data(), {m, 3}, ro + "/" + vname);
      for (hsize_t i = 0; i < m; ++i) v[i].*vector = vec[i];
    });
  } catch (const h5::Failure& e) {
    rethrow(e, display);
  }
  return out;
}

}  // namespace jamlab::ledger::detail
