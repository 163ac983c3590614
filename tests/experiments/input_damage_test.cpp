// Bad input and damage under every verb (issue 20, item 4): each gives one
// line on stderr and the exit code README.md documents — 2 for bad input
// (arguments, a file where a ledger folder belongs, a damaged ledger), 1 only
// where `verify` finds a problem. And `verify --repair` rebuilds the derived
// index.h5 from the step files, byte for byte the table the writer wrote.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cstdlib>
#include <fstream>
#include <optional>

#include "cli_harness.hpp"
#include "ledger/index.hpp"
#include "ledger/ledger.hpp"

namespace {

using namespace jamlab::experiments::test;
using json = nlohmann::json;
namespace ledger = jamlab::ledger;

/// Set (or unset) an environment variable for the scope; children inherit it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, std::optional<std::string> value) : name_(name) {
    if (const char* v = std::getenv(name)) old_ = v;
    if (value) setenv(name, value->c_str(), 1);
    else unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) setenv(name_.c_str(), old_->c_str(), 1);
    else unsetenv(name_.c_str());
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

/// One ledger of 3 steps (prepared packing and 2 removals), made once for the
/// whole suite; each test works on its own copy.
class Damage : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = std::make_unique<TempDir>("damage-base");
    json c = tiny_config(30, 2, 11);
    c["container"]["radius"] = 0.02;
    c["preparation"]["max_time"] = 0.3;
    const auto cfg = *base_ / "tiny.json";
    write_text(cfg, c.dump(2));
    const ChildResult r = run_jamlab({"run", cfg.string(), "--ledger", (*base_ / "l.ledger").string(), "-q"},
                                     base_->path(), 240);
    made_ = r.exited && r.code == 0;
    if (!made_) why_ = r.describe();
  }
  static void TearDownTestSuite() { base_.reset(); }

  void SetUp() override {
    ASSERT_TRUE(made_) << "the suite's ledger could not be made: " << why_;
    tmp_ = std::make_unique<TempDir>("damage");
    dir_ = *tmp_ / "l.ledger";
    fs::copy(*base_ / "l.ledger", dir_, fs::copy_options::recursive);
  }

  /// A command's result, with a failure message naming it.
  ChildResult jamlab(const std::vector<std::string>& args, double timeout_s = 120) {
    return run_jamlab(args, tmp_->path(), timeout_s);
  }

  /// Exit 2, exactly one line on stderr, which contains every one of `says`.
  void expect_bad_input(const std::vector<std::string>& args, const std::vector<std::string>& says) {
    std::string cmd;
    for (const auto& a : args) cmd += " " + a;
    SCOPED_TRACE("jamlab" + cmd);
    const ChildResult r = jamlab(args);
    EXPECT_TRUE(r.exited && r.code == 2) << r.describe();
    EXPECT_EQ(line_count(r.err), 1u) << r.describe();
    for (const auto& s : says) EXPECT_NE(r.err.find(s), std::string::npos) << "want \"" << s << "\": " << r.err;
  }

  static std::unique_ptr<TempDir> base_;
  static bool made_;
  static std::string why_;
  std::unique_ptr<TempDir> tmp_;
  fs::path dir_;
};
std::unique_ptr<TempDir> Damage::base_;
bool Damage::made_ = false;
std::string Damage::why_;

/// The bytes of index.h5's /steps table in its stored type (every column,
/// clocks included), read with plain HDF5; nullopt when it cannot be read.
std::optional<std::vector<unsigned char>> raw_table(const fs::path& index) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(index.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return std::nullopt;
  std::optional<std::vector<unsigned char>> out;
  const hid_t d = H5Dopen2(f, "steps", H5P_DEFAULT);
  if (d >= 0) {
    const hid_t t = H5Dget_type(d), s = H5Dget_space(d);
    hsize_t n = 0;
    H5Sget_simple_extent_dims(s, &n, nullptr);
    std::vector<unsigned char> bytes(n * H5Tget_size(t));
    if (H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()) >= 0) out = std::move(bytes);
    H5Sclose(s);
    H5Tclose(t);
    H5Dclose(d);
  }
  H5Fclose(f);
  return out;
}

