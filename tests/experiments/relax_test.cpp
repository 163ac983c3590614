// `jamlab relax`: the control relaxation of issue 16 (experiment e). A stored
// packing is integrated for a fixed time with no removal; the rows of its CSV
// are judged against the ledger's own record (t = 0), against free flight
// under reversed gravity (an analytic D(t)), against other runs (thread
// counts, a rerun, an interrupted run), and bad input is refused.
#include <gtest/gtest.h>

#include <csignal>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli_harness.hpp"
#include "ledger/ledger.hpp"

namespace {

using namespace jamlab;
using namespace jamlab::experiments::test;

/// One CSV row: t, phi, D_avg/R, D_max/R, KE/(m g R), Z.
struct Row {
  double t = 0, phi = 0, d_avg = 0, d_max = 0, kinetic = 0, z = 0;
};

/// The rows of a relax CSV after its header line; a line that is not six
/// numbers fails the test (a torn row would show up here).
std::vector<Row> read_rows(const fs::path& p) {
  std::istringstream in(read_text(p));
  std::string line;
  std::vector<Row> rows;
  if (!std::getline(in, line)) return rows;
  EXPECT_EQ(line, "t [s],phi,D_avg/R,D_max/R,KE/(m g R),Z");
  while (std::getline(in, line)) {
    Row r;
    double* f[] = {&r.t, &r.phi, &r.d_avg, &r.d_max, &r.kinetic, &r.z};
    const char* s = line.c_str();
    for (int i = 0; i < 6; ++i) {
      char* end = nullptr;
      *f[i] = std::strtod(s, &end);
      EXPECT_NE(end, s) << "row " << rows.size() << ": " << line;
      EXPECT_EQ(*end, i < 5 ? ',' : '\0') << "row " << rows.size() << ": " << line;
      s = *end ? end + 1 : end;
    }
    rows.push_back(r);
  }
  return rows;
}

/// The tiny campaign of the CLI tests with one removal, made once for the
/// whole suite (its preparation is most of a test's cost).
class Relax : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = std::make_unique<TempDir>("relax");
    const auto cfg = *tmp_ / "tiny.json";
    write_text(cfg, tiny_config(70, 1).dump(2));
    ledger_ = *tmp_ / "run.ledger";
    const ChildResult p = run_jamlab({"run", cfg.string(), "--ledger", ledger_.string(), "-q"}, tmp_->path());
    ASSERT_TRUE(p.exited && p.code == 0) << p.describe();
  }
  static void TearDownTestSuite() { tmp_.reset(); }

  /// `jamlab relax LEDGER args... -q`.
  static ChildResult relax(std::vector<std::string> args, double timeout_s = 120) {
    args.insert(args.begin(), {"relax", ledger_.string()});
    args.push_back("-q");
    return run_jamlab(args, tmp_->path(), timeout_s);
  }

  static std::unique_ptr<TempDir> tmp_;
  static fs::path ledger_;
};

std::unique_ptr<TempDir> Relax::tmp_;
fs::path Relax::ledger_;

// The t = 0 row measures the committed packing of step K with the campaign's
// own measure, so its phi is the ledger's phi_after of step K (both are
// analysis::measure_state on the same positions with the same margin; %.17g
// keeps every bit), and for step 0 also step 1's phi_before; its D_avg and
// D_max are exactly 0. The rows come at t = 0, every DT and T, each within
// one step of its time, and the ledger is left as it was (relax only reads it).
TEST_F(Relax, TheFirstRowIsTheRecordedPackingAndTheLedgerIsUntouched) {
  const auto before = read_table(ledger_);
  ASSERT_EQ(before.size(), 2u);
  std::vector<std::pair<fs::path, fs::file_time_type>> files;
  for (const auto& f : fs::recursive_directory_iterator(ledger_)) files.emplace_back(f.path(), f.last_write_time());
  for (const std::int64_t k : {0, 1}) {
    const auto out = *tmp_ / ("record" + std::to_string(k) + ".csv");
    const ChildResult r = relax({"--step", std::to_string(k), "--time", "0.02", "--every", "0.005", "--out",
                                 out.string()});
    ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
    const auto rows = read_rows(out);
    ASSERT_EQ(rows.size(), 5u) << read_text(out);
    EXPECT_NEAR(rows[0].phi, before[k].phi_after, 1e-14) << "step " << k;
    // Step 1's removal measured the same packing as its phi_before.
    if (k == 0) {
      EXPECT_NEAR(rows[0].phi, before[1].phi_before, 1e-14);
    }
    EXPECT_EQ(rows[0].t, 0.0);
    EXPECT_EQ(rows[0].d_avg, 0.0);
    EXPECT_EQ(rows[0].d_max, 0.0);
    for (std::size_t j = 0; j < rows.size(); ++j) EXPECT_NEAR(rows[j].t, 0.005 * static_cast<double>(j), 1e-4) << j;
  }
  EXPECT_EQ(table_difference(before, read_table(ledger_)), "");
  std::size_t n = 0;
  for (const auto& f : fs::recursive_directory_iterator(ledger_)) {
    ++n;
    bool same = false;
    for (const auto& [p, t] : files) same = same || (p == f.path() && t == f.last_write_time());
    EXPECT_TRUE(same) << f.path() << " is new or was rewritten";
  }
  EXPECT_EQ(n, files.size());
}

