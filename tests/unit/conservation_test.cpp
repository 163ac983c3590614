// Without walls and gravity, contact forces are internal: total linear and
// angular momentum (orbital + spin) are conserved by the contact law and its
// torque convention, whatever the friction and damping.
#include <gtest/gtest.h>

#include "core/engine.hpp"
#include "core/rng.hpp"

using namespace jamlab::core;

namespace {
struct Momenta {
  Vec3 p, l;
};
Momenta momenta(const GrainState& s) {
  Momenta m;
  for (std::size_t k = 0; k < s.size(); ++k) {
    m.p += s.mass[k] * s.velocity[k];
    m.l += s.mass[k] * cross(s.position[k], s.velocity[k]) + s.inertia[k] * s.angular_velocity[k];
  }
  return m;
}
}  // namespace

TEST(Conservation, MomentumAndAngularMomentumInFrictionalCollisions) {
  Scene sc;
  sc.gravity = {0, 0, 0};
  sc.law.friction = 0.8;
  sc.law.restitution = 0.3;
  const CounterRng rng(9, RngPurpose::Perturbation);
  std::vector<GrainSpec> g;
  // A compact cluster on a lattice with random velocities and spins: many
  // oblique, sliding and sticking contacts.
  int k = 0;
  for (int x = 0; x < 5; ++x)
    for (int y = 0; y < 5; ++y)
      for (int z = 0; z < 4; ++z, ++k) {
        const auto w = rng.words(0, k, 0), u = rng.words(0, k, 1);
        GrainSpec s;
        s.radius = 0.005;
        s.position = {0.0105 * x, 0.0105 * y, 0.0105 * z};
        s.velocity = {CounterRng::to_unit(w.w[0]) - 0.5, CounterRng::to_unit(w.w[1]) - 0.5,
                      CounterRng::to_unit(w.w[2]) - 0.5};
        s.angular_velocity = {100 * (CounterRng::to_unit(u.w[0]) - 0.5), 100 * (CounterRng::to_unit(u.w[1]) - 0.5),
                              100 * (CounterRng::to_unit(u.w[2]) - 0.5)};
        g.push_back(s);
      }
  Engine e(sc, g);
  const Momenta before = momenta(e.grains());
  e.step(4000);
  ASSERT_GT(e.diagnostics().list_builds, 0);
  const Momenta after = momenta(e.grains());
  // Scales for the relative error: total |p| and |L| magnitudes in the system.
  double pscale = 0, lscale = 0;
  for (const auto& s : g) {
    const double m = 2700.0 * 4.0 / 3.0 * 3.141592653589793 * s.radius * s.radius * s.radius;
    pscale += m * norm(s.velocity);
    lscale += m * norm(s.position) * norm(s.velocity) + 0.4 * m * s.radius * s.radius * norm(s.angular_velocity);
  }
  EXPECT_LT(norm(after.p - before.p), 1e-12 * pscale);
  EXPECT_LT(norm(after.l - before.l), 1e-12 * lscale);
}
