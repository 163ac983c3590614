#include "ledger/state_hash.hpp"

#include <xxhash.h>

#include <bit>
#include <cstdio>
#include <cstring>
#include <type_traits>

namespace jamlab::ledger {

static_assert(std::endian::native == std::endian::little,
              "canonical bytes are written little-endian; port the writer before using a big-endian host");

std::string Hash128::hex() const {
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(high),
                static_cast<unsigned long long>(low));
  return buf;
}

namespace {
class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    out.insert(out.end(), p, p + sizeof(T));
  }
  void put_vec3(const core::Vec3& v) { put(v.x); put(v.y); put(v.z); }
  void put(const core::Vec3& v) { put_vec3(v); }
  void put(const core::Quat& q) { put(q.w); put(q.x); put(q.y); put(q.z); }
  std::vector<std::uint8_t> out;
};

/// Visit every canonical field of a checkpoint in order: f(name, per-grain?, writer-of-element-k).
template <class F>
void for_each_field(const core::Checkpoint& cp, F&& f) {
  const auto& g = cp.grains;
  core::for_each_grain_array(g, [&](const core::GrainField& field, const auto& v) {
    // Only states with shape arrays hash them, so sphere states keep their hashes.
    if (!g.carries(field.presence)) return;
    f(field.name, g.size(), [&v](ByteWriter& w, std::size_t k) { w.put(v[k]); });
  });
  core::for_each_restart_list(cp, [&](const core::RestartList& list, const auto& v, auto vector) {
    // Warm starts exist only with non-spherical grains; sphere states hash as before.
    if (!cp.carries(list.presence)) return;
    f(list.name, v.size(), [&v, vector](ByteWriter& w, std::size_t k) {
      const auto& e = v[k];
      if constexpr (core::kPairEntry<std::decay_t<decltype(e)>>) {
        w.put(e.id_a);
        w.put(e.id_b);
      } else {
        w.put(e.id);
        w.put(e.wall);
      }
      w.put(e.*vector);
    });
  });
  f("step", 1, [&](ByteWriter& w, std::size_t) { w.put(cp.step); });
  f("time", 1, [&](ByteWriter& w, std::size_t) { w.put(cp.time); });
  f("dt", 1, [&](ByteWriter& w, std::size_t) { w.put(cp.dt); });
  // Only a grown adaptive step has a base apart from dt; other states keep their hashes.
  if (cp.base_dt > 0.0) f("base_dt", 1, [&](ByteWriter& w, std::size_t) { w.put(cp.base_dt); });
  f("next_id", 1, [&](ByteWriter& w, std::size_t) { w.put(cp.next_id); });
  // Only runs with the active set carry it; other states keep their hashes.
  if (!cp.activity.empty()) {
    f("activity", cp.activity.size(), [&](ByteWriter& w, std::size_t k) { w.put(cp.activity[k]); });
    f("rest_anchor", cp.rest_anchor.size(), [&](ByteWriter& w, std::size_t k) { w.put(cp.rest_anchor[k]); });
    // Only runs that bound the turn of non-spheres carry it.
    if (!cp.rest_orientation.empty())
      f("rest_orientation", cp.rest_orientation.size(),
        [&](ByteWriter& w, std::size_t k) { w.put(cp.rest_orientation[k]); });
  }
}
}  // namespace

std::vector<std::uint8_t> canonical_bytes(const core::Checkpoint& cp) {
  ByteWriter w;
  for_each_field(cp, [&](const char*, std::size_t n, auto&& put) {
    w.put(static_cast<std::uint64_t>(n));  // lengths are part of the identity
    for (std::size_t k = 0; k < n; ++k) put(w, k);
  });
  return std::move(w.out);
}

Hash128 state_hash(const core::Checkpoint& cp) {
  const auto bytes = canonical_bytes(cp);
  const XXH128_hash_t h = XXH3_128bits(bytes.data(), bytes.size());
  return {h.high64, h.low64};
}

std::string first_difference(const core::Checkpoint& a, const core::Checkpoint& b) {
  std::vector<std::pair<std::string, std::vector<std::vector<std::uint8_t>>>> fa, fb;
  auto collect = [](const core::Checkpoint& cp, auto& out) {
    for_each_field(cp, [&](const char* name, std::size_t n, auto&& put) {
      std::vector<std::vector<std::uint8_t>> elems(n);
      for (std::size_t k = 0; k < n; ++k) {
        ByteWriter w;
        put(w, k);
        elems[k] = std::move(w.out);
      }
      out.emplace_back(name, std::move(elems));
    });
  };
  collect(a, fa);
  collect(b, fb);
  for (std::size_t f = 0; f < fa.size() && f < fb.size(); ++f) {
    if (fa[f].first != fb[f].first) return fa[f].first + " (present in one state only)";
    const auto& ea = fa[f].second;
    const auto& eb = fb[f].second;
    const std::size_t n = std::min(ea.size(), eb.size());
    for (std::size_t k = 0; k < n; ++k) {
      if (ea[k] != eb[k]) {
        std::string who;
        const std::string& name = fa[f].first;
        bool entries = false;
        core::for_each_restart_list(a, [&](const core::RestartList& list, const auto&, auto) {
          entries = entries || name == list.name;
        });
        const bool scalar = name == "step" || name == "time" || name == "dt" || name == "base_dt" || name == "next_id";
        if (entries) who = " entry " + std::to_string(k);
        else if (!scalar && k < a.grains.id.size()) who = " of grain " + std::to_string(a.grains.id[k]);
        return fa[f].first + who;
      }
    }
    if (ea.size() != eb.size())
      return fa[f].first + " (length " + std::to_string(ea.size()) + " vs " + std::to_string(eb.size()) + ")";
  }
  if (fa.size() != fb.size()) {
    const auto& longer = fa.size() > fb.size() ? fa : fb;
    return longer[std::min(fa.size(), fb.size())].first + " (present in one state only)";
  }
  return {};
}

}  // namespace jamlab::ledger
