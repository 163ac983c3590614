/// \file determinism_test.cpp
/// The determinism contract (rules 2, 3 and 5) on a 500-grain settling scene:
/// the 128-bit state hash of the final checkpoint is identical
///   - for two runs in one process,
///   - for 1, 2, 3 and 4 OpenMP threads (more threads than CI's two cores
///     is fine for a bitwise check: 3 threads split the grains 167/167/166,
///     4 threads 125 each, so the chunk boundaries differ from 2 threads'),
///   - in fresh processes (the determinism_probe executable, 1, 2 and 4 threads),
///   - for a run checkpointed at step k, restored into a new Engine and
///     continued, against the uninterrupted run (in-process and in a probe).
/// One in-process run and at most one probe per thread count: each parallel
/// loop ends in an OpenMP barrier, which costs scheduler latency when the two
/// CI cores are shared with another test (ctest sets OMP_WAIT_POLICY=PASSIVE).
/// The expectation is equality with the same code's own other run, never a
/// stored hash (a golden value would pin compiler and library versions).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "ledger/state_hash.hpp"
#include "tests/validation/determinism_scene.hpp"
#include "tests/validation/validation_support.hpp"

#ifndef JAMLAB_DETERMINISM_PROBE
#error "JAMLAB_DETERMINISM_PROBE (path of determinism_probe) must be defined by CMake"
#endif

namespace jamlab::validation {
namespace {

/// Contacts the final state must hold for the test to mean anything (the
/// per-grain summation order only matters when grains touch).
constexpr std::int64_t kMinContacts = 100;

/// Run the scene for `steps` and return the engine (for checkpoint and diagnostics).
std::unique_ptr<Engine> run(int threads, std::int64_t steps) {
  auto en = std::make_unique<Engine>(determinism_scene(threads), determinism_grains());
  en->step(steps);
  return en;
}

/// Run the probe executable in a fresh process; returns its stdout line.
/// OMP_WAIT_POLICY=PASSIVE: with libgomp's default spinning barriers, a
/// 2-thread run on a 2-core machine shared with other jobs (ctest -j2) ran
/// 10-30x slower than 1 thread; passive waiting changes timing, never results.
std::string probe(const std::string& args) {
  const std::string cmd =
      std::string("OMP_WAIT_POLICY=PASSIVE ") + JAMLAB_DETERMINISM_PROBE + " " + args;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  if (!pipe) return "popen failed";
  std::array<char, 256> buf{};
  std::string out;
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe.get())) out += buf.data();
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

/// Shared reference: the uninterrupted single-thread run, computed once.
class Determinism : public ::testing::Test {
 protected:
  /// Build the reference run once for the whole suite.
  static void SetUpTestSuite() {
    reference_ = run(1, kDeterminismSteps).release();
    reference_cp_ = new core::Checkpoint(reference_->checkpoint());
  }
  /// Free the reference.
  static void TearDownTestSuite() {
    delete reference_cp_;
    delete reference_;
    reference_cp_ = nullptr;
    reference_ = nullptr;
  }
  /// Hash of the reference's final checkpoint.
  static ledger::Hash128 reference_hash() { return ledger::state_hash(*reference_cp_); }

