/// \file active_set_test.cpp
/// The active set (Integration::active_set, docs/physics.md "The active
/// set"): grains at rest freeze, a load or a contact event wakes them, a
/// removal wakes its neighbours; the outcome is that of full dynamics to
/// within the stated tolerances; restart and a second thread give the same
/// bits. And where it fails by construction: motion slower than its rest
/// drift is stopped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/engine.hpp"
#include "layer_support.hpp"
#include "validation_support.hpp"

namespace jamlab::validation {
namespace {

/// Equilibrium overlap of a contact carrying `weights` grain weights: w m g / k_n.
double overlap_of(double weights) { return weights * rest_overlap(); }

}  // namespace

TEST(ActiveSet, EveryGrainOfALayerAtRestFreezesAndStaysPut) {
  const int side = 6;
  Engine e(layer_scene(true, 1, side), resting_layer(side));
  EXPECT_EQ(e.frozen_count(), 0u);  // a fresh state: every grain moves
  const auto& a = e.scene().integration.active_set;
  // At rest from the start, each grain passes rest_checks checks in a row:
  // frozen after rest_checks × check_steps steps, plus the layer's first
  // settling into its squeeze.
  const std::int64_t steps = step_until_frozen(e, 20 * a.rest_checks * a.check_steps);
  EXPECT_EQ(e.frozen_count(), e.grains().size());
  EXPECT_LE(steps, 4 * a.rest_checks * a.check_steps);
  // The first step after freezing evaluates the contacts at rest; from then on
  // every pair between frozen grains is skipped.
  e.step(1);
  const core::Checkpoint before = e.checkpoint();
  e.step(1000);
  // Frozen: not integrated, so not moved, and the forces evaluated at rest
  // (every pair between frozen grains skipped after one evaluation) repeat.
  for (std::size_t k = 0; k < e.grains().size(); ++k) {
    EXPECT_EQ(0, std::memcmp(&before.grains.position[k], &e.grains().position[k], sizeof(Vec3)));
    EXPECT_EQ(0, std::memcmp(&before.grains.force[k], &e.grains().force[k], sizeof(Vec3)));
  }
  // Each grain's weight on the floor: its resting overlap m g / k_n.
  for (std::size_t k = 0; k < e.grains().size(); ++k)
    EXPECT_NEAR(e.grains().position[k].z, kRadius - overlap_of(1.0), 1e-3 * overlap_of(1.0));
  EXPECT_TRUE(e.stability().passed);
}

TEST(ActiveSet, CertificateCountsAFrozenGrainWithinItsWakeBoundsAsBalanced) {
  // A frozen grain's unbalance is the motion freezing denies it: within the
  // wake bounds (here |F| = 0.05 m g, below wake_force and far below the
  // z k_n rest_distance R of its five contacts) the certificate counts it
  // as balanced; beyond them (twice wake_force) it counts in full, as it
  // does in full dynamics.
  const int side = 4;
  const Scene sc = layer_scene(true, 1, side);
  Engine e(sc, resting_layer(side));
  step_until_frozen(e, 20000);
  e.step(1);
  ASSERT_EQ(e.frozen_count(), e.grains().size());
  ASSERT_LT(5 * sc.integration.active_set.rest_distance * kRadius * kStiffness, 1.0);  // the bound is above 0.1 m g
  const double weight = sphere_mass() * kG;
  for (const double load : {0.05, 2.0 * sc.integration.active_set.wake_force}) {
    core::Checkpoint cp = e.checkpoint();
    cp.grains.force[5] = Vec3{load * weight, 0, 0};
    Engine with(sc, cp);
    Scene off = sc;
    off.integration.active_set.enabled = false;
    Engine without(off, cp);
    SCOPED_TRACE("load " + std::to_string(load) + " m g");
    EXPECT_NEAR(without.stability().max_force_ratio, load, 1e-9);
    if (load < sc.integration.active_set.wake_force) {
      EXPECT_LT(with.stability().max_force_ratio, 1e-3);
      EXPECT_TRUE(with.stability().passed);
    } else {
      EXPECT_NEAR(with.stability().max_force_ratio, load, 1e-9);
      EXPECT_FALSE(with.stability().passed);
    }
  }
}

TEST(ActiveSet, DroppedGrainWakesTheGrainsUnderItAndSettlesAsInFullDynamics) {
  const int side = 6;
  Engine active(layer_scene(true, 1, side), resting_layer(side));
  step_until_frozen(active, 20000);
  ASSERT_EQ(active.frozen_count(), active.grains().size());
  Engine full(layer_scene(false, 1, side), resting_layer(side));
  full.step(active.step_count());
  active.add_grain(above_hollow(side, 0.002));
  full.add_grain(above_hollow(side, 0.002));
  // Free fall of 2 mm: sqrt(2 h / g) = 20 ms, then the landing and settling.
  std::size_t fewest_frozen = active.grains().size();
  for (int c = 0; c < 100; ++c) {
    active.step(200);
    full.step(200);
    fewest_frozen = std::min(fewest_frozen, active.frozen_count());
  }
  // The four grains of the hollow took the impact: they woke.
  EXPECT_LE(fewest_frozen, active.grains().size() - 5);
  const std::size_t dropped = active.grains().size() - 1;
  // Resting in the hollow: its centre sqrt(2) R above theirs, less the
  // overlaps (each of the four carries a quarter of its weight along a
  // 45° normal), which full dynamics reproduces within the elastic response.
  const Vec3 xa = active.grains().position[dropped], xf = full.grains().position[dropped];
  EXPECT_NEAR(xa.z, kRadius + std::sqrt(2.0) * kRadius, 2e-3 * kRadius);
  EXPECT_LT(core::norm(xa - xf), 1e-4 * kRadius) << "active " << xa.z << " full " << xf.z;
  // And at rest again, frozen.
  step_until_frozen(active, 20000);
  EXPECT_EQ(active.frozen_count(), active.grains().size());
  EXPECT_TRUE(active.stability().passed);
}

TEST(ActiveSet, RemovingTheBottomGrainOfAColumnWakesTheGrainsAboveIt) {
  // Three spheres stacked on the floor, no walls but the floor: the bottom one
  // is removed, the middle one (its neighbour) wakes at once, the top one when
  // its support falls away; both land stacked on the floor.
  Scene sc;
  sc.law.kn = kStiffness;
  sc.law.friction = 0.5;
  sc.walls = {Wall::floor(0.0)};
  sc.threads = 1;
  sc.integration.active_set.enabled = true;
  std::vector<GrainSpec> g(3);
  g[0].position = {0, 0, kRadius - overlap_of(3.0)};
  g[1].position = {0, 0, g[0].position.z + 2 * kRadius - overlap_of(2.0)};
  g[2].position = {0, 0, g[1].position.z + 2 * kRadius - overlap_of(1.0)};
  Engine e(sc, g);
  step_until_frozen(e, 20000);
  ASSERT_EQ(e.frozen_count(), 3u);
  e.remove_grain(0);
  EXPECT_EQ(e.frozen_count(), 1u);  // the middle grain touched the removed one
  // A fall of 2R - δ: about 45 ms; then the landing settles.
  e.step(40000);
  const double z_mid = kRadius - overlap_of(2.0);
  const double z_top = z_mid + 2 * kRadius - overlap_of(1.0);
  // Frozen at rest means |F_net| <= rest_force m g on each grain: on springs
  // of k_n, the lower one is within (|F_mid| + |F_top|) / k_n of its balance
  // and the upper one that plus |F_top| / k_n (overlap_of(1) = m g / k_n).
  const double rf = sc.integration.active_set.rest_force;
  EXPECT_NEAR(e.grains().position[0].z, z_mid, 2 * rf * overlap_of(1.0));
  EXPECT_NEAR(e.grains().position[1].z, z_top, 3 * rf * overlap_of(1.0));
  EXPECT_EQ(e.frozen_count(), 2u);
}

TEST(ActiveSet, RestartIsBitExactAcrossFreezingAndWaking) {
  const int side = 4;
  const Scene sc = layer_scene(true, 1, side);
  const std::vector<GrainSpec> grains = layer_and_dropped_grain(side, 0.002);
  Engine whole(sc, grains);
  whole.step(12000);
  // Splits while the layer freezes, during the fall onto a frozen layer,
  // around the landing and while it settles and freezes again.
  for (const int split : {250, 777, 2500, 3333, 6001, 9000}) {
    Engine first(sc, grains);
    first.step(split);
    Engine second(sc, first.checkpoint());
    second.step(12000 - split);
    SCOPED_TRACE("split at step " + std::to_string(split));
    expect_same_bits(whole.checkpoint(), second.checkpoint());
  }
  EXPECT_EQ(whole.frozen_count(), whole.grains().size());
}

TEST(ActiveSet, TwoThreadsGiveTheSameBits) {
  // A short fall (0.3 mm: 7.8 ms, about 1050 steps) so that freezing, the
  // landing on the frozen layer and its wake-up fit in 1500 steps: a
  // two-thread run pays a barrier per parallel region, which on a shared
  // 2-core machine costs milliseconds each.
  const int side = 4;
  const std::vector<GrainSpec> grains = layer_and_dropped_grain(side, 0.0003);
  Engine one(layer_scene(true, 1, side), grains);
  Engine two(layer_scene(true, 2, side), grains);
  one.step(700);
  two.step(700);
  EXPECT_GE(one.frozen_count(), static_cast<std::size_t>(side * side));  // the layer, while the grain falls
  one.step(800);
  two.step(800);
  EXPECT_LT(one.frozen_count(), static_cast<std::size_t>(side * side));  // woken by the landing
  expect_same_bits(one.checkpoint(), two.checkpoint());
}

TEST(ActiveSet, WithTheAdaptiveStepRestartAndThreadsGiveTheSameBits) {
  const int side = 4;
  const std::vector<GrainSpec> grains = layer_and_dropped_grain(side, 0.002);
  Scene sc = layer_scene(true, 1, side);
  sc.integration.adaptive.enabled = true;
  sc.integration.adaptive.level_steps = 50;
  Engine whole(sc, grains);
  whole.step(6000);
  Engine first(sc, grains);
  first.step(3333);
  Engine second(sc, first.checkpoint());
  second.step(6000 - 3333);
  expect_same_bits(whole.checkpoint(), second.checkpoint());
  sc.threads = 2;
  Engine two(sc, grains);
  two.step(6000);
  expect_same_bits(whole.checkpoint(), two.checkpoint());
  EXPECT_GT(whole.dt(), whole.base_dt());
}

TEST(ActiveSet, TheAvalancheGuardWakesEveryGrainAndFreezesNoneWhileThePackingIsStirred) {
  // A frozen layer and a grain dropped 2 mm above it. Falling, the grain
  // alone carries a kinetic mean over the 37 grains of v^2 / (2 g R) / 37,
  // above 1e-6 once v > 2 mm/s (0.2 ms into the fall). With the guard at
  // 1e-6 the first rest check of the fall wakes the whole layer, which the
  // unguarded run keeps frozen until the grain lands 20 ms later; once the
  // packing is quiet again both freeze and agree on where the grain rests.
  const int side = 6;
  Scene guarded = layer_scene(true, 1, side);
  guarded.integration.active_set.avalanche_kinetic = 1e-6;
  Engine with(guarded, resting_layer(side));
  Engine without(layer_scene(true, 1, side), resting_layer(side));
  step_until_frozen(with, 20000);
  step_until_frozen(without, 20000);
  ASSERT_EQ(with.frozen_count(), with.grains().size());
  ASSERT_EQ(without.frozen_count(), without.grains().size());
  with.add_grain(above_hollow(side, 0.002));
  without.add_grain(above_hollow(side, 0.002));
  const std::int64_t check = guarded.integration.active_set.check_steps;
  with.step(3 * check);
  without.step(3 * check);
  const double v = std::fabs(with.grains().velocity.back().z);
  ASSERT_GT(v * v / (2 * kG * kRadius) / 37.0, 1e-6);  // stirred, by the guard's measure
  EXPECT_LT(v * v / (2 * kG * kRadius) / 37.0, 1e-2);  // and not yet landed
  EXPECT_EQ(with.frozen_count(), 0u);
  EXPECT_EQ(without.frozen_count(), static_cast<std::size_t>(side * side));
  // The serial sum behind the guard: a second thread gives the same bits.
  Scene two = guarded;
  two.threads = 2;
  Engine with2(two, with.checkpoint());
  Engine with1(guarded, with.checkpoint());
  with1.step(6000);
  with2.step(6000);
  expect_same_bits(with1.checkpoint(), with2.checkpoint());
  // Quiet again: freezing resumes, and the grain rests where the unguarded
  // run (which matches full dynamics to 1e-4 R, the test above) puts it.
  step_until_frozen(with, 40000);
  step_until_frozen(without, 40000);
  EXPECT_EQ(with.frozen_count(), with.grains().size());
  EXPECT_EQ(without.frozen_count(), without.grains().size());
  EXPECT_LT(core::norm(with.grains().position.back() - without.grains().position.back()), 1e-4 * kRadius);
  EXPECT_TRUE(with.stability().passed);
}

TEST(ActiveSet, ARemovalWakesTheGrainsWithinItsWakeRadius) {
  // A frozen layer on a square lattice of spacing 2R: a grain's four lateral
  // neighbours touch it (2R), the four diagonal ones do not (2.83R), the next
  // ring is at 4R. Removing it wakes the four it touched; with
  // removal_wake_radii = 3 the four diagonal ones too, and no more.
  const int side = 6;
  for (const double radii : {0.0, 3.0}) {
    Scene sc = layer_scene(true, 1, side);
    sc.integration.active_set.removal_wake_radii = radii;
    Engine e(sc, resting_layer(side));
    step_until_frozen(e, 20000);
    ASSERT_EQ(e.frozen_count(), e.grains().size());
    e.remove_grain(e.grains().id[side * (side / 2) + side / 2]);
    SCOPED_TRACE("removal_wake_radii " + std::to_string(radii));
    EXPECT_EQ(e.grains().size() - e.frozen_count(), radii > 0 ? 8u : 4u);
  }
}

TEST(ActiveSet, ThresholdsOutOfRangeAreRejected) {
  Scene sc = layer_scene(true, 1, 2);
  sc.integration.active_set.wake_force = 0.5 * sc.integration.active_set.rest_force;
  EXPECT_THROW(Engine(sc, resting_layer(2)), core::Error);
  sc = layer_scene(true, 1, 2);
  sc.integration.active_set.check_steps = 0;
  EXPECT_THROW(Engine(sc, resting_layer(2)), core::Error);
  sc = layer_scene(true, 1, 2);
  sc.integration.active_set.avalanche_kinetic = -1e-6;
  EXPECT_THROW(Engine(sc, resting_layer(2)), core::Error);
  sc = layer_scene(true, 1, 2);
  sc.integration.active_set.removal_wake_radii = -1.0;
  EXPECT_THROW(Engine(sc, resting_layer(2)), core::Error);
}

TEST(ActiveSet, MotionSlowerThanTheRestDriftIsStopped) {
  // Where the active set fails by construction: a grain that moves by less
  // than rest_distance R over rest_checks × check_steps steps while balanced
  // is frozen and stops, where full dynamics lets it go on. Here a lone
  // sphere sliding on a frictionless floor at a tenth of that drift rate.
  Scene sc;
  sc.law.kn = kStiffness;
  sc.law.friction = 0.0;
  sc.walls = {Wall::floor(0.0)};
  sc.threads = 1;
  sc.integration.active_set.enabled = true;
  Engine probe(sc, {GrainSpec{}});
  const auto& a = sc.integration.active_set;
  const double period = static_cast<double>(a.rest_checks * a.check_steps) * probe.base_dt();
  const double speed = 0.1 * a.rest_distance * kRadius / period;
  GrainSpec s;
  s.position = {0, 0, kRadius - overlap_of(1.0)};
  s.velocity = {speed, 0, 0};
  Engine active(sc, {s});
  sc.integration.active_set.enabled = false;
  Engine full(sc, {s});
  const std::int64_t n = 20 * a.rest_checks * a.check_steps;
  active.step(n);
  full.step(n);
  EXPECT_EQ(active.frozen_count(), 1u);
  // Full dynamics: it slides on, x = v t. Frozen: it stopped within the
  // first few rest periods, so it lags by most of that.
  const double t = static_cast<double>(n) * full.base_dt();
  EXPECT_NEAR(full.grains().position[0].x, speed * t, 1e-3 * speed * t);
  EXPECT_LT(active.grains().position[0].x, 0.5 * speed * t);
}

}  // namespace jamlab::validation
