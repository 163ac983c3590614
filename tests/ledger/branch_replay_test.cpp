// Branching (lineage like git commits) and the replay primitives.
#include <gtest/gtest.h>

#include "ledger/ledger.hpp"
#include "ledger/testing_hooks.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

namespace stdfs = std::filesystem;

Ledger make(const stdfs::path& dir, int steps) {
  auto led = Ledger::create(dir, sample_config(), Provenance::current(1), synthetic_checkpoint(80, 6, 0), sample_record(0));
  for (int k = 1; k < steps; ++k) led.append(synthetic_checkpoint(80 - k, 6, k), sample_record(k));
  return led;
}

TEST(Branch, StepZeroIsACopyAndLineageLeadsToTheRoot) {
  TempDir tmp;
  const auto a_dir = tmp / "a.ledger";
  { make(a_dir, 4); }
  const RngKey rng{99, 2};
  const std::string cfg = R"({"friction": 0.9, "seed": 99})";
  auto b = branch(a_dir, 2, tmp / "b.ledger", cfg, Provenance::current(1), &rng);
  const auto a = Ledger::open(a_dir);
  EXPECT_EQ(b.steps(), 1);
  EXPECT_EQ(state_hash(b.read_state(0)), state_hash(a.read_state(2)));
  const auto r0 = b.read_record(0);
  const auto src = a.read_record(2);
  EXPECT_EQ(r0.parent_hash, src.step_hash);
  EXPECT_EQ(r0.state_hash, src.state_hash);
  EXPECT_EQ(r0.rng, rng);
  EXPECT_EQ(r0.removed_id, -1);
  EXPECT_EQ(r0.phi_after, src.phi_after);  // measures of the copied state carry over
  EXPECT_EQ(b.config(), R"({"friction":0.9,"seed":99})");
  const auto& p = b.provenance();
  EXPECT_EQ(p.parent_ledger_id, a.provenance().ledger_id);
  EXPECT_EQ(p.parent_step, 2);
  EXPECT_EQ(p.parent_step_hash, src.step_hash);
  EXPECT_EQ(p.parent_state_hash, src.state_hash);
  EXPECT_EQ(stdfs::path(p.parent_ledger_path), a.dir());
  EXPECT_NE(p.ledger_id, a.provenance().ledger_id);
  EXPECT_TRUE(b.verify().empty()) << problems_text(b.verify());
  b.append(synthetic_checkpoint(70, 7, 1), sample_record(1));
  EXPECT_TRUE(b.verify().empty()) << problems_text(b.verify());

  // A branch of the branch: the chain leads back to the root.
  auto c = branch(tmp / "b.ledger", 1, tmp / "c.ledger", "{}", Provenance::current(1));
  const auto chain = c.lineage();
  ASSERT_EQ(chain.size(), 3u);
  EXPECT_EQ(chain[0].ledger_id, c.provenance().ledger_id);
  EXPECT_EQ(chain[1].ledger_id, b.provenance().ledger_id);
  EXPECT_EQ(chain[1].branched_at, 1);
  EXPECT_EQ(chain[2].ledger_id, a.provenance().ledger_id);
  EXPECT_EQ(chain[2].branched_at, 2);
  for (const auto& e : chain) EXPECT_TRUE(e.found && e.problem.empty()) << e.problem;
  const std::string text = format_lineage(chain);
  EXPECT_NE(text.find("branched from step 2"), std::string::npos) << text;
  EXPECT_NE(text.find("(root)"), std::string::npos) << text;
  EXPECT_EQ(c.read_record(0).rng, b.read_record(1).rng) << "without a new key the branch keeps the source's";

  // The parent moved away: the chain says where it stops and why.
  stdfs::rename(a_dir, tmp / "moved.ledger");
  const auto broken = c.lineage();
  ASSERT_EQ(broken.size(), 3u);
  EXPECT_FALSE(broken[2].found);
  EXPECT_NE(broken[2].problem.find("does not exist"), std::string::npos) << broken[2].problem;
  // The branch itself is self-contained.
  EXPECT_TRUE(Ledger::open(tmp / "b.ledger").verify().empty());
  EXPECT_THROW(branch(tmp / "b.ledger", 5, tmp / "d.ledger", "{}", Provenance::current(1)), Error);
}

TEST(Replay, StartsFromTheParentStateAndComparesBits) {
  TempDir tmp;
  auto led = make(tmp / "r.ledger", 3);
  const auto start = led.replay_start(2);
  EXPECT_TRUE(start.same_build);
  EXPECT_EQ(start.step, 2);
  EXPECT_EQ(state_hash(start.parent_state), state_hash(led.read_state(1)));
  EXPECT_EQ(start.parent_record.step_hash, led.read_record(1).step_hash);
  EXPECT_EQ(start.expected.step_hash, led.read_record(2).step_hash);
  EXPECT_EQ(led.check_replay(2, led.read_state(2)), "");
  auto wrong = led.read_state(2);
  wrong.grains.velocity[5].y = std::nextafter(wrong.grains.velocity[5].y, 1.0);
  const std::string diff = led.check_replay(2, wrong);
  EXPECT_NE(diff.find("velocity of grain " + std::to_string(wrong.grains.id[5])), std::string::npos) << diff;
  EXPECT_THROW(led.replay_start(0), Error);
  EXPECT_THROW(led.replay_start(3), Error);
}

TEST(Replay, AnotherBuildIsRefusedUnlessForced) {
  TempDir tmp;
  auto led = make(tmp / "o.ledger", 2);
  testing::override_code_revision("v0.0.0-other-build");
  led.append(synthetic_checkpoint(60, 6, 2), sample_record(2));
  testing::override_code_revision(nullptr);
  EXPECT_EQ(led.read_record(2).code_revision, "v0.0.0-other-build");
  try {
    led.replay_start(2);
    FAIL() << "replay across builds accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BuildMismatch);
    EXPECT_NE(std::string(e.what()).find("v0.0.0-other-build"), std::string::npos) << e.what();
  }
  const auto forced = led.replay_start(2, true);
  EXPECT_FALSE(forced.same_build);
  EXPECT_NE(forced.build_note.find("v0.0.0-other-build"), std::string::npos);
  EXPECT_TRUE(led.verify().empty()) << problems_text(led.verify());  // its step hash uses its own revision
}

}  // namespace
}  // namespace jamlab::ledger::test
