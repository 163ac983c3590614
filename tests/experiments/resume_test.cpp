// Resume: a campaign killed at random instants (SIGKILL, several trials) or
// stopped by SIGINT/SIGTERM, then resumed, ends with exactly the step table
// of an uninterrupted run of the same config (issue 4, "Tests").
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <iostream>
#include <string>

#include "cli_harness.hpp"
#include "ledger/ledger.hpp"

namespace {

using namespace jamlab::experiments::test;

/// The campaign of these tests: the tiny one with longer relaxations, so the
/// removals (not the preparation) take most of the wall time and random kills
/// land mid-campaign as often as during the preparation.
std::string resume_config() {
  nlohmann::json c = tiny_config(70, 5);
  c["preparation"]["max_time"] = 0.6;
  c["campaign"]["max_relax_time"] = 0.2;
  return c.dump(2);
}

/// The reference: one uninterrupted run of `config` into `dir`, with its wall
/// time and the part of it the preparation took (step 0's recorded wall time).
struct Reference {
  std::vector<StepRow> table;
  double seconds = 0;
  double preparation = 0;
};

Reference run_reference(const fs::path& config, const fs::path& dir, const fs::path& logs) {
  const ChildResult r = run_jamlab({"run", config.string(), "--ledger", dir.string(), "-q"}, logs);
  EXPECT_TRUE(r.exited && r.code == 0) << r.describe();
  Reference ref{read_table(dir), r.seconds, 0};
  if (!ref.table.empty()) ref.preparation = jamlab::ledger::Ledger::open(dir).summary(0).wall_time;
  std::cout << "reference: " << ref.seconds << " s, of which preparation " << ref.preparation << " s\n";
  return ref;
}

/// After a kill the ledger must be absent (killed before step 0 committed) or
/// hold a committed prefix of the reference: the last commit, nothing half-written.
void expect_committed_prefix(const fs::path& dir, const std::vector<StepRow>& ref, const std::string& when) {
  if (!fs::exists(dir)) return;
  const auto steps = committed_steps(dir);
  ASSERT_GE(steps, 1) << when << ": " << dir << " exists but is not a readable ledger";
  EXPECT_EQ(prefix_difference(ref, read_table(dir)), "") << when;
}

/// Whether `r` printed `text` (spdlog's lines go to stdout, errors to stderr).
bool printed(const ChildResult& r, const std::string& text) {
  return r.out.find(text) != std::string::npos || r.err.find(text) != std::string::npos;
}

/// The number of preparation steps a resume of a checkpointed preparation
/// says it starts from ("resuming the preparation of DIR at t = T s (N steps,
/// ..."), or -1 when it printed no such line: it did not use a checkpoint.
std::int64_t resumed_preparation_steps(const ChildResult& r, const fs::path& dir) {
  const std::string head = "resuming the preparation of " + dir.string() + " at t = ";
  for (const std::string* text : {&r.out, &r.err}) {
    const auto at = text->find(head);
    if (at == std::string::npos) continue;
    const auto open = text->find('(', at + head.size());
    if (open == std::string::npos) return -1;
    return std::strtoll(text->c_str() + open + 1, nullptr, 10);
  }
  return -1;
}

TEST(Resume, SigkillAtRandomInstantsThenResumeMatchesTheUninterruptedRun) {
  TempDir tmp("resume-kill");
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, resume_config());
  const Reference ref = run_reference(cfg, tmp / "reference.ledger", tmp.path());
  ASSERT_EQ(ref.table.size(), 6u);

