#pragma once
/// \file crash_harness.hpp
/// Crash-safety trials: a writer child process appends steps and reports
/// each commit on a pipe after append() returns; the parent kills it with
/// SIGKILL at a random instant (or the child kills itself at a named commit
/// point), then opens the ledger and checks that it holds exactly the steps
/// committed before the kill — committed ⊆ present ⊆ committed + 1, since the
/// kill may land between the commit and the report — verifies clean, holds
/// the expected bits, and can be resumed.
#include <cstdint>
#include <filesystem>
#include <string>

namespace jamlab::ledger::test {

/// Settings of a series of trials.
struct CrashOptions {
  std::string harness;            ///< path of the ledger_crash_harness executable (the writer)
  std::filesystem::path work;     ///< folder for the trial ledgers (must exist)
  std::uint64_t seed = 1;         ///< seeds kill instants and data
  std::size_t grains = 200;       ///< grains per synthetic state
  /// Kill instants uniform in [0, max_delay_us] after spawn (one trial in
  /// four) or after the writer reported step 0 (the others).
  int max_delay_us = 150000;
  bool keep = false;              ///< keep trial folders (for debugging)
};

/// Outcome of one trial.
struct CrashResult {
  bool passed = false;       ///< all checks held
  std::string message;       ///< why not, or a summary
  std::int64_t committed = -1; ///< last step the writer reported
  std::int64_t present = 0;  ///< steps found on open
};

/// One trial with a random kill instant (trial number picks the instant).
CrashResult random_kill_trial(const CrashOptions& opt, int trial);
/// One trial where the writer kills itself the `nth` time it reaches commit
/// point `point` (testing::Point as int).
CrashResult commit_point_trial(const CrashOptions& opt, int point, int nth);

/// The writer: create `dir`, then append steps 1..steps, printing "k\n" to
/// stdout after each commit. With point >= 0 it raises SIGKILL the nth time
/// that commit point is reached. Returns a process exit code.
int crash_writer_main(const std::filesystem::path& dir, std::size_t grains, std::uint64_t seed, int steps, int point,
                      int nth);

}  // namespace jamlab::ledger::test
