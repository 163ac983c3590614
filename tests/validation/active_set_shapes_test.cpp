/// \file active_set_shapes_test.cpp
/// The active set with superellipsoids (docs/physics.md "The active set"):
/// a layer of oblate ellipsoids at rest freezes; a frozen layer whose
/// settled pairs are skipped gives the bits of one that evaluates them; a
/// lone frozen grain holds its force at rest; an ellipsoid dropped tilted
/// onto a frozen layer wakes the grains it lands on and comes to rest near
/// where full dynamics puts it; restart, a second thread and the adaptive
/// step give the same bits.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/engine.hpp"
#include "layer_support.hpp"
#include "validation_support.hpp"

namespace jamlab::validation {
namespace {

/// Oblate ellipsoids, round in x–y with the sphere's radius (so the layer's
/// lateral contacts are the sphere layer's) and 0.8 R high.
constexpr double kHalfHeight = 0.8 * kRadius;

/// The layer of layer_support.hpp with every grain an upright oblate ellipsoid.
std::vector<GrainSpec> ellipsoid_layer(int side) {
  std::vector<GrainSpec> g = resting_layer(side);
  // Its weight on one contact of k_n: the ellipsoid's mass is 0.8 of the sphere's.
  const double overlap = 0.8 * rest_overlap();
  for (GrainSpec& s : g) {
    s.semi_axes = {kRadius, kRadius, kHalfHeight};
    s.position.z = kHalfHeight - overlap;
  }
  return g;
}

/// The layer and one more ellipsoid `gap` above the hollow of four near its
/// middle, tilted by 0.4 rad about x, so it lands off-centre and turns.
std::vector<GrainSpec> ellipsoid_layer_and_dropped(int side, double gap) {
  std::vector<GrainSpec> g = ellipsoid_layer(side);
  GrainSpec d = above_hollow(side, gap);
  d.semi_axes = {kRadius, kRadius, kHalfHeight};
  d.orientation = core::axis_angle(Vec3{1, 0, 0}, 0.4);
  g.push_back(d);
  return g;
}

}  // namespace

TEST(ActiveSetShapes, AnEllipsoidLayerAtRestFreezesAtItsRestHeightAndIsCertified) {
  const int side = 4;
  Engine e(layer_scene(true, 1, side), ellipsoid_layer(side));
  const std::int64_t took = step_until_frozen(e, 20000);
  ASSERT_EQ(e.frozen_count(), e.grains().size());
  EXPECT_LE(took, 1000);  // it starts at its rest overlaps: rest_checks x check_steps
  // The rest height of an upright ellipsoid: c less its weight's overlap on the floor.
  for (std::size_t k = 0; k < e.grains().size(); ++k)
    EXPECT_NEAR(e.grains().position[k].z, kHalfHeight - 0.8 * rest_overlap(), 0.05 * rest_overlap());
  EXPECT_TRUE(e.stability().passed);
}

TEST(ActiveSetShapes, SkippingSettledPairsGivesWhatEvaluatingThemGives) {
  // Flat triaxial ellipsoids (1.2 R, R, 0.8 R): squeezed tip to tip along x,
  // 0.1 R apart along y, where their bounding spheres (1.2 R) still overlap,
  // so the layer has touching pairs, open pairs that the gap proof keeps
  // apart, and floor contacts. Frozen and settled, its pairs are skipped; a
  // restored engine has no settled pair and evaluates every one at rest.
  // Stepped on, both must hold the same bits: the skip is exact.
  const int side = 4;
  const double sx = 2.4 * kRadius - kSqueeze, sy = 2.1 * kRadius;
  std::vector<GrainSpec> g;
  const double overlap = 0.96 * rest_overlap();  // mass 1.2 x 0.8 of the sphere's
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j) {
      GrainSpec s;
      s.semi_axes = {1.2 * kRadius, kRadius, kHalfHeight};
      s.position = {sx * i, sy * j, kHalfHeight - overlap};
      g.push_back(s);
    }
  Scene sc = layer_scene(true, 1, side);
  sc.periodic = {true, true, -0.5 * sx, (side - 0.5) * sx, -0.5 * sy, (side - 0.5) * sy};
  Engine e(sc, g);
  step_until_frozen(e, 20000);
  ASSERT_EQ(e.frozen_count(), e.grains().size());
  e.step(1);  // the last grains' pairs evaluated at rest and settled
  Engine restored(sc, e.checkpoint());
  ASSERT_EQ(restored.frozen_count(), restored.grains().size());
  e.step(300);
  restored.step(300);
  expect_same_bits(e.checkpoint(), restored.checkpoint());
  EXPECT_FALSE(e.checkpoint().pair_warm.empty());  // touching shaped pairs were there to skip
  // Grains touch along x only: two pair contacts and the floor each.
  const auto d = e.diagnostics();
  EXPECT_EQ(d.contacts - d.wall_contacts, side * side);
  EXPECT_EQ(d.wall_contacts, side * side);
}

