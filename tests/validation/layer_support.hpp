#pragma once
/// \file layer_support.hpp
/// A periodic layer of spheres resting on the floor, and a grain dropped on
/// it: the scenes of the adaptive-step and active-set tests, and their
/// bit-for-bit comparison of two checkpoints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "core/checkpoint.hpp"
#include "core/engine.hpp"
#include "validation_support.hpp"

namespace jamlab::validation {

/// Equilibrium overlap of one grain resting on the floor: m g / k_n.
inline double rest_overlap() { return sphere_mass() * kG / kStiffness; }

/// Lateral overlap of neighbours in the layer [m]: a slight squeeze, so they
/// touch (a contact needs δ > 0) with a small force.
inline constexpr double kSqueeze = 1e-6;

/// Spacing of the layer's lattice [m].
inline constexpr double kSpacing = 2.0 * kRadius - kSqueeze;

/// A square layer of `side` × `side` spheres resting on the floor, squeezed
/// against their four neighbours in an x–y periodic box of the same size
/// (layer_periodicity): at rest, five contacts a grain.
inline std::vector<GrainSpec> resting_layer(int side) {
  std::vector<GrainSpec> g;
  for (int a = 0; a < side; ++a)
    for (int b = 0; b < side; ++b) {
      GrainSpec s;
      s.position = {kSpacing * a, kSpacing * b, kRadius - rest_overlap()};
      g.push_back(s);
    }
  return g;
}

/// A grain at rest `gap` above the hollow of four grains near the layer's middle.
inline GrainSpec above_hollow(int side, double gap) {
  GrainSpec d;
  const double c = kSpacing * (side / 2 - 0.5);
  // In a hollow of four touching spheres the centre sits sqrt(2) R above theirs.
  d.position = {c, c, kRadius + std::sqrt(2.0) * kRadius + gap};
  return d;
}

/// The layer with one more grain held `gap` above a hollow of its middle,
/// at rest: it falls, lands and settles.
inline std::vector<GrainSpec> layer_and_dropped_grain(int side, double gap) {
  std::vector<GrainSpec> g = resting_layer(side);
  g.push_back(above_hollow(side, gap));
  return g;
}

/// The x–y periodic box of a layer of `side` spacings.
inline core::Periodicity layer_periodicity(int side) {
  return {true, true, -0.5 * kSpacing, (side - 0.5) * kSpacing, -0.5 * kSpacing, (side - 0.5) * kSpacing};
}

/// A floor and the x–y periodic box of `side` spacings, μ = 0.5, the
/// parallel passes even for a small scene; the active set on or off.
inline Scene layer_scene(bool active, int threads, int side) {
  Scene sc;
  sc.law.kn = kStiffness;
  sc.law.friction = 0.5;
  sc.walls = {Wall::floor(0.0)};
  sc.periodic = layer_periodicity(side);
  sc.threads = threads;
  sc.parallel_min_grains = 1;
  sc.integration.active_set.enabled = active;
  return sc;
}

/// Step in chunks of 100 until every grain is frozen or `limit` steps; the steps taken.
inline std::int64_t step_until_frozen(core::Engine& e, std::int64_t limit) {
  std::int64_t taken = 0;
  while (taken < limit && e.frozen_count() < e.grains().size()) {
    e.step(100);
    taken += 100;
  }
  return taken;
}

/// The same scene with the adaptive step on (level_steps 50) and no active set.
inline Scene adaptive_scene(int threads, int side) {
  Scene sc = layer_scene(false, threads, side);
  sc.integration.adaptive.enabled = true;
  sc.integration.adaptive.level_steps = 50;
  return sc;
}

/// Bitwise equality of two checkpoints: grain arrays, step, time, dt, the
/// adaptive step's base, the active set's state, the springs, orientations
/// and warm starts.
inline void expect_same_bits(const core::Checkpoint& a, const core::Checkpoint& b) {
  ASSERT_EQ(a.grains.size(), b.grains.size());
  for (std::size_t k = 0; k < a.grains.size(); ++k) {
    EXPECT_EQ(0, std::memcmp(&a.grains.position[k], &b.grains.position[k], sizeof(Vec3))) << "grain " << k;
    EXPECT_EQ(0, std::memcmp(&a.grains.velocity[k], &b.grains.velocity[k], sizeof(Vec3))) << "grain " << k;
    EXPECT_EQ(0, std::memcmp(&a.grains.angular_velocity[k], &b.grains.angular_velocity[k], sizeof(Vec3)));
    EXPECT_EQ(0, std::memcmp(&a.grains.force[k], &b.grains.force[k], sizeof(Vec3))) << "grain " << k;
    EXPECT_EQ(0, std::memcmp(&a.grains.torque[k], &b.grains.torque[k], sizeof(Vec3))) << "grain " << k;
  }
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.dt, b.dt);
  EXPECT_EQ(a.base_dt, b.base_dt);
  EXPECT_EQ(a.activity, b.activity);
  ASSERT_EQ(a.rest_anchor.size(), b.rest_anchor.size());
  for (std::size_t k = 0; k < a.rest_anchor.size(); ++k)
    EXPECT_EQ(0, std::memcmp(&a.rest_anchor[k], &b.rest_anchor[k], sizeof(Vec3))) << "anchor " << k;
  ASSERT_EQ(a.rest_orientation.size(), b.rest_orientation.size());
  for (std::size_t k = 0; k < a.rest_orientation.size(); ++k)
    EXPECT_EQ(0, std::memcmp(&a.rest_orientation[k], &b.rest_orientation[k], sizeof(core::Quat))) << "turn anchor " << k;
  EXPECT_EQ(a.pair_springs, b.pair_springs);
  EXPECT_EQ(a.wall_springs, b.wall_springs);
  // Orientations and the narrow phase's warm starts (shaped grains; spheres
  // keep the identity and carry none).
  for (std::size_t k = 0; k < a.grains.size(); ++k)
    EXPECT_EQ(0, std::memcmp(&a.grains.orientation[k], &b.grains.orientation[k], sizeof(core::Quat))) << "grain " << k;
  ASSERT_EQ(a.pair_warm.size(), b.pair_warm.size());
  for (std::size_t q = 0; q < a.pair_warm.size(); ++q) {
    EXPECT_EQ(a.pair_warm[q].id_a, b.pair_warm[q].id_a);
    EXPECT_EQ(a.pair_warm[q].id_b, b.pair_warm[q].id_b);
    EXPECT_EQ(0, std::memcmp(&a.pair_warm[q].normal, &b.pair_warm[q].normal, sizeof(Vec3))) << "pair warm " << q;
  }
  ASSERT_EQ(a.wall_warm.size(), b.wall_warm.size());
  for (std::size_t q = 0; q < a.wall_warm.size(); ++q)
    EXPECT_EQ(0, std::memcmp(&a.wall_warm[q].normal, &b.wall_warm[q].normal, sizeof(Vec3))) << "wall warm " << q;
}

}  // namespace jamlab::validation
