// Crash safety: writers killed with SIGKILL at random instants and at every
// named commit point; the ledger must open with exactly the committed steps.
#include <gtest/gtest.h>

#include "crash_harness.hpp"
#include "ledger/testing_hooks.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

CrashOptions options(const TempDir& tmp) {
  CrashOptions o;
  o.harness = JAMLAB_LEDGER_CRASH_HARNESS;
  o.work = tmp.path();
  o.seed = 20261214;
  o.grains = 200;
  return o;
}

TEST(Crash, RandomSigkillInstants) {
  TempDir tmp("crash");
  const auto o = options(tmp);
  const int trials = 32;
  int passed = 0, before_create = 0, mid_campaign = 0;
  for (int t = 0; t < trials; ++t) {
    const auto r = random_kill_trial(o, t);
    EXPECT_TRUE(r.passed) << r.message;
    passed += r.passed;
    before_create += r.committed < 0;
    mid_campaign += r.committed >= 1;
  }
  std::printf("%d passed, %d failed (%d killed before step 0 was reported, %d after step 1 or later)\n", passed,
              trials - passed, before_create, mid_campaign);
  // Not vacuous: kills land while steps are being appended (3 in 4 are timed
  // from the first commit), some during start-up and create. How many land
  // after step 1 depends on how long a step takes against the 150 ms window:
  // 12 to 20 of 32 under ASan or a loaded machine, so the floor is a quarter.
  EXPECT_GE(mid_campaign, trials / 4);
  EXPECT_GE(before_create, 1);
}

TEST(Crash, EveryCommitPoint) {
  TempDir tmp("crash-points");
  const auto o = options(tmp);
  using P = testing::Point;
  // (point, nth occurrence): create's points, then step 1's and step 2's.
  const std::vector<std::pair<P, int>> cases = {
      {P::CreateFolderReady, 1}, {P::CreateRenamed, 1}, {P::IndexWritten, 1}, {P::IndexRenamed, 1},
      {P::StepWritten, 1},       {P::StepRenamed, 1},   {P::StepSynced, 1},   {P::IndexWritten, 2},
      {P::IndexRenamed, 2},      {P::StepWritten, 2},   {P::StepRenamed, 3},  {P::IndexWritten, 4},
  };
  for (const auto& [p, nth] : cases) {
    const auto r = commit_point_trial(o, static_cast<int>(p), nth);
    EXPECT_TRUE(r.passed) << r.message;
  }
}

}  // namespace
}  // namespace jamlab::ledger::test
