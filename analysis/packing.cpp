#include "analysis/packing.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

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

double free_surface(const core::GrainState& s, double area) {
  if (s.size() == 0) return 0.0;
  std::vector<double> tops(s.size());
  double rmean = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    tops[k] = s.position[k].z + s.radius[k];
    rmean += s.radius[k];
  }
  rmean /= static_cast<double>(s.size());
  const auto layer = static_cast<std::size_t>(std::max(1.0, 0.5 * area / (kPi * rmean * rmean)));
  const std::size_t take = std::min(layer, tops.size());
  std::partial_sort(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(take), tops.end(), std::greater<>());
  double sum = 0;
  for (std::size_t k = 0; k < take; ++k) sum += tops[k];
  return sum / static_cast<double>(take);
}

CylinderRegion bulk_cylinder(const core::GrainState& s, double rc, double margin) {
  CylinderRegion r;
  r.radius = std::max(0.0, rc - margin);
  r.z_lo = margin;
  r.z_hi = std::max(margin, free_surface(s, kPi * rc * rc) - margin);
  return r;
}

std::vector<core::Vec3> displacements(const core::GrainState& a, const core::GrainState& b, double lx, double ly) {
  // Both id arrays are ascending: merge.
  std::vector<core::Vec3> out(b.size());
  std::size_t i = 0;
  for (std::size_t j = 0; j < b.size(); ++j) {
    while (i < a.size() && a.id[i] < b.id[j]) ++i;
    if (i == a.size() || a.id[i] != b.id[j])
      throw std::invalid_argument("displacements: grain " + std::to_string(b.id[j]) + " is not in the earlier state");
    core::Vec3 d = b.position[j] - a.position[i];
    d.x += lx * static_cast<double>(b.image_x[j] - a.image_x[i]);
    d.y += ly * static_cast<double>(b.image_y[j] - a.image_y[i]);
    out[j] = d;
  }
  return out;
}

double mean_displacement_over_radius(const std::vector<core::Vec3>& d, const core::GrainState& now) {
  double sum = 0, rsum = 0;
  for (std::size_t j = 0; j < d.size(); ++j) {
    sum += core::norm(d[j]);
    rsum += now.radius[j];
  }
  const double n = static_cast<double>(d.size());
  return d.empty() ? 0.0 : (sum / n) / (rsum / n);
}

double packing_top(const core::GrainState& s) {
  double top = 0;
  for (std::size_t k = 0; k < s.size(); ++k) top = std::max(top, s.position[k].z + s.radius[k]);
  return top;
}

}  // namespace jamlab::analysis
