/// \file insertion_test.cpp
/// The insertion lattice of the preparation (experiments/protocols/sedimentation.cpp):
/// no two inserted bounding spheres overlap, every centre is inside the
/// container, and the staggered lattice fills the column at the density its
/// geometry predicts — about √2 times the simple cubic one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "experiments/protocols/sedimentation.hpp"

namespace {

using jamlab::experiments::SedimentationSpec;
using jamlab::experiments::insertion_lattice;

/// Smallest centre distance over all pairs (brute force; the periodic box
/// uses minimum images in x and y).
double min_pair_distance(const std::vector<jamlab::core::GrainSpec>& g, const SedimentationSpec& s) {
  double best = 1e300;
  for (std::size_t i = 0; i < g.size(); ++i)
    for (std::size_t k = i + 1; k < g.size(); ++k) {
      double dx = g[i].position.x - g[k].position.x, dy = g[i].position.y - g[k].position.y;
      const double dz = g[i].position.z - g[k].position.z;
      if (s.periodic_box) {
        dx -= s.box_x * std::round(dx / s.box_x);
        dy -= s.box_y * std::round(dy / s.box_y);
      }
      best = std::min(best, std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  return best;
}

double top(const std::vector<jamlab::core::GrainSpec>& g) {
  double z = 0;
  for (const auto& x : g) z = std::max(z, x.position.z);
  return z;
}

SedimentationSpec spheres_in_cylinder(bool staggered) {
  SedimentationSpec s;
  s.grains = 600;
  s.radius = 0.005;
  s.container_radius = 0.04;
  s.lattice_gap = 0.1;
  s.jitter = 1.0;  // the largest jitter: the separation guarantee's worst case
  s.seed = 7;
  s.staggered = staggered;
  return s;
}

TEST(Insertion, StaggeredSpheresInACylinderNeverOverlapAndStayInside) {
  const SedimentationSpec s = spheres_in_cylinder(true);
  const auto g = insertion_lattice(s);
  ASSERT_EQ(g.size(), 600u);
  EXPECT_GE(min_pair_distance(g, s), 2.0 * s.radius);
  for (const auto& x : g) {
    EXPECT_LE(std::hypot(x.position.x, x.position.y) + s.radius, s.container_radius);
    EXPECT_GE(x.position.z - s.radius, 0.0);
  }
}

TEST(Insertion, StaggeredLayersArePitchedAsTheGeometrySays) {
  // Without jitter the pitch is sqrt((2R)^2 - 2 (s/2)^2) for in-plane site
  // spacing s = 2R (1 + gap): the next layer's four nearest sites touch.
  SedimentationSpec s = spheres_in_cylinder(true);
  s.jitter = 0.0;
  const auto g = insertion_lattice(s);
  const double a = 2.0 * s.radius * 1.1;
  const double pitch = std::sqrt(4.0 * s.radius * s.radius - 0.5 * a * a);
  std::vector<double> z;
  for (const auto& x : g) z.push_back(x.position.z);
  std::sort(z.begin(), z.end());
  z.erase(std::unique(z.begin(), z.end(), [](double p, double q) { return std::abs(p - q) < 1e-12; }), z.end());
  ASSERT_GE(z.size(), 3u);
  for (std::size_t i = 1; i < z.size(); ++i) EXPECT_NEAR(z[i] - z[i - 1], pitch, 1e-12);
  EXPECT_NEAR(min_pair_distance(g, s), 2.0 * s.radius, 1e-12);  // the diagonal neighbours touch
}

TEST(Insertion, StaggeredEllipsoidsInAPeriodicBoxAreDenserThanCubic) {
  SedimentationSpec s;
  s.grains = 1000;
  s.semi_axes = {0.0035, 0.0035, 0.005};
  s.periodic_box = true;
  s.box_x = s.box_y = 0.05;
  s.seed = 3;
  const auto cubic = insertion_lattice(s);
  s.staggered = true;
  const auto stag = insertion_lattice(s);
  const double R = 0.005;  // bounding radius = the largest semi-axis
  EXPECT_GE(min_pair_distance(stag, s), 2.0 * R);
  // 4 sites per row (0.05 / 0.011), so site spacing s = 0.0125 and jitter
  // j = 0.4 * 0.5 * 0.001: pitch = 2j + sqrt((2R)^2 - 2 (s/2 - 2j)^2).
  const double j = 0.4 * 0.5 * 0.001, site = 0.0125;
  const double pitch = 2 * j + std::sqrt(4 * R * R - 2 * std::pow(0.5 * site - 2 * j, 2));
  const double layers = std::ceil(1000.0 / 16.0) - 1;  // 62 layers above the first
  EXPECT_NEAR(top(stag), 0.0055 + pitch * layers, j);
  EXPECT_NEAR(top(cubic), 0.0055 + 0.011 * layers, j);
  EXPECT_LT(top(stag), 0.6 * top(cubic));  // the point of the staggered lattice
}

TEST(Insertion, StaggeredLayersTwoApartStayApartAtLargeGaps) {
  // At gap 0.3 the four neighbours of the next layer allow a pitch of
  // sqrt(4 - 2 (1.3)^2) R = 0.79 R, which would put layers two apart
  // (same sites) 1.57 R apart: the pitch must stay >= R + j.
  for (double gap : {0.3, 1.0, 2.2}) {
    for (double jitter : {0.0, 0.4, 1.0}) {
      SedimentationSpec s = spheres_in_cylinder(true);
      s.grains = 300;
      s.lattice_gap = gap;
      s.jitter = jitter;
      s.container_radius = 0.06;
      const auto g = insertion_lattice(s);
      // Without jitter the binding pairs touch exactly (to rounding).
      const double touch = 2.0 * s.radius * (1.0 - 1e-12);
      EXPECT_GE(min_pair_distance(g, s), touch) << "gap " << gap << ", jitter " << jitter;
      SedimentationSpec b = s;
      b.periodic_box = true;
      b.box_x = b.box_y = 0.07;
      EXPECT_GE(min_pair_distance(insertion_lattice(b), b), touch) << "box, gap " << gap << ", jitter " << jitter;
    }
  }
}

TEST(Insertion, StaggeredInACylinderTooNarrowForAShiftedLayerStacksCubicLayers) {
  // reach = 0.0062 - 0.005 - 0.0005 = 0.0007 m: only the centre site, no
  // shifted site (a / sqrt(2) = 0.0078 m from the axis) fits.
  SedimentationSpec s = spheres_in_cylinder(true);
  s.grains = 5;
  s.container_radius = 0.0062;
  s.jitter = 0.0;
  const auto g = insertion_lattice(s);
  ASSERT_EQ(g.size(), 5u);
  for (std::size_t k = 0; k < g.size(); ++k) EXPECT_NEAR(g[k].position.z, 0.0055 + 0.011 * static_cast<double>(k), 1e-12);
}

}  // namespace
