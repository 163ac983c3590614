/// \file incline_test.cpp
/// A sphere released on a plane tilted by θ, with vertical gravity.
///
/// Rolling without slipping (m a = m g sin θ - F, I α = R F, a = R α) gives
/// a = g sin θ / (1 + I/(mR²)) = (5/7) g sin θ with the friction F = (2/7) m g
/// sin θ, admissible while F <= μ m g cos θ, i.e. tan θ <= (7/2) μ. Above, the
/// sphere slides under kinetic friction μ m g cos θ: a = g (sin θ - μ cos θ).
/// The engine's contact point, and so the torque lever and the rolling
/// constraint, sits at r = R - δ/2 with the static overlap
/// δ = m g cos θ / k_n ≈ 2.8e-5 R cos θ: a = g sin θ / (1 + I/(m r²)), lower
/// than (5/7) g sin θ by (2/7) δ/R ≈ 8e-6 cos θ. The test uses r (measured
/// 2026-12-20: the R-formula is off by 7.8e-6 at 10°, the r-formula by
/// 2.3e-13 at most), so it sees the lever.
#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>

#include "tests/validation/validation_support.hpp"

namespace jamlab::validation {
namespace {

/// Coulomb coefficient: rolling up to tan θ = 1.4 (θ = 54.5°).
constexpr double kMu = 0.4;
/// The start of the measurement window [s]: the release transient (the
/// tangential spring loading up, period 2π sqrt(m_t/k_t) = 0.75 ms with
/// damping ratio 1.75 ζ = 0.38) has decayed by then.
constexpr double kWindowStart = 0.02;
/// The end of the measurement window [s].
constexpr double kWindowEnd = 0.08;
/// Tolerances (relative). Rolling: the window starts after the release
/// transient, whose decay e^{-64} is gone; what is left is round-off
/// (measured 2.3e-13). Sliding: a constant force, integrated exactly by
/// velocity Verlet (measured 2.0e-14).
constexpr double kRollingTol = 1e-10;
constexpr double kSlidingTol = 1e-12;

/// Downslope acceleration measured over the window, from the velocity
/// component along the downslope direction s.
double measured_acceleration(double theta, double mu) {
  Scene sc;
  sc.gravity = {0, 0, -kG};
  sc.law.kn = kStiffness;
  sc.law.friction = mu;
  sc.threads = 1;
  // The plane through the origin, descending towards +x; n points to the grain.
  const Vec3 n{std::sin(theta), 0, std::cos(theta)};
  const Vec3 s{std::cos(theta), 0, -std::sin(theta)};
  sc.walls = {Wall::plane({0, 0, 0}, n, "incline")};
  const double m = sphere_mass();
  const double delta0 = m * kG * std::cos(theta) / kStiffness;  // static overlap
  GrainSpec g;
  g.position = (kRadius - delta0) * n;
  Engine en(sc, {g});
  const auto steps_to = [&](double t) {
    return static_cast<std::int64_t>(std::llround(t / en.dt())) - en.step_count();
  };
  en.step(steps_to(kWindowStart));
  const double t1 = en.time(), v1 = core::dot(en.grains().velocity[0], s);
  en.step(steps_to(kWindowEnd));
  const double t2 = en.time(), v2 = core::dot(en.grains().velocity[0], s);
  // Still on the plane (no bouncing off): one contact throughout.
  EXPECT_EQ(en.contacts().size(), 1u);
  return (v2 - v1) / (t2 - t1);
}

/// Incline angles [deg] with the regime each must be in.
class Incline : public ::testing::TestWithParam<double> {};

TEST_P(Incline, RollsOrSlides) {
  const double deg = GetParam();
  const double th = deg * kPi / 180.0;
  const bool rolls = std::tan(th) < 3.5 * kMu;
  const double delta = sphere_mass() * kG * std::cos(th) / kStiffness;
  const double r = kRadius - 0.5 * delta;  // the engine's lever
  const double i_over_mr2 = 0.4 * kRadius * kRadius / (r * r);
  const double expected = rolls ? kG * std::sin(th) / (1.0 + i_over_mr2)
                                : kG * (std::sin(th) - kMu * std::cos(th));
  const double a = measured_acceleration(th, kMu);
  report(std::string("incline ") + (rolls ? "rolling" : "sliding") + " theta=" +
             std::to_string(static_cast<int>(deg)) + " accel [m/s^2]",
         expected, a);
  EXPECT_LT(rel_err(a, expected), rolls ? kRollingTol : kSlidingTol);
  if (rolls) {  // the lever is seen: (5/7) g sin θ, the rigid sphere's answer, is off by (2/7) δ/R
    const double rigid = 5.0 / 7.0 * kG * std::sin(th);
    EXPECT_GT(rel_err(a, rigid), 0.5 * (2.0 / 7.0) * delta / kRadius);
  }
}

INSTANTIATE_TEST_SUITE_P(Validation, Incline, ::testing::Values(10.0, 30.0, 50.0, 60.0, 75.0),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "deg" + std::to_string(static_cast<int>(info.param));
                         });

}  // namespace
}  // namespace jamlab::validation
