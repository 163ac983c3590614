// Removing a grain: its contacts go, the others keep their springs, forces
// are refreshed at the same instant, ids are never reused.
#include <gtest/gtest.h>

#include "core/engine.hpp"

using namespace jamlab::core;

namespace {
/// Three spheres in a frictionless row, pressed together (no springs, no
/// history): the force state is a pure function of positions.
std::vector<GrainSpec> row() {
  std::vector<GrainSpec> g(3);
  for (int k = 0; k < 3; ++k) g[k].position = {0.0099 * k, 0, 0};
  return g;
}
Scene still() {
  Scene sc;
  sc.gravity = {0, 0, 0};
  sc.law.friction = 0.0;
  return sc;
}
}  // namespace

TEST(AddRemove, RemovalRefreshesForcesLikeAFreshEngine) {
  Engine e(still(), row());
  // The middle grain carries two opposite contacts: net force zero.
  EXPECT_NEAR(e.grains().force[1].x, 0.0, 1e-12);
  const double overlap = 0.0001;
  EXPECT_NEAR(e.grains().force[0].x, -still().law.kn * overlap, 1e-9);
  e.remove_grain(1);
  ASSERT_EQ(e.grains().size(), 2u);
  EXPECT_EQ(e.grains().id[0], 0u);
  EXPECT_EQ(e.grains().id[1], 2u);
  // Outer grains no longer touch: zero force.
  EXPECT_EQ(e.grains().force[0].x, 0.0);
  EXPECT_EQ(e.grains().force[1].x, 0.0);
  EXPECT_EQ(e.contacts().size(), 0u);
  EXPECT_FALSE(e.index_of(1).has_value());
  EXPECT_EQ(*e.index_of(2), 1u);
}

TEST(AddRemove, IdsAreNeverReused) {
  Engine e(still(), row());
  e.remove_grain(2);
  GrainSpec g;
  g.position = {0.05, 0, 0};
  const GrainId id = e.add_grain(g);
  EXPECT_EQ(id, 3u);
  EXPECT_EQ(e.grains().id.back(), 3u);
  EXPECT_THROW(e.remove_grain(2), Error);
}

TEST(AddRemove, SpringsOfOtherContactsSurviveARemoval) {
  // Grain 1 slides on grain 0 (building a spring); grain 2 is far away.
  Scene sc = still();
  sc.law.friction = 10.0;
  std::vector<GrainSpec> g(3);
  g[0].position = {0, 0, 0};
  g[1].position = {0.0099, 0, 0};
  g[1].velocity = {0, 0.01, 0};
  g[2].position = {0.05, 0, 0};
  Engine e(sc, g);
  e.step(5);
  const auto before = e.checkpoint().pair_springs;
  ASSERT_EQ(before.size(), 1u);
  e.remove_grain(2);
  const auto after = e.checkpoint().pair_springs;
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0], before[0]);
}