// Free flight: with gravity reversed (--set gravity=[0,0,9.81]; the campaign
// medium has no fluid, so no buoyancy or drag) every grain is pulled up by the
// same g and the packing leaves the floor. The walls are made frictionless
// (campaign.wall_friction=0): at the stored mu = 1000 the wall's tangential
// spring, capped at 1000 times a normal force that decays but does not vanish
// at once, holds the grains touching it back (D_avg 20 % short at 0.1 s).
// Then the only forces with a vertical part are gravity and the floor's push,
// so the centre of mass rises by g t^2 / 2 plus what the floor adds while the
// packing's elastic overlaps release (a few contact times t_c ~ 2.6e-4 s: an
// extra speed of about g tau, a displacement of g tau t), and a grain moves
// nearly straight up: D_avg/R = g t^2 / (2 R) (1 + 2 tau / t). Velocity
// Verlet integrates a constant force exactly whatever the (adaptive) step, so
// nothing else enters. Hence D_avg is at least free flight (to 1e-3) and at
// most 2 % above it for t >= 0.05 s (tau of a t_c or so gives 1 %); D_max
// lies between D_avg and 5 % above free flight (the bottom grains, pushed
// longest by the floor). Z is 0 once the grains have separated. A D over the
// diameter, squared, not unwrapped or taken against another start would miss
// by far more.
TEST_F(Relax, UnderReversedGravityDisplacementsFollowFreeFlight) {
  const auto out = *tmp_ / "flight.csv";
  const ChildResult r = relax({"--step", "1", "--time", "0.1", "--every", "0.01", "--out", out.string(), "--set",
                               "gravity=[0,0,9.81]", "--set", "campaign.wall_friction=0"});
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const auto rows = read_rows(out);
  ASSERT_EQ(rows.size(), 11u);
  const double g = 9.81, radius = 0.005;
  for (std::size_t j = 1; j < rows.size(); ++j) {
    const Row& row = rows[j];
    const double free_flight = g * row.t * row.t / 2 / radius;
    EXPECT_GE(row.d_avg, free_flight * (1 - 1e-3)) << "t = " << row.t;
    EXPECT_GE(row.d_max, row.d_avg) << "t = " << row.t;
    if (row.t < 0.05) continue;
    EXPECT_LE(row.d_avg, free_flight * 1.02) << "t = " << row.t;
    EXPECT_LE(row.d_max, free_flight * 1.05) << "t = " << row.t;
  }
  EXPECT_EQ(rows.back().z, 0.0);
}

// The rows are a pure function of the packing and the options: 1 and 2
// threads and a second run give the same bytes. Gravity tilted by --set
// shears the packing against the wall, so the rows record a moving state
// (every contact force matters), not one at rest.
TEST_F(Relax, SameBytesAtOneAndTwoThreadsAndOnARerun) {
  std::vector<std::string> bytes;
  for (const char* threads : {"1", "2", "1"}) {
    const auto out = *tmp_ / (std::string("threads") + threads + std::to_string(bytes.size()) + ".csv");
    const ChildResult r = relax({"--step", "1", "--time", "0.05", "--every", "0.002", "--out", out.string(), "--set",
                                 "gravity=[4,0,-9.81]", "--threads", threads});
    ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
    bytes.push_back(read_text(out));
  }
  const auto rows = read_rows(*tmp_ / "threads10.csv");
  ASSERT_EQ(rows.size(), 26u);
  EXPECT_GT(rows.back().d_avg, 1e-3) << "the tilted packing should move";
  EXPECT_EQ(bytes[0], bytes[1]) << "1 thread vs 2 threads";
  EXPECT_EQ(bytes[0], bytes[2]) << "a rerun";
}