TEST(ActiveSetShapes, AFrozenGrainWithoutPairsHoldsItsForceAtRest) {
  // A lone upright ellipsoid dropped 0.1 mm onto the floor: it freezes at
  // the end of a moving step, whose forces still hold its floor dashpot's
  // term. Frozen, its force must be the one at rest, k_n δ - m g with
  // δ = c - z (an upright ellipsoid's depth on a plane, exact), whatever
  // the neighbour list holds: here it holds no pair at all.
  Scene sc;
  sc.law.kn = kStiffness;
  sc.law.friction = 0.5;
  sc.walls = {Wall::floor(0.0)};
  sc.threads = 1;
  sc.integration.active_set.enabled = true;
  GrainSpec g;
  g.semi_axes = {kRadius, kRadius, kHalfHeight};
  g.position = {0, 0, kHalfHeight + 1e-4};
  Engine e(sc, {g});
  step_until_frozen(e, 40000);
  ASSERT_EQ(e.frozen_count(), 1u);
  e.step(2);
  const double mg = e.grains().mass[0] * kG;
  const double expected = kStiffness * (kHalfHeight - e.grains().position[0].z) - mg;
  EXPECT_NEAR(e.grains().force[0].z, expected, 1e-12 * mg);
  EXPECT_EQ(e.grains().force[0].x, 0.0);
  EXPECT_EQ(e.grains().force[0].y, 0.0);
}

TEST(ActiveSetShapes, DroppedEllipsoidWakesTheLayerAndSettlesAsInFullDynamics) {
  const int side = 4;
  const std::vector<GrainSpec> layer = ellipsoid_layer(side);
  Engine active(layer_scene(true, 1, side), layer);
  step_until_frozen(active, 20000);
  ASSERT_EQ(active.frozen_count(), active.grains().size());
  Engine full(layer_scene(false, 1, side), layer);
  full.step(active.step_count());
  const std::vector<GrainSpec> with_drop = ellipsoid_layer_and_dropped(side, 0.002);
  active.add_grain(with_drop.back());
  full.add_grain(with_drop.back());
  std::size_t fewest_frozen = active.grains().size();
  for (int c = 0; c < 150; ++c) {
    active.step(200);
    full.step(200);
    fewest_frozen = std::min(fewest_frozen, active.frozen_count());
  }
  // The grains it landed on woke (the dropped one moved all along).
  EXPECT_LE(fewest_frozen, active.grains().size() - 3);
  // At rest again, frozen, and full dynamics run for as long.
  full.step(step_until_frozen(active, 60000));
  ASSERT_EQ(active.frozen_count(), active.grains().size());
  const std::size_t dropped = active.grains().size() - 1;
  const Vec3 xa = active.grains().position[dropped], xf = full.grains().position[dropped];
  // It landed on the layer: above the layer's tops, below its starting height.
  EXPECT_GT(xa.z, 2.0 * kHalfHeight);
  EXPECT_LT(xa.z, with_drop.back().position.z - 0.001);
  // Full dynamics is the reference. This is the active set's named weak
  // case, a grain rocking on frozen neighbours: they hold still until its
  // load on them passes the wake bounds, so it rocks on a stiffer support
  // and stops elsewhere. Measured 1.8e-4 R and 6.1e-4 rad apart, where a
  // second full run with μ + 1e-6 ends 2.6e-8 R from the first (not a
  // chaotic scene: the gap is the lever's, docs/physics.md).
  EXPECT_LT(core::norm(xa - xf), 1e-3 * kRadius) << "active " << xa.z << " full " << xf.z;
  const core::Quat qa = active.grains().orientation[dropped], qf = full.grains().orientation[dropped];
  const double dq = std::fabs(qa.w * qf.w + qa.x * qf.x + qa.y * qf.y + qa.z * qf.z);
  EXPECT_GT(dq, std::cos(0.5 * 2e-3)) << "orientations part by more than 2e-3 rad";
  EXPECT_TRUE(active.stability().passed);
}

