// The time step travels with the checkpoint; an explicit scene dt overrides it.
#include <gtest/gtest.h>

#include "core/engine.hpp"

using namespace jamlab::core;

namespace {
std::vector<GrainSpec> two_grains() {
  std::vector<GrainSpec> g(2);
  g[0].position = {0, 0, 0.005};
  g[1].position = {0.02, 0, 0.005};
  g[1].radius = 0.004;  // lighter: sets the contact time while present
  return g;
}
}  // namespace

TEST(RestoreDt, CheckpointKeepsItsStepAfterTheLightestGrainGoes) {
  Scene sc;
  sc.walls = {Wall::floor(0.0)};
  Engine e(sc, two_grains());
  const double dt0 = e.dt();
  e.remove_grain(1);  // the lightest grain: a fresh engine would pick a longer dt
  const Checkpoint cp = e.checkpoint();
  Engine fresh(sc, std::vector<GrainSpec>{two_grains()[0]});
  EXPECT_GT(fresh.dt(), dt0);  // the independent expectation: t_c grows with the mass
  Engine restored(sc, cp);
  EXPECT_EQ(restored.dt(), dt0);
}

TEST(RestoreDt, ExplicitSceneStepOverridesTheCheckpoint) {
  Scene sc;
  sc.walls = {Wall::floor(0.0)};
  Engine e(sc, two_grains());
  Scene explicit_dt = sc;
  explicit_dt.integration.dt = 0.5 * e.dt();
  Engine restored(explicit_dt, e.checkpoint());
  EXPECT_EQ(restored.dt(), 0.5 * e.dt());
  explicit_dt.integration.dt = 10.0 * e.limits().stability_limit;  // refused like any dt above the limit
  EXPECT_THROW(Engine(explicit_dt, e.checkpoint()), Error);
}