// SIGTERM mid-run: exit 1 as an interrupted campaign exits, with the rows
// written so far kept whole, and they are the rows an uninterrupted run with
// the same DT writes (the schedule depends on DT, not T).
TEST_F(Relax, AnInterruptedRunKeepsItsRowsAndExitsOne) {
  const auto out = *tmp_ / "stopped.csv";
  Child c({"relax", ledger_.string(), "--step", "1", "--time", "1000", "--every", "0.005", "--out", out.string(),
           "-q", "--set", "gravity=[4,0,-9.81]"},
          tmp_->path());
  // Wait for some rows (a header and at least three rows).
  for (int i = 0; i < 600 && c.running() && line_count(read_text(out)) < 4; ++i) c.sleep_while_running(0.1);
  ASSERT_TRUE(c.running()) << "relax ended before it was stopped";
  c.send(SIGTERM);
  const ChildResult r = c.wait(60);
  ASSERT_TRUE(r.exited && r.code == 1) << r.describe();
  EXPECT_EQ(line_count(r.err), 1u) << r.describe();
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.describe();
  const auto stopped = read_rows(out);
  ASSERT_GE(stopped.size(), 3u);
  const auto ref = *tmp_ / "unstopped.csv";
  const ChildResult u = relax({"--step", "1", "--time", "0.01", "--every", "0.005", "--out", ref.string(), "--set",
                               "gravity=[4,0,-9.81]"});
  ASSERT_TRUE(u.exited && u.code == 0) << u.describe();
  const std::string a = read_text(out), b = read_text(ref);
  EXPECT_EQ(a.substr(0, b.size()), b) << "the first rows of the stopped run";
  EXPECT_EQ(a.back(), '\n') << "the last row is whole";
}

// Bad input: one line on stderr, exit 2, and no rows file where the input
// was refused before one could be written.
TEST_F(Relax, BadInputExitsTwoWithOneLine) {
  const std::string out = (*tmp_ / "bad.csv").string();
  const std::string ok_time = "0.01";
  const std::vector<std::vector<std::string>> cases = {
      {"relax", (*tmp_ / "no.ledger").string(), "--step", "1", "--time", ok_time, "--out", out},
      {"relax", ledger_.string(), "--step", "2", "--time", ok_time, "--out", out},
      {"relax", ledger_.string(), "--step", "-1", "--time", ok_time, "--out", out},
      {"relax", ledger_.string(), "--step", "1", "--time", "0", "--out", out},
      {"relax", ledger_.string(), "--step", "1", "--time", "-1", "--out", out},
      {"relax", ledger_.string(), "--step", "1", "--time", "nan", "--out", out},
      {"relax", ledger_.string(), "--step", "1", "--time", ok_time, "--every", "0", "--out", out},
      {"relax", ledger_.string(), "--step", "1", "--time", ok_time, "--every", "0.02", "--out", out},
      {"relax", ledger_.string(), "--step", "1", "--time", ok_time, "--every", "1e-10", "--out", out},
      {"relax", ledger_.string(), "--step", "1", "--time", ok_time, "--out", (*tmp_ / "none" / "x.csv").string()},
      {"relax", ledger_.string(), "--step", "1", "--time", ok_time, "--out", tmp_->path().string()},
      {"relax", ledger_.string(), "--step", "1", "--time", ok_time, "--out", (ledger_ / "rows.csv").string()},
      {"relax", ledger_.string(), "--step", "1", "--time", ok_time, "--out", out, "--set", "campaign.frictoin=1"},
      {"relax", ledger_.string(), "--step", "1", "--time", ok_time},
  };
  for (const auto& args : cases) {
    std::string what;
    for (const auto& a : args) what += " " + a;
    const ChildResult r = run_jamlab(args, tmp_->path(), 60);
    EXPECT_TRUE(r.exited && r.code == 2) << what << ": " << r.describe();
    EXPECT_EQ(line_count(r.err), 1u) << what << ": " << r.describe();
    EXPECT_FALSE(fs::exists(out)) << what << " wrote " << out;
    EXPECT_FALSE(fs::exists(ledger_ / "rows.csv")) << what;
  }
}

}  // namespace
