/// \file wall_friction_test.cpp
/// Friction at the walls set apart from the grains' (ContactLaw::wall_friction):
/// a sphere launched sliding along the floor decelerates at μ_w g while it
/// slides and then rolls at 5/7 of its launch speed (the rigid-sphere answer:
/// sliding ends when v = ωR, at t* = 2 v0 / (7 μ_w g)), whatever the grains' μ;
/// a negative wall_friction is the grains' μ, to the bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/engine.hpp"

namespace {

using namespace jamlab::core;

constexpr double kR = 0.005, kV0 = 0.1, kG = 9.81;

Scene floor_scene(double friction, double wall_friction) {
  Scene s;
  s.law.kn = 1e5;
  s.law.restitution = 0.5;
  s.law.friction = friction;
  s.law.wall_friction = wall_friction;
  s.gravity = {0, 0, -kG};
  s.walls.push_back(Wall::floor(0.0));
  s.threads = 1;
  return s;
}

GrainSpec launched_sphere() {
  GrainSpec g;
  g.radius = kR;
  const double m = 2700.0 * 4.0 / 3.0 * M_PI * kR * kR * kR;
  g.position = {0, 0, kR - m * kG / 1e5};  // resting on the floor at the static overlap
  g.velocity = {kV0, 0, 0};
  return g;
}

TEST(WallFriction, SlidesAtTheWallsMuAndRollsAtFiveSevenths) {
  const double mu_w = 0.1;
  Engine e(floor_scene(1000.0, mu_w), {launched_sphere()});
  const double t_slide = 2.0 * kV0 / (7.0 * mu_w * kG);  // 29 ms
  const auto n_slide = static_cast<std::int64_t>(0.5 * t_slide / e.dt());
  e.step(n_slide);
  const double t = e.time();
  // While sliding: v = v0 - μ_w g t (the grains' μ = 1000 would stop it in 1e-5 s).
  EXPECT_NEAR(e.grains().velocity[0].x, kV0 - mu_w * kG * t, 1e-6);
  e.step(static_cast<std::int64_t>(2.0 * t_slide / e.dt()));
  // Rolling: 5/7 v0 for a rigid sphere; the contact lever R - δ/2 shifts it by ~1e-5.
  EXPECT_NEAR(e.grains().velocity[0].x, 5.0 / 7.0 * kV0, 2e-5 * kV0);
}

TEST(WallFriction, NegativeIsTheGrainsFrictionToTheBit) {
  Engine same(floor_scene(0.3, -1.0), {launched_sphere()});
  Engine apart(floor_scene(1000.0, 0.3), {launched_sphere()});
  same.step(3000);
  apart.step(3000);
  EXPECT_EQ(std::memcmp(same.grains().velocity.data(), apart.grains().velocity.data(), sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(same.grains().position.data(), apart.grains().position.data(), sizeof(Vec3)), 0);
}

TEST(WallFriction, NaNIsRefused) {
  EXPECT_THROW(Engine(floor_scene(0.3, std::nan("")), {launched_sphere()}), Error);
}

}  // namespace
