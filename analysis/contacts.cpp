#include "analysis/contacts.hpp"

namespace jamlab::analysis {

ContactNumbers contact_numbers(const core::Engine& e, int rattler_below) {
  ContactNumbers out;
  const std::size_t n = e.grains().size();
  out.z.assign(n, 0);
  out.z_walls.assign(n, 0);
  for (const auto& c : e.contacts()) {
    if (!(c.overlap > 0.0)) continue;
    ++out.z[c.i];
    if (c.j >= 0) {
      ++out.z[static_cast<std::size_t>(c.j)];
    } else {
      ++out.z_walls[c.i];
    }
  }
  double sum = 0;
  std::int64_t counted = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (out.z[k] < rattler_below) {
      ++out.rattlers;
      continue;
    }
    sum += out.z[k];
    ++counted;
  }
  out.mean_z = counted ? sum / static_cast<double>(counted) : 0.0;
  return out;
}

}  // namespace jamlab::analysis