TEST(ActiveSetShapes, RestartThreadsAndTheAdaptiveStepGiveTheSameBits) {
  const int side = 4;
  const std::vector<GrainSpec> grains = ellipsoid_layer_and_dropped(side, 0.0005);
  for (const bool adaptive : {false, true}) {
    SCOPED_TRACE(adaptive ? "adaptive step" : "fixed step");
    Scene sc = layer_scene(true, 1, side);
    sc.integration.adaptive.enabled = adaptive;
    Engine whole(sc, grains);
    whole.step(12000);
    // The layer froze again while the dropped grain still rocks (about
    // 11000 steps with the fixed step): both kinds of grain at the end.
    EXPECT_GT(whole.frozen_count(), 0u);
    EXPECT_LT(whole.frozen_count(), whole.grains().size());
    // Splits while the layer freezes, during the fall, around the landing
    // (which wakes the whole layer through its lateral contacts) and while
    // the layer freezes again.
    for (const int split : {250, 2777, 4900, 11100}) {
      SCOPED_TRACE("split at step " + std::to_string(split));
      Engine first(sc, grains);
      first.step(split);
      Engine second(sc, first.checkpoint());
      second.step(12000 - split);
      expect_same_bits(whole.checkpoint(), second.checkpoint());
    }
    sc.threads = 2;
    Engine two(sc, grains);
    two.step(12000);
    expect_same_bits(whole.checkpoint(), two.checkpoint());
  }
}

}  // namespace jamlab::validation

namespace jamlab::validation {

TEST(ActiveSetShapes, WithNothingFrozenTheActivePassesGiveFullDynamicsBits) {
  // The active set's passes over a list of every grain and every pair must
  // be the full passes: needing a million rest checks, no grain freezes, so a
  // tilted ellipsoid falling onto a layer, landing and rocking gives the
  // bits of full dynamics, step for step.
  const int side = 4;
  Scene on = layer_scene(true, 1, side);
  on.integration.active_set.rest_checks = 1'000'000;
  Engine active(on, ellipsoid_layer_and_dropped(side, 0.002));
  Engine full(layer_scene(false, 1, side), ellipsoid_layer_and_dropped(side, 0.002));
  for (int c = 0; c < 40; ++c) {
    active.step(200);
    full.step(200);
    ASSERT_EQ(active.frozen_count(), 0u);
    const auto& a = active.grains();
    const auto& f = full.grains();
    for (std::size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(0, std::memcmp(&a.position[k], &f.position[k], sizeof(Vec3))) << "grain " << k << " chunk " << c;
      ASSERT_EQ(0, std::memcmp(&a.velocity[k], &f.velocity[k], sizeof(Vec3))) << "grain " << k << " chunk " << c;
      ASSERT_EQ(0, std::memcmp(&a.angular_velocity[k], &f.angular_velocity[k], sizeof(Vec3))) << "grain " << k;
      ASSERT_EQ(0, std::memcmp(&a.orientation[k], &f.orientation[k], sizeof(a.orientation[k]))) << "grain " << k;
    }
  }
}

}  // namespace jamlab::validation

