// Periodic x/y: a contact across the box edge must act exactly like the same
// contact in the interior, and grains crossing the edge are wrapped with
// their image counters updated.
#include <gtest/gtest.h>

#include "core/engine.hpp"

using namespace jamlab::core;

namespace {
Scene periodic_box() {
  Scene sc;
  sc.gravity = {0, 0, 0};
  sc.law.friction = 0.5;
  sc.periodic.x = sc.periodic.y = true;
  sc.periodic.x_lo = sc.periodic.y_lo = 0.0;
  sc.periodic.x_hi = sc.periodic.y_hi = 0.1;
  return sc;
}
GrainSpec grain(Vec3 x, Vec3 v, Vec3 w = {}) {
  GrainSpec g;
  g.position = x;
  g.velocity = v;
  g.angular_velocity = w;
  return g;
}
}  // namespace

TEST(Periodic, ContactAcrossTheEdgeMatchesTheInterior) {
  // Pair straddling x = 0 / x = 0.1, and the same pair shifted to the middle.
  const Vec3 va{0.3, 0.1, 0.05}, vb{-0.3, 0.0, -0.02}, wa{0, 0, 20};
  Engine edge(periodic_box(), {grain({0.0998, 0.05, 0.05}, va, wa), grain({0.0093, 0.052, 0.05}, vb)});
  Engine mid(periodic_box(), {grain({0.0498, 0.05, 0.05}, va, wa), grain({0.0593, 0.052, 0.05}, vb)});
  ASSERT_EQ(edge.contacts().size(), 1u);
  for (int k = 0; k < 600; ++k) {
    edge.step(1);
    mid.step(1);
    for (std::size_t i = 0; i < 2; ++i) {
      // Velocities do not depend on where the box edge is (relative 1e-9:
      // positions differ by 0.05 m so the rounding of x differs).
      const Vec3 dv = edge.grains().velocity[i] - mid.grains().velocity[i];
      ASSERT_LT(norm(dv), 1e-9 * norm(va)) << "step " << k << " grain " << i;
      const Vec3 dw = edge.grains().angular_velocity[i] - mid.grains().angular_velocity[i];
      ASSERT_LT(norm(dw), 1e-9 * norm(wa) + 1e-9);
    }
  }
  // The collision really happened: grain b now moves in +x.
  EXPECT_GT(edge.grains().velocity[1].x, 0.0);
}

TEST(Periodic, GrainsAreWrappedWithImageCounters) {
  Engine e(periodic_box(), {grain({0.095, 0.005, 0.05}, {1.0, -1.0, 0.0})});
  e.step(2000);  // travels 2000 * dt * 1 m/s in +x and -y
  const auto& s = e.grains();
  const double travelled = static_cast<double>(e.step_count()) * e.dt();
  EXPECT_GE(s.position[0].x, 0.0);
  EXPECT_LT(s.position[0].x, 0.1);
  EXPECT_GE(s.position[0].y, 0.0);
  EXPECT_LT(s.position[0].y, 0.1);
  const double unwrapped_x = s.position[0].x + 0.1 * s.image_x[0];
  const double unwrapped_y = s.position[0].y + 0.1 * s.image_y[0];
  EXPECT_NEAR(unwrapped_x, 0.095 + travelled, 1e-12);
  EXPECT_NEAR(unwrapped_y, 0.005 - travelled, 1e-12);
  EXPECT_NE(s.image_x[0], 0);
}

TEST(Periodic, BoxTooSmallIsRefused) {
  Scene sc = periodic_box();
  sc.periodic.x_hi = 0.02;  // less than 3 cells of (diameter + skin)
  try {
    Engine e(sc, {grain({0.01, 0.05, 0.05}, {})});
    FAIL() << "expected an error";
  } catch (const Error& err) {
    EXPECT_EQ(err.kind(), ErrorKind::InvalidScene);
    EXPECT_NE(std::string(err.what()).find("periodic box too small"), std::string::npos);
  }
}
