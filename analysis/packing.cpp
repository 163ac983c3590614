#include "analysis/packing.hpp"

#include <algorithm>

namespace jamlab::analysis {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double CylinderRegion::volume() const { return kPi * radius * radius * (z_hi - z_lo); }

PackingFraction centre_count_fraction(const core::GrainState& s, const CylinderRegion& r) {
  PackingFraction out;
  double vol = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto& p = s.position[k];
    const double dx = p.x - r.cx, dy = p.y - r.cy;
    if (dx * dx + dy * dy >= r.radius * r.radius || p.z < r.z_lo || p.z >= r.z_hi) continue;
    const double R = s.radius[k];
    vol += 4.0 / 3.0 * kPi * R * R * R;
    ++out.grains;
  }
  const double v = r.volume();
  out.phi = v > 0 ? vol / v : 0.0;
  return out;
}

double packing_top(const core::GrainState& s) {
  double top = 0;
  for (std::size_t k = 0; k < s.size(); ++k) top = std::max(top, s.position[k].z + s.radius[k]);
  return top;
}

}  // namespace jamlab::analysis
