#include "ledger/record.hpp"

#include <cstring>
#include <type_traits>

#include "ledger/record_fields.hpp"

namespace jamlab::ledger {

Certificate Certificate::from(const core::StabilityCertificate& c, bool hit_limit) {
  Certificate out;
  out.kinetic_ratio = c.kinetic_ratio;
  out.unbalanced_force = c.unbalanced_force;
  out.unbalanced_torque = c.unbalanced_torque;
  out.sliding_fraction = c.sliding_fraction;
  out.max_force_ratio = c.max_force_ratio;
  out.free_grains = c.free_grains;
  out.free_kinetic_ratio = c.free_kinetic_ratio;
  out.free_force_ratio = c.free_force_ratio;
  out.contacts = c.contacts;
  out.passed = c.passed;
  out.hit_step_limit = hit_limit;
  return out;
}

std::string Problem::str() const {
  std::string s = step >= 0 ? "step " + std::to_string(step) : std::string("ledger");
  if (!file.empty()) s += " (" + file + ")";
  if (!field.empty()) s += ", field " + field;
  return s + ": " + message;
}

std::string first_record_difference(const StepRecord& a, const StepRecord& b, bool include_strings) {
  std::string first;
  detail::visit_record_fields(
      [&](const char* name, const auto& x, const auto& y) {
        using T = std::decay_t<decltype(x)>;
        bool same;
        if constexpr (std::is_same_v<T, std::string>) same = !include_strings || x == y;
        else if constexpr (std::is_same_v<T, Hash128> || std::is_same_v<T, bool>) same = x == y;
        else same = std::memcmp(&x, &y, sizeof(T)) == 0;  // bitwise: NaN == NaN when the bits agree
        if (!same && first.empty()) first = name;
      },
      a, b);
  if (first.empty() && include_strings && a.parameters != b.parameters) first = "parameters";
  return first;
}

}  // namespace jamlab::ledger