namespace jamlab::validation {

/// A lone grain in free space (no gravity, no walls) spinning about its body
/// x axis at R|ω| = rest_speed / 2, with the active set on and rest_distance
/// set `bound_factor` times the turn θ₄ = |ω| · 400 dt it makes by the fourth
/// rest check (check_steps 100, rest_checks 4); returns whether it froze
/// within 4000 steps. Force and torque are exactly zero and the speed bound
/// holds, so only the turn bound can keep it moving.
static bool spinning_grain_freezes(bool ellipsoid, bool rest_rotation, double bound_factor) {
  Scene sc;
  sc.law.kn = kStiffness;
  sc.gravity = Vec3{0, 0, 0};
  sc.walls = {};
  sc.parallel_min_grains = 1;
  sc.integration.active_set.enabled = true;
  sc.integration.active_set.rest_rotation = rest_rotation;
  sc.integration.active_set.check_steps = 100;  // θ₄ below assumes these
  sc.integration.active_set.rest_checks = 4;
  sc.integration.adaptive.enabled = false;
  GrainSpec g;
  g.radius = kRadius;
  // Triaxial, so a turn about x moves its surface.
  if (ellipsoid) g.semi_axes = {kRadius, 0.8 * kRadius, 0.6 * kRadius};
  const double omega = 0.5 * sc.integration.active_set.rest_speed / kRadius;
  g.angular_velocity = Vec3{omega, 0, 0};
  // dt from the scene alone (the grain's mass and k_n): a throwaway engine.
  const double dt = Engine(sc, std::vector<GrainSpec>{g}).dt();
  sc.integration.active_set.rest_distance = bound_factor * omega * 400.0 * dt;
  Engine e(sc, std::vector<GrainSpec>{g});
  for (int c = 0; c < 40 && e.frozen_count() == 0; ++c) e.step(100);
  return e.frozen_count() == 1;
}

TEST(ActiveSetShapes, TurnAnchorsFollowAddedAndRemovedGrainsAndRestartExactly) {
  // A frozen sphere layer has no orientations to track; the first ellipsoid
  // added starts the record for every grain, a removal drops its entry,
  // and a restart from the checkpoint continues bit for bit.
  const int side = 4;
  const Scene sc = layer_scene(true, 1, side);
  Engine e(sc, resting_layer(side));
  step_until_frozen(e, 20000);
  ASSERT_EQ(e.frozen_count(), e.grains().size());
  EXPECT_TRUE(e.checkpoint().rest_orientation.empty());
  GrainSpec d = above_hollow(side, 0.0005);
  d.semi_axes = {kRadius, kRadius, kHalfHeight};
  d.orientation = core::axis_angle(Vec3{1, 0, 0}, 0.4);
  e.add_grain(d);
  ASSERT_EQ(e.checkpoint().rest_orientation.size(), e.grains().size());
  e.step(3000);  // it falls and lands, waking the layer
  e.remove_grain(e.grains().id[0]);
  ASSERT_EQ(e.checkpoint().rest_orientation.size(), e.grains().size());
  Engine restored(sc, e.checkpoint());
  e.step(3000);
  restored.step(3000);
  expect_same_bits(e.checkpoint(), restored.checkpoint());
}

TEST(ActiveSetShapes, AGrainTurningFurtherThanTheRestDistanceDoesNotFreeze) {
  // The turn bound is the drift bound in radians: just above θ₄ the
  // spinning ellipsoid freezes at the fourth check, just below it never does
  // (each run of checks restarts at the fourth), unless the bound is off.
  EXPECT_TRUE(spinning_grain_freezes(true, true, 1.02));
  EXPECT_FALSE(spinning_grain_freezes(true, true, 0.98));
  EXPECT_TRUE(spinning_grain_freezes(true, false, 0.98));
  // A sphere's orientation is not integrated: its spin is bounded by rest_speed only.
  EXPECT_TRUE(spinning_grain_freezes(false, true, 0.98));
}

}  // namespace jamlab::validation
