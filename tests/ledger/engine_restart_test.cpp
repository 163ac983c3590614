// A real engine state through the ledger: restored in a fresh engine it
// continues bit for bit (determinism rule 5), and replay reproduces a step.
#include <gtest/gtest.h>

#include "core/engine.hpp"
#include "experiments/protocols/sedimentation.hpp"
#include "ledger/ledger.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

struct Scene {
  experiments::SedimentationSpec spec;
  core::Scene scene;
  Scene() {
    spec.grains = 120;
    spec.container_radius = 0.03;
    spec.seed = 11;
    core::Scene base;
    base.law.friction = 0.5;
    base.threads = 1;
    scene = experiments::cylinder_scene(spec, base);
  }
};

/// The same cylinder with 60 prolate superellipsoids (m = 2.5).
Scene shaped_scene() {
  Scene s;
  s.spec.grains = 60;
  s.spec.semi_axes = {0.0035, 0.0035, 0.005};
  s.spec.exponent = 2.5;
  return s;
}

TEST(EngineRestart, RestoredStateContinuesBitForBit) {
  TempDir tmp;
  const Scene s;
  core::Engine engine(s.scene, experiments::insertion_lattice(s.spec));
  engine.step(3000);  // grains falling and colliding: springs exist
  const auto cp = engine.checkpoint();
  ASSERT_FALSE(cp.pair_springs.empty() && cp.wall_springs.empty()) << "want tangential springs in the state";
  auto led = Ledger::create(tmp / "e.ledger", sample_config(), Provenance::current(1), cp, sample_record(0));
  const auto back = led.read_state(0);
  EXPECT_EQ(first_difference(cp, back), "");

  core::Engine restored(s.scene, back);
  engine.step(500);
  restored.step(500);
  EXPECT_EQ(first_difference(engine.checkpoint(), restored.checkpoint()), "")
      << "a checkpoint restored from the ledger must continue exactly";

  // Step 1 = the engine after 500 more steps; replaying it from step 0 gives the same bits.
  led.append(engine.checkpoint(), sample_record(1));
  const auto start = led.replay_start(1);
  auto replay = std::make_unique<core::Engine>(s.scene, start.parent_state);
  replay->step(500);
  EXPECT_EQ(led.check_replay(1, replay->checkpoint()), "");
}

TEST(EngineRestart, CheckpointLayoutIsTheOneTheLedgerStores) {
  // The ledger writes every member of core::Checkpoint and GrainState. If
  // core grows a member, this fails: extend ledger/step_file.cpp (and the
  // canonical bytes in ledger/state_hash.cpp) before the new member is lost
  // on restart.
  EXPECT_EQ(sizeof(core::GrainState), 16 * sizeof(std::vector<double>));
  EXPECT_EQ(sizeof(core::Checkpoint), sizeof(core::GrainState) + 7 * sizeof(std::vector<double>) + 5 * 8);
  EXPECT_EQ(sizeof(core::PairSpring), 16 + sizeof(core::Vec3));
  EXPECT_EQ(sizeof(core::WallSpring), 16 + sizeof(core::Vec3));
}

TEST(EngineRestart, GrownAdaptiveStepContinuesBitForBit) {
  // The adaptive step's state (dt grown above its base) goes through the
  // ledger: base_dt is written, read and hashed, and the restored engine
  // continues at the grown step exactly.
  TempDir tmp;
  Scene s;
  s.scene.integration.adaptive.enabled = true;
  s.scene.integration.adaptive.quiet_speed = 100.0;  // every step quiet: dt grows while grains fall
  s.scene.integration.adaptive.level_steps = 100;
  core::Engine engine(s.scene, experiments::insertion_lattice(s.spec));
  engine.step(3000);
  const auto cp = engine.checkpoint();
  ASSERT_GT(cp.base_dt, 0.0);
  ASSERT_GT(cp.dt, cp.base_dt);
  auto led = Ledger::create(tmp / "e.ledger", sample_config(), Provenance::current(1), cp, sample_record(0));
  const auto back = led.read_state(0);
  EXPECT_EQ(back.base_dt, cp.base_dt);
  EXPECT_EQ(first_difference(cp, back), "");
  EXPECT_EQ(state_hash(cp).hex(), state_hash(back).hex());
  core::Checkpoint base_only = cp;
  base_only.base_dt = 0.0;  // the same state without its base: a different state
  EXPECT_NE(state_hash(cp).hex(), state_hash(base_only).hex());
  core::Engine restored(s.scene, back);
  EXPECT_EQ(restored.dt(), cp.dt);
  engine.step(700);
  restored.step(700);
  EXPECT_EQ(first_difference(engine.checkpoint(), restored.checkpoint()), "");
}