/// Overwrite `n` bytes of `p` at `at` with 0xA5 (past the HDF5 superblock).
void scribble(const fs::path& p, std::uintmax_t at, std::size_t n) {
  std::fstream f(p, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(at));
  const std::string junk(n, '\xA5');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

// ---- verify --repair --------------------------------------------------------

TEST_F(Damage, VerifySaysTheIndexIsDerivedAndRepairRebuildsIt) {
  const auto index = dir_ / "index.h5";
  const auto before = raw_table(index);
  ASSERT_TRUE(before && !before->empty()) << "the writer's index.h5 is unreadable";
  const auto table = read_table(dir_);
  ASSERT_EQ(table.size(), 3u);
  const auto size = fs::file_size(index);
  struct Spoil {
    std::string name;
    std::function<void()> apply;
  };
  const std::vector<Spoil> spoils = {
      {"deleted", [&] { fs::remove(index); }},
      {"truncated", [&] { fs::resize_file(index, size / 2); }},
      {"scribbled", [&] { scribble(index, size / 2, 64); }},
      {"not HDF5", [&] { write_text(index, "not an index\n"); }},
  };
  for (const auto& sp : spoils) {
    SCOPED_TRACE(sp.name);
    sp.apply();
    const ChildResult v = jamlab({"verify", dir_.string()});
    EXPECT_TRUE(v.exited && v.code == 1) << v.describe();
    EXPECT_NE(v.out.find("index.h5"), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("derived"), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("verify " + dir_.string() + " --repair"), std::string::npos) << v.out;
    const ChildResult r = jamlab({"verify", dir_.string(), "--repair"});
    EXPECT_TRUE(r.exited && r.code == 0) << r.describe();
    EXPECT_NE(r.out.find("index.h5 rebuilt from the 3 step files"), std::string::npos) << r.out;
    // The rebuilt table is the one the writer wrote, byte for byte.
    const auto after = raw_table(index);
    ASSERT_TRUE(after.has_value()) << "index.h5 unreadable after --repair";
    EXPECT_TRUE(*after == *before) << "the rebuilt /steps table differs from the writer's";
    EXPECT_EQ(table_difference(table, read_table(dir_)), "");
    // A reader now takes the index as it is (no in-memory rebuild).
    // The ledger must outlive the loop: notes() refers into it.
    const auto reader = ledger::Ledger::open(dir_, ledger::Mode::Read);
    for (const auto& n : reader.notes()) EXPECT_EQ(n.find("index"), std::string::npos) << n;
    const ChildResult again = jamlab({"verify", dir_.string()});
    EXPECT_TRUE(again.exited && again.code == 0) << again.describe();
  }
}

TEST_F(Damage, RepairRewritesAReadableIndexThatDisagreesWithTheStepFiles) {
  // An index that reads fine, has this ledger's id, every row and the newest
  // step's hash, but a wrong number in a middle row (as a buggy build could
  // write it): a reader would take it as current, and so would a writer's
  // open. verify names the row; --repair re-reads every record.
  const auto index = dir_ / "index.h5";
  const auto before = raw_table(index);
  ASSERT_TRUE(before.has_value());
  std::string id;
  auto rows = ledger::detail::read_index(index, "index.h5", id);
  ASSERT_EQ(rows.size(), 3u);
  rows[1].phi_after += 0.125;
  ledger::detail::write_index(index, id, rows);
  EXPECT_NE(ledger::Ledger::open(dir_, ledger::Mode::Read).summary(1).phi_after,
            ledger::Ledger::open(dir_, ledger::Mode::Read).read_record(1).phi_after)
      << "the spoiled index was not taken as current: this test would prove nothing";
  const ChildResult v = jamlab({"verify", dir_.string()});
  EXPECT_TRUE(v.exited && v.code == 1) << v.describe();
  EXPECT_NE(v.out.find("/steps[1].phi_after"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("--repair"), std::string::npos) << v.out;
  const ChildResult r = jamlab({"verify", dir_.string(), "--repair"});
  EXPECT_TRUE(r.exited && r.code == 0) << r.describe();
  const auto after = raw_table(index);
  ASSERT_TRUE(after.has_value());
  EXPECT_TRUE(*after == *before) << "the rebuilt /steps table differs from the writer's";
}

TEST_F(Damage, RepairDoesNotPretendToRebuildStepFiles) {
  // A damaged step file is not derived: --repair says it cannot repair and
  // verify reports the step file (exit 1); nothing is written.
  const auto step2 = dir_ / "steps" / "000002.h5";
  fs::resize_file(step2, fs::file_size(step2) / 2);
  fs::remove(dir_ / "index.h5");
  const ChildResult r = jamlab({"verify", dir_.string(), "--repair"});
  EXPECT_TRUE(r.exited && r.code == 1) << r.describe();
  EXPECT_NE(r.out.find("cannot repair"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("steps/000002.h5"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "index.h5")) << "--repair wrote an index over a damaged step";
}

TEST_F(Damage, RepairTakesTheWriterLock) {
  // --repair writes, so it waits for no one: a ledger another writer holds is
  // refused (exit 2, one line) and its index is left as it is.
  fs::remove(dir_ / "index.h5");
  {
    const auto writer = ledger::Ledger::open(dir_, ledger::Mode::Write);  // rebuilds the index, holds the lock
    fs::remove(dir_ / "index.h5");
    expect_bad_input({"verify", dir_.string(), "--repair"}, {"lock"});
    EXPECT_FALSE(fs::exists(dir_ / "index.h5")) << "--repair wrote under another writer's lock";
  }
  const ChildResult r = jamlab({"verify", dir_.string(), "--repair"});
  EXPECT_TRUE(r.exited && r.code == 0) << r.describe();
}

// ---- numbers on the command line ----------------------------------------------

TEST_F(Damage, NonFiniteAndOutOfRangeNumbersAreRefusedOnEveryOption) {
  const std::string d = dir_.string(), png = (*tmp_ / "x.png").string();
  // sediment: every numeric option, with each non-finite spelling.
  const std::vector<std::string> sediment_reals = {"--radius", "--container-radius", "--mu", "--restitution",
                                                   "--kn", "--eta", "--fluid-density", "--max-time"};
  for (const auto& opt : sediment_reals)
    for (const std::string bad : {"nan", "NaN", "inf", "-inf", "1e999", "-1e999", "0x1p99999", "3.0.1", ""})
      expect_bad_input({"sediment", opt, bad}, {opt});
  // ... and values that are finite but outside the option's range.
  for (const auto& [opt, bad] : std::vector<std::pair<std::string, std::string>>{
           {"--radius", "0"}, {"--radius", "-0.005"}, {"--container-radius", "0"}, {"--mu", "-0.1"},
           {"--restitution", "0"}, {"--restitution", "1.5"}, {"--kn", "0"}, {"--eta", "-1"},
           {"--fluid-density", "-1000"}, {"--max-time", "0"}, {"--max-time", "1e7"}, {"--grains", "0"},
           {"--grains", "-5"}, {"--grains", "1e3"}, {"--grains", "nan"}, {"--grains", "100000000"},
           {"--seed", "-1"}, {"--seed", "nan"}, {"--seed", "1.5"}})
    expect_bad_input({"sediment", opt, bad}, {opt});
  // Integer options of the other verbs.
  for (const std::string bad : {"nan", "inf", "1.5", "1e3", "99999999999999999999999"}) {
    expect_bad_input({"replay", d, "--step", bad}, {"--step"});
    expect_bad_input({"branch", d, "--step", bad, "--out", (*tmp_ / "b.ledger").string()}, {"--step"});
    expect_bad_input({"render", d, "--step", bad, "--out", png}, {"--step"});
    expect_bad_input({"export", d, "--step", bad, "--format", "pov", "--out", png}, {"--step"});
    expect_bad_input({"replay", d, "--step", "1", "--frames", bad}, {"--frames"});
    expect_bad_input({"render", d, "--step", "0", "--out", png, "--width", bad}, {"--width"});
    expect_bad_input({"render", d, "--step", "0", "--out", png, "--height", bad}, {"--height"});
    expect_bad_input({"branch", d, "--step", "0", "--seed", bad, "--out", (*tmp_ / "b.ledger").string()}, {"--seed"});
    expect_bad_input({"inspect", d, "--threads", bad}, {"--threads"});
    expect_bad_input({"--threads", bad, "inspect", d}, {"--threads"});
  }
  expect_bad_input({"replay", d, "--step", "1", "--frames", "-1"}, {"--frames"});
  expect_bad_input({"inspect", d, "--threads", "-1"}, {"--threads"});
  expect_bad_input({"inspect", d, "--threads", "100000"}, {"--threads"});
  expect_bad_input({"render", d, "--step", "0", "--out", png, "--width", "0"}, {"--width"});
  // Ranges given as text.
  for (const std::string bad : {"nan", "inf", "1-nan", "x"}) {
    expect_bad_input({"verify", d, "--replay", bad}, {"--replay"});
    expect_bad_input({"analyse", d, "--steps", bad}, {"--steps"});
  }
  // Values of --set are JSON, checked by the config's own rules.
  for (const std::string bad : {"NaN", "nan", "Infinity", "-Infinity", "1e999", "-0.5"})
    expect_bad_input({"branch", d, "--step", "0", "--out", (*tmp_ / "b.ledger").string(), "--no-run", "--set",
                      "campaign.friction=" + bad},
                     {"campaign.friction"});
  EXPECT_FALSE(fs::exists(*tmp_ / "b.ledger"));
  EXPECT_FALSE(fs::exists(png));
}

// ---- a file where a ledger folder belongs -------------------------------------

TEST_F(Damage, ALedgerPathThatIsARegularFileHasItsOwnMessage) {
  const auto file = *tmp_ / "plain.ledger";
  write_text(file, "just a file\n");
  const std::string f = file.string(), out = (*tmp_ / "out").string();
  const std::vector<std::vector<std::string>> verbs = {
      {"resume", f},
      {"branch", f, "--step", "0", "--out", out},
      {"replay", f, "--step", "1"},
      {"verify", f},
      {"verify", f, "--repair"},
      {"inspect", f},
      {"analyse", f},
      {"report", f, "--out", out},
      {"render", f, "--step", "0", "--out", out + ".png"},
      {"export", f, "--step", "0", "--format", "pov", "--out", out + ".pov"},
  };
  for (const auto& args : verbs) expect_bad_input(args, {f, "is a file, not a ledger folder"});
  // As the new ledger of `run` and the target of `branch`.
  const auto cfg = *tmp_ / "tiny.json";
  write_text(cfg, tiny_config(20, 0).dump());
  expect_bad_input({"run", cfg.string(), "--ledger", f}, {f, "is a file, not a ledger folder"});
  expect_bad_input({"branch", dir_.string(), "--step", "0", "--out", f}, {f, "is a file, not a ledger folder"});
  EXPECT_EQ(read_text(file), "just a file\n") << "a verb wrote into the file";
  EXPECT_FALSE(fs::exists(out));
}

// ---- a damaged ledger under resume, branch, replay, report --------------------

TEST_F(Damage, ADamagedStepFileIsBadInputForEveryVerbButVerify) {
  // Step 1 truncated: resume (which must not append to a broken chain),
  // branch from it, replay of it or of step 2 (its parent), render, export.
  const auto step1 = dir_ / "steps" / "000001.h5";
  fs::resize_file(step1, fs::file_size(step1) / 2);
  const std::string d = dir_.string(), b = (*tmp_ / "b.ledger").string();
  // resume: the campaign is complete, but a writer checks every seal first.
  expect_bad_input({"resume", d}, {"is damaged", "steps/000001.h5", "jamlab verify"});
  expect_bad_input({"branch", d, "--step", "1", "--out", b, "--no-run"}, {"steps/000001.h5", "jamlab verify"});
  expect_bad_input({"replay", d, "--step", "1"}, {"steps/000001.h5", "jamlab verify"});
  expect_bad_input({"replay", d, "--step", "2"}, {"steps/000001.h5", "jamlab verify"});
  expect_bad_input({"export", d, "--step", "1", "--format", "xdmf", "--out", (*tmp_ / "x.xdmf").string()},
                   {"steps/000001.h5"});
  EXPECT_FALSE(fs::exists(b)) << "a branch of a damaged step was created";
  // A report still has step 1's numbers from index.h5: written, damage listed
  // in report.md, exit 0 (docs/cli.md).
  {
    ScopedEnv no_gnuplot("JAMLAB_GNUPLOT", "");
    const ChildResult r = jamlab({"report", d, "--out", (*tmp_ / "rep").string(), "-q"});
    EXPECT_TRUE(r.exited && r.code == 0) << r.describe();
    EXPECT_NE(read_text(*tmp_ / "rep" / "report.md").find("steps/000001.h5"), std::string::npos);
  }
  // Without the index, step 1's numbers are gone: the report refuses.
  fs::remove(dir_ / "index.h5");
  {
    ScopedEnv no_gnuplot("JAMLAB_GNUPLOT", "");
    expect_bad_input({"report", d, "--out", (*tmp_ / "rep2").string()}, {"is damaged", "step 1", "jamlab verify"});
    EXPECT_FALSE(fs::exists(*tmp_ / "rep2"));
  }
  // verify finds the problem: exit 1, the problem on stdout.
  const ChildResult v = jamlab({"verify", d});
  EXPECT_TRUE(v.exited && v.code == 1) << v.describe();
  EXPECT_NE(v.out.find("steps/000001.h5"), std::string::npos) << v.out;
}

TEST_F(Damage, ADamagedLedgerFileIsBadInputForEveryVerbButVerify) {
  // ledger.h5 (config and provenance) overwritten in the middle.
  const auto lf = dir_ / "ledger.h5";
  scribble(lf, fs::file_size(lf) / 2, 256);
  const std::string d = dir_.string(), b = (*tmp_ / "b.ledger").string();
  ScopedEnv no_gnuplot("JAMLAB_GNUPLOT", "");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"resume", d},
           {"branch", d, "--step", "1", "--out", b, "--no-run"},
           {"replay", d, "--step", "1"},
           {"report", d, "--out", (*tmp_ / "rep").string()},
           {"inspect", d},
           {"analyse", d},
       })
    expect_bad_input(args, {d, "is damaged", "ledger.h5"});
  EXPECT_FALSE(fs::exists(b));
  EXPECT_FALSE(fs::exists(*tmp_ / "rep"));
  const ChildResult v = jamlab({"verify", d});
  EXPECT_TRUE(v.exited && v.code == 1) << v.describe();
  EXPECT_NE(v.out.find("ledger.h5"), std::string::npos) << v.out;
}

}  // namespace