  static Engine* reference_;
  static core::Checkpoint* reference_cp_;
};

Engine* Determinism::reference_ = nullptr;
core::Checkpoint* Determinism::reference_cp_ = nullptr;

/// The scene exercises what the contract is about: contacts and list rebuilds.
TEST_F(Determinism, SceneIsNotTrivial) {
  const core::EngineDiagnostics d = reference_->diagnostics();
  std::printf("[measure] determinism scene after %lld steps: %lld contacts (%lld wall), "
              "%lld Verlet builds, %zu pair springs\n",
              static_cast<long long>(kDeterminismSteps), static_cast<long long>(d.contacts),
              static_cast<long long>(d.wall_contacts), static_cast<long long>(d.list_builds),
              reference_cp_->pair_springs.size());
  EXPECT_GE(d.contacts, kMinContacts);
  // Large enough that the engine really runs its loops on several threads.
  EXPECT_GE(static_cast<std::size_t>(kDeterminismGrains), determinism_scene(2).parallel_min_grains);
  EXPECT_GT(d.wall_contacts, 0);
  EXPECT_GT(d.list_builds, 1);
  EXPECT_FALSE(reference_cp_->pair_springs.empty());
}

/// Negative control: the comparison can fail. One ulp in one velocity changes
/// the hash, and first_difference names the field.
TEST_F(Determinism, HashDetectsOneUlp) {
  core::Checkpoint nudged = *reference_cp_;
  const std::size_t k = nudged.grains.size() / 2;
  nudged.grains.velocity[k].x = std::nextafter(nudged.grains.velocity[k].x, 1e300);
  EXPECT_NE(ledger::state_hash(nudged), reference_hash());
  const std::string diff = ledger::first_difference(*reference_cp_, nudged);
  std::printf("[measure] one-ulp nudge of grain %zu: first difference \"%s\"\n", k, diff.c_str());
  EXPECT_NE(diff.find("velocity"), std::string::npos) << diff;
}

/// Two runs in one process give the same bits.
TEST_F(Determinism, SameProcessTwice) {
  const auto again = run(1, kDeterminismSteps);
  const core::Checkpoint cp = again->checkpoint();
  EXPECT_EQ(ledger::state_hash(cp), reference_hash())
      << "first difference: " << ledger::first_difference(*reference_cp_, cp);
}

/// `threads` threads give the bits of the one-thread reference. One thread
/// scatters each pair into its grains' sums; more threads store the pairs and
/// gather per grain, in chunks that depend on the thread count: the same sums
/// in the same order, so the same bits.
void expect_reference_bits(int threads, const ledger::Hash128& expected, const core::Checkpoint& reference) {
  const auto en = run(threads, kDeterminismSteps);
  const core::Checkpoint cp = en->checkpoint();
  EXPECT_EQ(ledger::state_hash(cp), expected)
      << threads << " threads, first difference: " << ledger::first_difference(reference, cp);
}

/// One thread and two threads give the same bits.
TEST_F(Determinism, ThreadCountIndependent) { expect_reference_bits(2, reference_hash(), *reference_cp_); }

/// Three threads: chunks of 167, 167 and 166 grains (pairs likewise uneven).
TEST_F(Determinism, ThreeThreads) { expect_reference_bits(3, reference_hash(), *reference_cp_); }

/// Four threads (twice CI's cores): chunks of 125 grains.
TEST_F(Determinism, FourThreads) { expect_reference_bits(4, reference_hash(), *reference_cp_); }

/// Fresh processes (1, 2 and 4 threads) print the in-process hash.
TEST_F(Determinism, SeparateProcesses) {
  const std::string expected = reference_hash().hex();
  const std::string p1 = probe("--threads 1");
  const std::string p2 = probe("--threads 2");
  const std::string p4 = probe("--threads 4");
  std::printf("[measure] hashes: in-process %s, probe(1 thread) %s, probe(2 threads) %s, probe(4 threads) %s\n",
              expected.c_str(), p1.c_str(), p2.c_str(), p4.c_str());
  EXPECT_EQ(p1, expected);
  EXPECT_EQ(p2, expected);
  EXPECT_EQ(p4, expected);
}

/// A checkpoint written by a 3-thread run, restored into a 4-thread engine
/// and continued: the bits of the uninterrupted one-thread run (the thread
/// count is no part of the state).
TEST_F(Determinism, CheckpointAtThreeThreadsContinuesAtFour) {
  auto first = run(3, kDeterminismSplit);
  const core::Checkpoint mid = first->checkpoint();
  first.reset();
  Engine restored(determinism_scene(4), mid);
  restored.step(kDeterminismSteps - kDeterminismSplit);
  const core::Checkpoint cp = restored.checkpoint();
  EXPECT_EQ(ledger::state_hash(cp), reference_hash())
      << "first difference: " << ledger::first_difference(*reference_cp_, cp);
}

/// Checkpoint at step k, restore into a new Engine, continue: the same bits
/// as the uninterrupted run, in this process and in a fresh one.
TEST_F(Determinism, CheckpointRestoreContinues) {
  auto first = run(1, kDeterminismSplit);
  const core::Checkpoint mid = first->checkpoint();
  first.reset();
  // Restored with the same scene.
  {
    Engine restored(determinism_scene(1), mid);
    EXPECT_EQ(ledger::first_difference(restored.checkpoint(), mid), "")
        << "restore does not reproduce the checkpoint";
    restored.step(kDeterminismSteps - kDeterminismSplit);
    const core::Checkpoint cp = restored.checkpoint();
    EXPECT_EQ(ledger::state_hash(cp), reference_hash())
        << "first difference: " << ledger::first_difference(*reference_cp_, cp);
  }
  // Interrupted run in a fresh process.
  EXPECT_EQ(probe("--threads 1 --split"), reference_hash().hex());
}

}  // namespace
}  // namespace jamlab::validation