TEST(EngineRestart, ActiveSetStateContinuesBitForBit) {
  // The active set's state (which grains are frozen, their runs of rest
  // checks and where those began) goes through the ledger: written, read and
  // hashed, and the restored engine continues exactly.
  TempDir tmp;
  Scene s;
  s.scene.integration.active_set.enabled = true;
  core::Engine engine(s.scene, experiments::insertion_lattice(s.spec));
  for (int c = 0; c < 300 && engine.frozen_count() < 10; ++c) engine.step(1000);
  ASSERT_GE(engine.frozen_count(), 10u) << "want frozen grains in the state";
  ASSERT_LT(engine.frozen_count(), engine.grains().size()) << "want moving grains too";
  const auto cp = engine.checkpoint();
  auto led = Ledger::create(tmp / "e.ledger", sample_config(), Provenance::current(1), cp, sample_record(0));
  const auto back = led.read_state(0);
  EXPECT_EQ(back.activity, cp.activity);
  EXPECT_EQ(first_difference(cp, back), "");
  EXPECT_EQ(state_hash(cp).hex(), state_hash(back).hex());
  core::Checkpoint without = cp;
  without.activity.clear();  // the same grains without the active set's state: a different state
  without.rest_anchor.clear();
  EXPECT_NE(state_hash(cp).hex(), state_hash(without).hex());
  core::Engine restored(s.scene, back);
  EXPECT_EQ(restored.frozen_count(), engine.frozen_count());
  engine.step(2000);
  restored.step(2000);
  EXPECT_EQ(first_difference(engine.checkpoint(), restored.checkpoint()), "");
}

TEST(EngineRestart, EllipsoidStateContinuesBitForBit) {
  // Shapes, orientations and the narrow phase's warm starts go through the
  // ledger: a restored superellipsoid packing continues exactly.
  TempDir tmp;
  Scene s = shaped_scene();
  core::Engine engine(s.scene, experiments::insertion_lattice(s.spec));
  engine.step(30000);  // grains landed on each other: touching shaped contacts exist
  const auto cp = engine.checkpoint();
  ASSERT_TRUE(cp.grains.has_shapes());
  ASSERT_FALSE(cp.pair_warm.empty()) << "want narrow-phase warm starts in the state";
  auto led = Ledger::create(tmp / "e.ledger", sample_config(), Provenance::current(1), cp, sample_record(0));
  const auto back = led.read_state(0);
  EXPECT_EQ(first_difference(cp, back), "");
  EXPECT_EQ(state_hash(cp).hex(), state_hash(back).hex());

  core::Engine restored(s.scene, back);
  engine.step(2000);
  restored.step(2000);
  EXPECT_EQ(first_difference(engine.checkpoint(), restored.checkpoint()), "")
      << "a superellipsoid checkpoint restored from the ledger must continue exactly";
}

TEST(EngineRestart, EllipsoidActiveSetStateCarriesItsTurnAnchors) {
  // With the active set on shaped grains the state holds each grain's
  // orientation when its run of rest checks began (ActiveSet::rest_rotation):
  // it goes through the ledger, is hashed, and the restored engine
  // continues exactly; with rest_rotation off the state carries none.
  TempDir tmp;
  Scene s = shaped_scene();
  s.scene.integration.active_set.enabled = true;
  core::Engine engine(s.scene, experiments::insertion_lattice(s.spec));
  for (int c = 0; c < 300 && engine.frozen_count() < 5; ++c) engine.step(1000);
  ASSERT_GE(engine.frozen_count(), 5u) << "want frozen grains in the state";
  const auto cp = engine.checkpoint();
  ASSERT_EQ(cp.rest_orientation.size(), cp.grains.size());
  auto led = Ledger::create(tmp / "e.ledger", sample_config(), Provenance::current(1), cp, sample_record(0));
  const auto back = led.read_state(0);
  ASSERT_EQ(back.rest_orientation.size(), cp.rest_orientation.size());
  EXPECT_EQ(first_difference(cp, back), "");
  EXPECT_EQ(state_hash(cp).hex(), state_hash(back).hex());
  core::Checkpoint without = cp;
  without.rest_orientation.clear();
  EXPECT_NE(state_hash(cp).hex(), state_hash(without).hex());
  core::Engine restored(s.scene, back);
  engine.step(2000);
  restored.step(2000);
  EXPECT_EQ(first_difference(engine.checkpoint(), restored.checkpoint()), "");

  s.scene.integration.active_set.rest_rotation = false;
  core::Engine off(s.scene, experiments::insertion_lattice(s.spec));
  off.step(1000);
  EXPECT_TRUE(off.checkpoint().rest_orientation.empty());
  EXPECT_FALSE(off.checkpoint().rest_anchor.empty());
}

}  // namespace
}  // namespace jamlab::ledger::test
