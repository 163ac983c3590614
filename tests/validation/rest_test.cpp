/// \file rest_test.cpp
/// Static equilibrium: a single sphere resting on the floor, and a small pile
/// sedimented into a cylinder, must come to rest and pass the mechanical
/// stability certificate with its default thresholds.
#include <gtest/gtest.h>

#include <cmath>

#include "core/stability.hpp"
#include "experiments/protocols/sedimentation.hpp"
#include "tests/validation/validation_support.hpp"

namespace jamlab::validation {
namespace {

/// Overlap tolerance (relative) of the brief: at rest k_n δ = m g holds to
/// round-off once the damped normal oscillation (e-folding time 1/(ζω₀) =
/// 0.55 ms at e = 0.5) has decayed; 1e-6 needs 14 e-foldings (7.7 ms).
constexpr double kOverlapTol = 1.0e-6;
/// Settling time of the lone sphere [s] (90 e-foldings of the oscillation).
constexpr double kRestTime = 0.05;

/// A sphere released touching the floor settles at δ = m g / k_n.
TEST(Rest, SingleGrainOnFloor) {
  Scene sc;
  sc.gravity = {0, 0, -kG};
  sc.law.kn = kStiffness;
  sc.walls = {Wall::floor(0.0)};
  sc.threads = 1;
  GrainSpec g;
  g.position = {0, 0, kRadius};  // touching, δ = 0
  Engine en(sc, {g});
  en.step(static_cast<std::int64_t>(std::llround(kRestTime / en.dt())));
  const double expected = sphere_mass() * kG / kStiffness;
  const auto contacts = en.contacts();
  ASSERT_EQ(contacts.size(), 1u);
  report("resting grain overlap [m] (contact record)", expected, contacts[0].overlap);
  report("resting grain overlap [m] (R - z)", expected, floor_overlap(en));
  EXPECT_LT(rel_err(contacts[0].overlap, expected), kOverlapTol);
  EXPECT_LT(rel_err(floor_overlap(en), expected), kOverlapTol);
  const core::StabilityCertificate cert = en.stability();
  std::printf("[measure] resting grain certificate: kinetic %.3e unbalanced force %.3e torque %.3e "
              "sliding %.3f max force ratio %.3e\n",
              cert.kinetic_ratio, cert.unbalanced_force, cert.unbalanced_torque,
              cert.sliding_fraction, cert.max_force_ratio);
  EXPECT_TRUE(cert.check(core::StabilityThresholds{}));
}

/// The zero mode behind StabilityThresholds::constrained_contacts: a sphere
/// pinched between two parallel walls (two contacts) spinning about the axis
/// through its contact points moves neither contact point, so no tangential
/// force acts and nothing damps the spin (analytic: ω is conserved). A second
/// sphere in the corner of floor and walls has three contacts and comes to
/// rest. The certificate must count the spinner as free under the default
/// rule and as constrained under the old rule of two contacts.
TEST(Rest, TwoContactSpinIsAZeroModeAndCountsAsFree) {
  constexpr double kPinch = 1.0e-5;  // wall overlap of each sphere [m]
  constexpr double kSpin = 1.0;      // spin about the contact axis [rad/s]
  Scene sc;
  sc.gravity = {0, 0, -kG};
  sc.law.kn = kStiffness;
  sc.law.friction = 1000;
  sc.walls = {Wall::floor(0.0), Wall::plane({-(kRadius - kPinch), 0, 0}, {1, 0, 0}, "left"),
              Wall::plane({kRadius - kPinch, 0, 0}, {-1, 0, 0}, "right")};
  sc.threads = 1;
  GrainSpec spinner;
  spinner.position = {0, 0, 0.05};
  spinner.angular_velocity = {kSpin, 0, 0};
  GrainSpec corner;
  corner.position = {0, 0.03, kRadius};
  Engine en(sc, {spinner, corner});
  en.step(static_cast<std::int64_t>(std::llround(kRestTime / en.dt())));
  const auto& g = en.grains();
  report("pinched sphere spin about its contact axis [rad/s]", kSpin, g.angular_velocity[0].x);
  EXPECT_LT(rel_err(g.angular_velocity[0].x, kSpin), 1e-9);
  // ½ I ω² / (m g R) = 0.2 R ω² / g for a solid sphere.
  const double spin_ratio = 0.2 * kRadius * kSpin * kSpin / kG;
  core::StabilityThresholds rule2;
  rule2.constrained_contacts = 2;
  const core::StabilityCertificate by3 = en.stability(), by2 = en.stability(rule2);
  report("free grain kinetic ratio (3-contact rule)", spin_ratio, by3.free_kinetic_ratio);
  EXPECT_EQ(by3.free_grains, 1);
  EXPECT_LT(rel_err(by3.free_kinetic_ratio, spin_ratio), 1e-6);
  EXPECT_LT(by3.kinetic_ratio, 1e-10);  // the corner sphere alone, at rest
  EXPECT_EQ(by2.free_grains, 0);
  report("mean kinetic ratio (2-contact rule)", spin_ratio / 2, by2.kinetic_ratio);
  EXPECT_LT(rel_err(by2.kinetic_ratio, spin_ratio / 2), 1e-3);
  EXPECT_TRUE(by3.check(core::StabilityThresholds{}));
  EXPECT_FALSE(by2.check(core::StabilityThresholds{}));

  // A sphere released in the air (no walls near it) is free and falls: its
  // net force is its weight, so the free-grain force bound (0.1) fails the
  // certificate that the kinetic mean, blind to free grains, would pass.
  Scene open_sc = sc;
  open_sc.walls = {Wall::floor(0.0)};
  GrainSpec falling;
  falling.position = {0, 0, 0.05};
  Engine en3(open_sc, {corner, falling});
  en3.step(static_cast<std::int64_t>(std::llround(kRestTime / en3.dt())));
  const core::StabilityCertificate c3 = en3.stability();
  EXPECT_EQ(c3.free_grains, 2);
  report("falling grain |F_net| / (m g)", 1.0, c3.free_force_ratio);
  EXPECT_LT(rel_err(c3.free_force_ratio, 1.0), 1e-12);
  EXPECT_FALSE(c3.check(core::StabilityThresholds{}));
}

/// Grains in the small pile: a few layers of 5 in a 4-diameter cylinder.
constexpr std::int64_t kPileGrains = 40;
/// Cylinder radius of the pile [m] (four grain diameters).
constexpr double kPileContainer = 0.02;
/// Simulated-time budget of the pile [s]: the top layer falls ~9 cm (0.14 s),
/// then the pile has to damp down to a kinetic ratio of 1e-8.
constexpr double kPileMaxTime = 2.0;
/// Weight balance tolerance (relative): at rest the vertical wall forces carry
/// the whole weight N m g (pair forces cancel in the sum); the residual is
/// Σ F_net, bounded by the certificate's unbalanced-force ratio (1e-3 of the
/// mean contact force per grain), i.e. ~1e-3 of the weight.
constexpr double kWeightTol = 1.0e-3;

/// A 40-grain pile dropped into a cylinder settles and passes the certificate.
TEST(Rest, SmallPileSettles) {
  experiments::SedimentationSpec spec;
  spec.grains = kPileGrains;
  spec.container_radius = kPileContainer;
  spec.max_time = kPileMaxTime;
  spec.seed = 7;
  Scene base;
  base.threads = 1;
  const Scene sc = experiments::cylinder_scene(spec, base);
  Engine en(sc, experiments::insertion_lattice(spec));
  const experiments::SedimentationResult r = experiments::settle(en, spec);
  const core::StabilityCertificate cert = en.stability();
  std::printf("[measure] pile: settled %d after %.3f s (%lld steps); kinetic %.3e unbalanced "
              "force %.3e torque %.3e sliding %.3f max force ratio %.3e contacts %lld free %lld\n",
              r.settled ? 1 : 0, r.simulated_time, static_cast<long long>(r.steps),
              cert.kinetic_ratio, cert.unbalanced_force, cert.unbalanced_torque,
              cert.sliding_fraction, cert.max_force_ratio, static_cast<long long>(cert.contacts),
              static_cast<long long>(cert.free_grains));
  EXPECT_TRUE(r.settled) << "pile did not settle within " << kPileMaxTime << " s";
  EXPECT_TRUE(cert.check(core::StabilityThresholds{}));
  // Every grain is held: at least one force-bearing contact each.
  EXPECT_GE(cert.contacts, kPileGrains);
  // Weight balance.
  double wall_z = 0;
  for (const auto& c : en.contacts())
    if (c.j < 0) wall_z += c.force.z;
  const double weight = static_cast<double>(kPileGrains) * sphere_mass() * kG;
  report("pile: vertical wall force / weight", 1.0, wall_z / weight);
  EXPECT_LT(rel_err(wall_z, weight), kWeightTol);
}

}  // namespace
}  // namespace jamlab::validation