  // Trials (JAMLAB_RESUME_TRIALS overrides; at least 4 in CI). Trial 0 kills
  // the run at a random instant of the preparation (before step 0 commits);
  // trial t >= 1 at a random instant of the t-th slice of the campaign.
  int trials = 4;
  if (const char* s = std::getenv("JAMLAB_RESUME_TRIALS")) trials = std::max(1, std::atoi(s));
  XorShift rng(0xC0FFEE'0004ull);
  // before_step0: kills that left no ledger; mid_campaign: SIGKILLs of `run`
  // that left a ledger of k committed steps, 1 <= k < 6 (step 0 and some but
  // not all removals), after which `resume` said it continued at step k.
  int before_step0 = 0, mid_campaign = 0, resumed_mid_campaign = 0;
  for (int t = 0; t < trials; ++t) {
    const fs::path dir = tmp / ("trial-" + std::to_string(t) + ".ledger");
    const double campaign = std::max(0.0, ref.seconds - ref.preparation);
    const double delay = t == 0 ? ref.preparation * rng.unit()
                                : ref.preparation + campaign * (t - 1 + rng.unit()) / (trials - 1);
    {
      Child c({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path());
      if (c.sleep_while_running(delay)) c.send(SIGKILL);
      const ChildResult r = c.wait(60);
      std::cout << "trial " << t << ": run killed after " << delay << " s; ledger at "
                << committed_steps(dir) << " steps\n";
      ASSERT_FALSE(r.timed_out) << r.describe();
      if (!r.signaled) {
        ASSERT_EQ(r.code, 0) << r.describe();  // it finished before the kill
      }
    }
    ASSERT_NO_FATAL_FAILURE(expect_committed_prefix(dir, ref.table, "after SIGKILL of run"));
    const std::int64_t killed_at = committed_steps(dir);
    const bool killed_mid = fs::exists(dir) && killed_at >= 1 && killed_at < 6;
    if (!fs::exists(dir)) ++before_step0;
    else if (killed_mid) ++mid_campaign;

    // Continue: `resume`, or `run` again when the kill came before step 0.
    // Odd trials kill the first continuation too, at another random instant.
    for (int attempt = 0;; ++attempt) {
      ASSERT_LT(attempt, 6) << "trial " << t << " did not complete";
      std::vector<std::string> args;
      if (!fs::exists(dir)) {
        // No ledger: resume must refuse with exit 2 and one line naming it.
        const ChildResult rr = run_jamlab({"resume", dir.string()}, tmp.path(), 60);
        EXPECT_TRUE(rr.exited && rr.code == 2) << rr.describe();
        EXPECT_EQ(line_count(rr.err), 1u) << rr.describe();
        EXPECT_NE(rr.err.find(dir.string()), std::string::npos) << rr.describe();
        args = {"run", cfg.string(), "--ledger", dir.string(), "-q"};
      } else {
        args = {"resume", dir.string(), "-q"};
      }
      Child c(args, tmp.path());
      if (t % 2 == 1 && attempt == 0) {
        if (c.sleep_while_running(campaign * rng.unit())) c.send(SIGKILL);  // anywhere in what is left
        const ChildResult r = c.wait(60);
        ASSERT_FALSE(r.timed_out) << r.describe();
        std::cout << "trial " << t << ": " << args[0]
                  << (r.signaled ? " killed too" : " finished before its kill") << "; ledger at "
                  << committed_steps(dir) << " steps\n";
        ASSERT_NO_FATAL_FAILURE(expect_committed_prefix(dir, ref.table, "after SIGKILL of " + args[0]));
        if (r.signaled) continue;
        ASSERT_EQ(r.code, 0) << r.describe();
        break;
      }
      const ChildResult r = c.wait(120);
      ASSERT_TRUE(r.exited && r.code == 0) << args[0] << ": " << r.describe();
      // The first continuation of a mid-campaign kill resumed the ledger
      // where the kill left it (not a fresh campaign).
      if (killed_mid && attempt == 0) {
        const std::string line = "resuming " + dir.string() + " at step " + std::to_string(killed_at);
        EXPECT_TRUE(printed(r, line)) << "trial " << t << ": no \"" << line << "\"; " << r.describe();
        if (printed(r, line)) ++resumed_mid_campaign;
      }
      break;
    }
    // Same table as the uninterrupted run: hashes (state and step chain),
    // removed ids and z, relaxation steps, phi.
    EXPECT_EQ(table_difference(ref.table, read_table(dir)), "") << "trial " << t;
    const ChildResult v = run_jamlab({"verify", dir.string()}, tmp.path(), 60);
    EXPECT_TRUE(v.exited && v.code == 0) << v.describe();
  }
  std::cout << trials << " trials: " << before_step0 << " killed before step 0 committed, " << mid_campaign
            << " mid-campaign (" << resumed_mid_campaign << " of them resumed with no second kill)\n";
  // The interesting branches ran: trial 0's kill (inside the reference's
  // preparation time) left no ledger, and at least one kill aimed at the
  // campaign landed between two of its commits. Trials 1 and 2 aim at the
  // first two thirds of the campaign; only a child much faster than the
  // reference run could finish before its kill.
  EXPECT_GE(before_step0, 1) << "no kill landed before step 0 committed";
  EXPECT_GE(mid_campaign, 1) << "no kill landed mid-campaign (0 < committed removals < 5)";

  // Resuming a complete ledger changes nothing and succeeds.
  const ChildResult done = run_jamlab({"resume", (tmp / "reference.ledger").string(), "-q"}, tmp.path(), 60);
  EXPECT_TRUE(done.exited && done.code == 0) << done.describe();
  EXPECT_EQ(table_difference(ref.table, read_table(tmp / "reference.ledger")), "");
}

TEST(Resume, SigtermAndSigintStopAtACommittedStepAndResumeCompletesIdentically) {
  TempDir tmp("resume-signal");
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, resume_config());
  const Reference ref = run_reference(cfg, tmp / "reference.ledger", tmp.path());
  ASSERT_EQ(ref.table.size(), 6u);

  // SIGTERM once step 1 has committed: the run abandons the current step,
  // exits 1 and leaves the ledger at its last commit.
  {
    const fs::path dir = tmp / "term.ledger";
    Child c({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path());
    while (c.running() && committed_steps(dir) < 2 && c.elapsed() < 60) c.sleep_while_running(0.005);
    ASSERT_TRUE(c.running()) << "the run ended before step 1 was seen committed";
    // While the run holds the ledger, a second writer is refused (exit 2).
    const ChildResult locked = run_jamlab({"resume", dir.string(), "-q"}, tmp.path(), 60);
    EXPECT_TRUE(locked.exited && locked.code == 2) << locked.describe();
    EXPECT_EQ(line_count(locked.err), 1u) << locked.describe();
    c.send(SIGTERM);
    const ChildResult r = c.wait(60);
    ASSERT_TRUE(r.exited && r.code == 1) << "SIGTERM: " << r.describe();
    EXPECT_NE(r.out.find("jamlab resume"), std::string::npos) << r.describe();
    const auto steps = committed_steps(dir);
    EXPECT_GE(steps, 2);
    EXPECT_LT(steps, 6);
    ASSERT_NO_FATAL_FAILURE(expect_committed_prefix(dir, ref.table, "after SIGTERM"));
    const ChildResult v = run_jamlab({"verify", dir.string()}, tmp.path(), 60);
    EXPECT_TRUE(v.exited && v.code == 0) << v.describe();
    const ChildResult res = run_jamlab({"resume", dir.string(), "-q"}, tmp.path());
    ASSERT_TRUE(res.exited && res.code == 0) << res.describe();
    EXPECT_EQ(table_difference(ref.table, read_table(dir)), "") << "SIGTERM then resume";
  }

  // SIGINT during the preparation: exit 1, no ledger, and a checkpoint of
  // the preparation that `resume` continues. If the preparation beats the
  // signal (a committed prefix instead), the attempt is checked as such and
  // repeated with an earlier signal; the checkpoint branch must have run once.
  bool checkpoint_branch = false;
  for (int attempt = 0; attempt < 3 && !checkpoint_branch; ++attempt) {
    const fs::path dir = tmp / ("int-" + std::to_string(attempt) + ".ledger");
    const fs::path saved = fs::path(dir.string() + ".preparing");
    Child c({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path());
    // Half-way through the preparation, then earlier; 0.25 s at least lets
    // the child install its signal handlers first.
    const double delay = std::max(0.25, ref.preparation / (2 << attempt));
    c.sleep_while_running(delay);
    const bool had_ledger = fs::exists(dir);
    c.send(SIGINT);
    const ChildResult r = c.wait(60);
    ASSERT_TRUE(r.exited) << "SIGINT: " << r.describe();
    if (!fs::exists(dir)) {
      checkpoint_branch = true;
      EXPECT_EQ(r.code, 1) << r.describe();
      EXPECT_NE(r.err.find("jamlab resume"), std::string::npos) << r.describe();
      EXPECT_EQ(line_count(r.err), 1u) << r.describe();
      ASSERT_TRUE(fs::is_directory(saved)) << r.describe();
      // Reading verbs say where the preparation is, in their one line.
      const ChildResult ins = run_jamlab({"inspect", dir.string()}, tmp.path(), 60);
      EXPECT_TRUE(ins.exited && ins.code == 2) << ins.describe();
      EXPECT_EQ(line_count(ins.err), 1u) << ins.describe();
      EXPECT_NE(ins.err.find(saved.string()), std::string::npos) << ins.describe();
      // `run` again is refused: the checkpoint would be lost.
      const ChildResult again = run_jamlab({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path());
      EXPECT_TRUE(again.exited && again.code == 2) << again.describe();
      EXPECT_EQ(line_count(again.err), 1u) << again.describe();
      const ChildResult res = run_jamlab({"resume", dir.string(), "-q"}, tmp.path());
      ASSERT_TRUE(res.exited && res.code == 0) << res.describe();
      // It continued the saved preparation, from a point past its start.
      EXPECT_GT(resumed_preparation_steps(res, dir), 0) << "resume did not use the checkpoint: " << res.describe();
      EXPECT_FALSE(fs::exists(saved));
    } else {
      std::cout << "SIGINT after " << delay << " s came after the preparation (ledger "
                << (had_ledger ? "already there" : "appeared") << ")\n";
      ASSERT_TRUE(r.code == 1 || (r.code == 0 && committed_steps(dir) == 6)) << r.describe();
      ASSERT_NO_FATAL_FAILURE(expect_committed_prefix(dir, ref.table, "after SIGINT"));
      const ChildResult res = run_jamlab({"resume", dir.string(), "-q"}, tmp.path());
      ASSERT_TRUE(res.exited && res.code == 0) << res.describe();
    }
    EXPECT_EQ(table_difference(ref.table, read_table(dir)), "") << "SIGINT then resume";
  }
  EXPECT_TRUE(checkpoint_branch) << "no SIGINT landed during the preparation (" << ref.preparation
                                 << " s in the reference run)";
}

// A preparation checkpointed at every certificate check (checkpoint_every
// ~0), killed with SIGKILL at random instants of the preparation and
// resumed, each time from its last checkpoint, ends with the table of the
// uninterrupted run: the same step 0 (state hash, steps, phi) and the same
// campaign after it.
TEST(Resume, SigkillDuringACheckpointedPreparationResumesFromTheCheckpoint) {
  TempDir tmp("resume-prep");
  nlohmann::json c = nlohmann::json::parse(resume_config());
  c["preparation"]["checkpoint_every"] = 1e-9;
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, c.dump(2));
  const Reference ref = run_reference(cfg, tmp / "reference.ledger", tmp.path());
  ASSERT_EQ(ref.table.size(), 6u);
  ASSERT_GT(ref.preparation, 0.05);
  XorShift rng(0xC0FFEE'0005ull);
  int from_checkpoint = 0;
  for (int t = 0; t < 3; ++t) {
    const fs::path dir = tmp / ("trial-" + std::to_string(t) + ".ledger");
    const fs::path saved = fs::path(dir.string() + ".preparing");
    // Kill once in the preparation, then kill the first resume too in odd
    // trials: a checkpoint restarts from a restarted preparation as well.
    std::vector<std::string> args = {"run", cfg.string(), "--ledger", dir.string(), "-q"};
    for (int kill = 0; kill < 1 + t % 2; ++kill) {
      Child ch(args, tmp.path());
      const double delay = 0.1 + 0.8 * ref.preparation * rng.unit();
      if (ch.sleep_while_running(delay)) ch.send(SIGKILL);
      const ChildResult r = ch.wait(60);
      ASSERT_FALSE(r.timed_out) << r.describe();
      std::cout << "trial " << t << ": " << args[0] << " killed after " << delay << " s; checkpoint "
                << (fs::exists(saved) ? "present" : "absent") << "\n";
      if (fs::exists(dir)) break;  // the preparation beat the kill
      if (fs::exists(saved)) args = {"resume", dir.string(), "-q"};
    }
    if (!fs::exists(dir)) {
      const bool checkpointed = fs::is_directory(saved);
      const ChildResult r = run_jamlab(args, tmp.path(), 120);
      ASSERT_TRUE(r.exited && r.code == 0) << args[0] << ": " << r.describe();
      if (checkpointed) {
        // The .preparing folder was there, and resume continued from it: it
        // says so, at a step past the start of the preparation.
        EXPECT_EQ(args[0], "resume");
        const std::int64_t from = resumed_preparation_steps(r, dir);
        std::cout << "trial " << t << ": resume continued the preparation from step " << from << "\n";
        EXPECT_GT(from, 0) << "trial " << t << ": resume did not use the checkpoint: " << r.describe();
        if (from > 0) ++from_checkpoint;
      }
    } else {
      const ChildResult r = run_jamlab({"resume", dir.string(), "-q"}, tmp.path(), 120);
      ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
    }
    EXPECT_FALSE(fs::exists(saved)) << "the checkpoint folder outlived step 0";
    EXPECT_EQ(table_difference(ref.table, read_table(dir)), "") << "trial " << t;
    const ChildResult v = run_jamlab({"verify", dir.string()}, tmp.path(), 60);
    EXPECT_TRUE(v.exited && v.code == 0) << v.describe();
  }
  // A kill can land before the first save (or after step 0), but with kills
  // 0.1 s or more into a preparation checkpointed every 0.01 s of simulated
  // time, most trials continue from a checkpoint.
  EXPECT_GE(from_checkpoint, 1) << "no trial resumed from a checkpoint";
}

// A ledger folder created empty beforehand (run accepts one): an interrupted
// preparation into it is continued by resume like one into a missing folder,
// and ends with the table of an uninterrupted run. If the preparation beats
// the signal, the attempt is repeated with an earlier one: the interrupted
// branch must have run once.
TEST(Resume, InterruptedPreparationIntoAnEmptyFolderResumes) {
  TempDir tmp("resume-empty");
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, resume_config());
  const Reference ref = run_reference(cfg, tmp / "reference.ledger", tmp.path());
  bool interrupted = false;
  for (int attempt = 0; attempt < 3 && !interrupted; ++attempt) {
    const fs::path dir = tmp / ("made-" + std::to_string(attempt) + ".ledger");
    fs::create_directory(dir);
    Child c({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path());
    const double delay = std::max(0.25, ref.preparation / (2 << attempt));
    c.sleep_while_running(delay);
    c.send(SIGTERM);
    const ChildResult r = c.wait(60);
    ASSERT_TRUE(r.exited) << r.describe();
    if (fs::is_empty(dir)) {
      interrupted = true;
      EXPECT_EQ(r.code, 1) << r.describe();
      ASSERT_TRUE(fs::is_directory(fs::path(dir.string() + ".preparing"))) << r.describe();
    } else {
      std::cout << "SIGTERM after " << delay << " s came after the preparation\n";
    }
    const ChildResult res = run_jamlab({"resume", dir.string(), "-q"}, tmp.path());
    ASSERT_TRUE(res.exited && res.code == 0) << res.describe();
    if (interrupted) {
      EXPECT_GT(resumed_preparation_steps(res, dir), 0) << "resume did not use the checkpoint: " << res.describe();
    }
    EXPECT_EQ(table_difference(ref.table, read_table(dir)), "");
    EXPECT_FALSE(fs::exists(fs::path(dir.string() + ".preparing")));
  }
  EXPECT_TRUE(interrupted) << "no SIGTERM landed during the preparation (" << ref.preparation
                           << " s in the reference run)";
}

}  // namespace
