/// \file adaptive_step_test.cpp
/// The adaptive time step (Integration::adaptive, docs/physics.md "The
/// adaptive time step"): it grows in quiet phases up to its ceiling, returns
/// to the base step at once when a grain moves fast, keeps the restitution at
/// every step it can choose, stays stable at its ceiling, and restarts and
/// runs on two threads bit for bit; the force passes' record of the fastest
/// closing speed equals the engine's scan over every pair and wall.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/contact_law.hpp"
#include "core/engine.hpp"
#include "layer_support.hpp"
#include "validation_support.hpp"

namespace jamlab::validation {
TEST(AdaptiveStep, GrowsGeometricallyInAQuietLayerUpToItsCeiling) {
  const Scene sc = adaptive_scene(1, 6);
  Engine e(sc, resting_layer(6));
  const double base = e.base_dt();
  EXPECT_EQ(e.dt(), base);
  const double cap = sc.integration.adaptive.limit_fraction * e.adaptive_limit();
  ASSERT_GT(cap, 2.0 * base);  // the lever exists at all
  // The independent expectation: one doubling per level_steps quiet steps
  // (at steps that are multiples of level_steps), until the ceiling.
  const auto growths = static_cast<int>(std::ceil(std::log(cap / base) / std::log(2.0)));
  for (int k = 1; k <= growths; ++k) {
    e.step(sc.integration.adaptive.level_steps);
    EXPECT_DOUBLE_EQ(e.dt(), std::min(base * std::pow(2.0, k), cap)) << "after growth " << k;
  }
  e.step(5 * sc.integration.adaptive.level_steps);
  EXPECT_DOUBLE_EQ(e.dt(), cap);
  // Time is the sum of the steps taken, not steps × dt.
  EXPECT_GT(e.time(), static_cast<double>(e.step_count()) * base * 1.5);
}

TEST(AdaptiveStep, CeilingFollowsTheMostContactsOnAGrain) {
  // Every grain of the periodic layer touches four neighbours and the floor:
  // z = 5, so every contact has (z_i + z_j)/2 = 5. The ceiling is the pair
  // limit with ω and ζ stiffened by sqrt(5) (spheres: f = 1).
  const Scene sc = adaptive_scene(1, 4);
  Engine e(sc, resting_layer(4));
  e.step(1);
  const double expected =
      core::stiffened_stability_limit(sc.law, 0.5 * sphere_mass(), 5.0, sc.integration.contact_corrections);
  EXPECT_DOUBLE_EQ(e.adaptive_limit(), expected);
  // An independent look at the bound: at z = 1 it is the engine's pair limit.
  EXPECT_DOUBLE_EQ(core::stiffened_stability_limit(sc.law, 0.5 * sphere_mass(), 1.0, true),
                   e.limits().stability_limit);
  EXPECT_LT(expected, e.limits().stability_limit / std::sqrt(5.0) * 1.0001);
}

TEST(AdaptiveStep, CeilingUsesTheMostConnectedContactNotTheMostConnectedGrain) {
  // A grain on the floor pressed by four neighbours that touch only it and
  // the floor: z = 5 at the centre, 2 around it. The bound is the largest
  // (z_i + z_j)/2 over contacts, (5 + 2)/2 = 3.5, where the row sum of the
  // most connected grain (Gershgorin) gives 5.
  Scene sc;
  sc.law.kn = kStiffness;
  sc.walls = {Wall::floor(0.0)};
  sc.threads = 1;
  std::vector<GrainSpec> g(5);
  for (auto& s : g) s.position = {0, 0, kRadius - rest_overlap()};
  g[1].position.x = kSpacing;
  g[2].position.x = -kSpacing;
  g[3].position.y = kSpacing;
  g[4].position.y = -kSpacing;
  Engine e(sc, g);
  e.step(1);
  EXPECT_EQ(e.diagnostics().contacts, 4 + 5);
  EXPECT_DOUBLE_EQ(e.adaptive_limit(), core::stiffened_stability_limit(sc.law, 0.5 * sphere_mass(), 3.5, true));
  EXPECT_GT(e.adaptive_limit(), core::stiffened_stability_limit(sc.law, 0.5 * sphere_mass(), 5.0, true) * 1.1);
}

TEST(AdaptiveStep, ReturnsToTheBaseStepAtOnceWhenAGrainMovesFast) {
  const Scene sc = adaptive_scene(1, 4);
  Engine e(sc, resting_layer(4));
  e.step(10 * sc.integration.adaptive.level_steps);
  ASSERT_GT(e.dt(), 2.0 * e.base_dt());
  core::Checkpoint cp = e.checkpoint();
  EXPECT_EQ(cp.base_dt, e.base_dt());
  // One grain pushed into its +x neighbour at 2 quiet speeds: the next step
  // is a base step. Lifted off the floor at that speed, it closes no contact.
  core::Checkpoint lifted = cp;
  lifted.grains.velocity[5] = {0, 0, 2.0 * sc.integration.adaptive.quiet_speed};
  Engine up(sc, lifted);
  up.step(1);
  EXPECT_EQ(up.dt(), cp.dt);
  cp.grains.velocity[5] = {2.0 * sc.integration.adaptive.quiet_speed, 0, 0};
  Engine kicked(sc, cp);
  EXPECT_EQ(kicked.dt(), cp.dt);  // the grown step goes on after a restore
  kicked.step(1);
  EXPECT_EQ(kicked.dt(), kicked.base_dt());
  // A removal starts again from the base step too.
  Engine removed(sc, e.checkpoint());
  removed.remove_grain(3);
  EXPECT_EQ(removed.dt(), removed.base_dt());
}

TEST(AdaptiveStep, FullDynamicsFromAGrownStateRunsAtTheBaseStep) {
  const Scene sc = adaptive_scene(1, 4);
  Engine e(sc, resting_layer(4));
  e.step(10 * sc.integration.adaptive.level_steps);
  ASSERT_GT(e.dt(), e.base_dt());
  Scene fixed = sc;
  fixed.integration.adaptive.enabled = false;
  Engine full(fixed, e.checkpoint());
  EXPECT_EQ(full.dt(), e.base_dt());
  EXPECT_EQ(full.checkpoint().base_dt, 0.0);
}

TEST(AdaptiveStep, DroppedGrainLandsAtTheBaseStepAndTheLayerGrowsAgain) {
  const Scene sc = adaptive_scene(1, 4);
  Engine e(sc, layer_and_dropped_grain(4, 0.002));
  const double base = e.base_dt();
  const std::size_t d = e.grains().size() - 1;
  bool grew_in_fall = false, base_at_touch = false, touched = false;
  for (int s = 0; s < 40000; ++s) {
    const bool quiet_fall = e.grains().velocity[d].z > -sc.integration.adaptive.quiet_speed;
    if (quiet_fall && e.dt() > base) grew_in_fall = true;
    e.step(1);
    const double gap = e.grains().position[d].z - (kRadius + std::sqrt(2.0) * kRadius);
    if (!touched && gap < 0.0) {
      touched = true;
      base_at_touch = e.dt() == base;
    }
  }
  EXPECT_TRUE(grew_in_fall);   // slow at first: quiet
  EXPECT_TRUE(touched);
  EXPECT_TRUE(base_at_touch);  // falling at ~0.2 m/s when it lands
  EXPECT_GT(e.dt(), 2.0 * base);  // settled again after the landing
  EXPECT_LT(e.diagnostics().kinetic_energy, 1e-3 * sphere_mass() * kG * kRadius);
}

TEST(AdaptiveStep, RestartIsBitExactWhereverTheStepChanges) {
  const Scene sc = adaptive_scene(1, 4);
  const auto grains = layer_and_dropped_grain(4, 0.002);
  Engine whole(sc, grains);
  whole.step(9000);
  // Splits during the quiet fall, around the landing and in the settling.
  for (const int split : {777, 2500, 4321, 6001}) {
    Engine first(sc, grains);
    first.step(split);
    Engine second(sc, first.checkpoint());
    second.step(9000 - split);
    SCOPED_TRACE("split at step " + std::to_string(split));
    expect_same_bits(whole.checkpoint(), second.checkpoint());
  }
}

TEST(AdaptiveStep, TwoThreadsGiveTheSameBits) {
  const auto grains = layer_and_dropped_grain(4, 0.002);
  Engine one(adaptive_scene(1, 4), grains);
  Engine two(adaptive_scene(2, 4), grains);
  one.step(9000);
  two.step(9000);
  expect_same_bits(one.checkpoint(), two.checkpoint());
  EXPECT_GT(one.dt(), one.base_dt());
}

TEST(AdaptiveStep, RestitutionAtEveryStepItCanChoose) {
  // A slow head-on landing on the floor (below quiet_speed, as the adaptive
  // step meets one), no gravity, at each dt of the ladder up to the ceiling
  // of a grain with a few contacts. The expectation is e itself.
  const double e_target = 0.5;
  Scene sc = zero_gravity_scene(e_target, 0.5);
  sc.walls = {Wall::floor(0.0)};
  const double v_in = 4e-3;
  Engine probe(sc, resting_layer(1));
  const double base = probe.base_dt();
  const double cap = sc.integration.adaptive.limit_fraction *
                     core::stiffened_stability_limit(sc.law, 0.5 * sphere_mass(), 6.0, true);
  std::vector<double> ladder;
  for (double dt = base; dt < cap; dt *= 2.0) ladder.push_back(dt);
  ladder.push_back(cap);
  for (const double dt : ladder) {
    Scene at = sc;
    at.integration.dt = dt;
    GrainSpec g;
    g.position = {0, 0, kRadius + 2.0 * dt * v_in};
    g.velocity = {0, 0, -v_in};
    Engine en(at, {g});
    ASSERT_TRUE(run_through_contact(en, [&] { return floor_overlap(en); }, 100000));
    const double e = floor_normal_velocity(en) / v_in;
    const double tau = std::sqrt(kStiffness / sphere_mass()) * dt;
    report("restitution at dt = t_c/" + std::to_string(probe.limits().contact_time / dt), e_target, e);
    // The contact corrections hold e to 1e-3 while they apply (τ <= 0.5);
    // the plain scheme beyond samples the dashpot's jumps: within 10 %.
    EXPECT_NEAR(e, e_target, tau <= core::kCorrectionMaxTau ? 1e-3 : 0.05) << "dt " << dt;
  }
}

TEST(AdaptiveStep, StableAtItsCeilingInAStackedBlock) {
  // A simple-cubic block of 4 × 4 × 4 spheres under gravity in the periodic
  // box (six contacts an inner grain), stepping at the adaptive ceiling once
  // quiet: the mechanical energy does not grow and nothing blows up.
  Scene sc = adaptive_scene(1, 4);
  sc.integration.adaptive.level_steps = 1;
  sc.integration.adaptive.growth = 1e3;  // straight to the ceiling
  std::vector<GrainSpec> g;
  for (int c = 0; c < 4; ++c)
    for (const GrainSpec& s : resting_layer(4)) {
      GrainSpec t = s;
      // The floor carries four grains, the contact above layer j-1 carries 4 - j.
      t.position.z += c * (2.0 * kRadius) - (3.0 + 4.0 * c - c * (c + 1) / 2.0) * rest_overlap();
      g.push_back(t);
    }
  Engine e(sc, g);
  for (int s = 0; s < 20000 && e.dt() == e.base_dt(); ++s) e.step(1);
  ASSERT_DOUBLE_EQ(e.dt(), sc.integration.adaptive.limit_fraction * e.adaptive_limit());
  auto energy = [&] {
    const auto d = e.diagnostics();
    return d.kinetic_energy + d.elastic_energy + d.potential_energy;
  };
  const double e0 = energy();
  const double scale = sphere_mass() * kG * kRadius;
  EXPECT_NO_THROW(e.step(20000));
  EXPECT_LT(energy(), e0 + 1e-3 * scale);
  EXPECT_LT(e.diagnostics().kinetic_energy, 1e-3 * scale);
  // The independent control: a fixed step of twice the pair limit blows up here.
  Scene over = sc;
  over.integration.adaptive.enabled = false;
  over.integration.dt = 2.0 * e.limits().stability_limit;
  over.integration.force_dt = true;
  Engine bad(over, g);
  EXPECT_THROW(bad.step(20000), core::Error);
}

// The collision test's speed, recorded by the force passes, against the
// engine's own scan over every pair and wall (Engine::audit_closing) on
// every step of a run: a grain landing on a layer, on one thread (the
// scatter), two (the passes) and with the active set; equal on each step,
// so the audited run, which decides by the scan, has the same bits.
void expect_recorded_closing_is_the_scan(const Scene& sc, const std::vector<GrainSpec>& grains, int steps) {
  Engine audited(sc, grains), plain(sc, grains);
  audited.audit_closing(true);
  audited.step(steps);
  plain.step(steps);
  const Engine::ClosingAudit a = audited.closing_audit();
  EXPECT_EQ(a.differed, 0);
  // Every step but those with a contact event (the landing's first
  // steps, its bounces) is recorded, and some were fast.
  EXPECT_GT(a.recorded, steps * 9 / 10);
  EXPECT_GT(a.largest, sc.integration.adaptive.quiet_speed);
  expect_same_bits(audited.checkpoint(), plain.checkpoint());
}

TEST(AdaptiveStep, RecordedClosingSpeedIsTheScanOnEveryPath) {
  const auto grains = layer_and_dropped_grain(4, 0.002);
  for (const int threads : {1, 2})
    for (const bool active : {false, true}) {
      SCOPED_TRACE(std::to_string(threads) + " thread(s), active set " + (active ? "on" : "off"));
      Scene sc = adaptive_scene(threads, 4);
      sc.integration.active_set.enabled = active;
      expect_recorded_closing_is_the_scan(sc, grains, 9000);
    }
}

TEST(AdaptiveStep, RecordedClosingSpeedCountsTheWalls) {
  // A grain pressed into a cylinder wall at 3 quiet speeds and another
  // resting on the floor, no pair touching: the fastest closing is a wall's.
  for (const int threads : {1, 2}) {
    SCOPED_TRACE(std::to_string(threads) + " thread(s)");
    Scene sc;
    sc.law.kn = kStiffness;
    sc.law.friction = 0.5;
    sc.walls = {Wall::floor(0.0), Wall::cylinder(4.0 * kRadius)};
    sc.threads = threads;
    sc.parallel_min_grains = 1;
    sc.integration.adaptive.enabled = true;
    sc.integration.adaptive.level_steps = 50;
    GrainSpec pressed, resting;
    pressed.position = {3.0 * kRadius + 1e-7, 0.0, kRadius - rest_overlap()};
    pressed.velocity = {3.0 * sc.integration.adaptive.quiet_speed, 0.0, 0.0};
    resting.position = {-1.5 * kRadius, 0.0, kRadius - rest_overlap()};
    Engine audited(sc, {pressed, resting}), plain(sc, {pressed, resting});
    audited.audit_closing(true);
    audited.step(4000);
    plain.step(4000);
    const Engine::ClosingAudit a = audited.closing_audit();
    EXPECT_EQ(a.differed, 0);
    EXPECT_GT(a.recorded, 3000);
    EXPECT_GT(a.largest, 2.0 * sc.integration.adaptive.quiet_speed);
    expect_same_bits(audited.checkpoint(), plain.checkpoint());
  }
}

}  // namespace jamlab::validation
