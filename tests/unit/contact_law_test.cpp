// The tangential spring's rotation into the new tangent plane
// (core/contact_law.hpp, docs/physics.md "Tangential force"): its length is
// kept, by the series of (1 - q)^(-1/2) below kSpringSeriesMax and by the
// exact square root above. Checked against the rotation computed in long
// double, on both sides of the switch and far from it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/contact_law.hpp"

using namespace jamlab::core;

namespace {

/// A law with no dashpots and no Coulomb limit in reach, so the returned
/// spring is the rotated one.
LawConstants spring_only_law() {
  LawConstants c;
  c.kn = 1e5;
  c.kt = 2.0 / 7.0 * 1e5;
  c.two_zeta_sqrt_kn = 0.0;
  c.ct_over_cn = 0.0;
  c.mu = 1e9;
  return c;
}

/// The spring ξ = L x̂ after the normal turned from ẑ by θ towards x̂
/// (q = sin²θ), rotated by evaluate_contact with no tangential motion.
Vec3 rotated_spring(double L, double theta, Vec3& n_out) {
  const LawConstants c = spring_only_law();
  const Vec3 n{std::sin(theta), 0.0, std::cos(theta)};
  Vec3 spring{L, 0.0, 0.0};
  evaluate_contact(c, n, 1e-6, Vec3{}, Vec3{}, 0.0, 5e-6, spring, true);
  n_out = n;
  return spring;
}

/// The same rotation in long double: project, then rescale to the old length.
void reference_rotation(double L, const Vec3& n, long double out[3]) {
  const long double xi[3] = {L, 0.0L, 0.0L};
  const long double nn[3] = {n.x, n.y, n.z};
  const long double t = xi[0] * nn[0] + xi[1] * nn[1] + xi[2] * nn[2];
  long double p[3], p2 = 0.0L;
  for (int d = 0; d < 3; ++d) {
    p[d] = xi[d] - t * nn[d];
    p2 += p[d] * p[d];
  }
  const long double scale = std::sqrt(static_cast<long double>(L) * L / p2);
  for (int d = 0; d < 3; ++d) out[d] = p[d] * scale;
}

}  // namespace

TEST(SpringRotation, KeepsTheLengthOnBothSidesOfTheSeriesSwitch) {
  const double L = 3.7e-6;  // a typical spring [m]
  // θ from tiny to large; sin²θ crosses kSpringSeriesMax = 1e-4 at θ ≈ 0.0100.
  const double thetas[] = {1e-7, 1e-4, 3e-3, 0.0099, 0.009999, 0.010001, 0.0101, 0.1, 0.7, 1.4};
  double worst_len = 0.0, worst_dir = 0.0;
  for (double theta : thetas) {
    Vec3 n;
    const Vec3 xi = rotated_spring(L, theta, n);
    long double ref[3];
    reference_rotation(L, n, ref);
    const double len_err = std::abs(norm(xi) - L) / L;
    double dir_err = 0.0;
    const double got[3] = {xi.x, xi.y, xi.z};
    for (int d = 0; d < 3; ++d)
      dir_err = std::max(dir_err, static_cast<double>(std::abs(static_cast<long double>(got[d]) - ref[d]) / L));
    worst_len = std::max(worst_len, len_err);
    worst_dir = std::max(worst_dir, dir_err);
    // A few ulps: the rotation is exact to rounding on both branches.
    EXPECT_LT(len_err, 1e-15) << "theta " << theta;
    EXPECT_LT(dir_err, 1e-15) << "theta " << theta;
    // And it lies in the new tangent plane.
    EXPECT_LT(std::abs(dot(xi, n)) / L, 1e-15) << "theta " << theta;
  }
  std::printf("[measure] spring rotation: worst relative length error %.2e, worst component error %.2e\n",
              worst_len, worst_dir);
}

TEST(SpringRotation, SeriesAndExactBranchesAgreeAtTheSwitch) {
  // Just below and just above q = kSpringSeriesMax the two branches give the
  // same spring to rounding: no step in the law where the switch is.
  const double L = 1e-5;
  const double theta_switch = std::asin(std::sqrt(kSpringSeriesMax));
  Vec3 n_lo, n_hi;
  const Vec3 lo = rotated_spring(L, theta_switch * (1.0 - 1e-9), n_lo);
  const Vec3 hi = rotated_spring(L, theta_switch * (1.0 + 1e-9), n_hi);
  // The normals differ by ~1e-11 rad, so the springs may differ by about that much.
  EXPECT_NEAR(norm(lo), norm(hi), 1e-15 * L);
  EXPECT_LT(norm(lo - hi) / L, 1e-10);
}
