// Config errors and bad input: each gives exit code 2, one line on stderr
// naming the key (or file), and never a half-created ledger (issue 4,
// "Configs and bad input").
#include <gtest/gtest.h>

#include <functional>

#include "cli_harness.hpp"

namespace {

using namespace jamlab::experiments::test;
using json = nlohmann::json;

/// A valid config that runs in a fraction of a second, so a case that is
/// wrongly accepted fails its assertions quickly instead of running a campaign.
json quick_config() {
  json c = tiny_config(20, 0);
  c["container"]["radius"] = 0.02;
  c["preparation"]["max_time"] = 0.01;
  return c;
}

/// One bad config: how to spoil quick_config() (or the raw text to write
/// instead), and what the one stderr line must mention.
struct BadConfig {
  std::string name;
  std::function<void(json&)> spoil;
  std::vector<std::string> mentions;
  std::string raw = {};  ///< when non-empty: the file's whole text (not JSON-representable spoils)
};

std::ostream& operator<<(std::ostream& o, const BadConfig& b) { return o << b.name; }

/// Every file or folder in `dir` whose name starts with `stem` (a ledger or its DIR.tmp-PID staging folder).
std::vector<std::string> leftovers(const fs::path& dir, const std::string& stem) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(stem, 0) == 0) out.push_back(e.path().filename().string());
  return out;
}

class ConfigErrors : public ::testing::TestWithParam<BadConfig> {};

TEST_P(ConfigErrors, ExitTwoWithOneLineNamingTheKeyAndNoLedger) {
  const BadConfig& b = GetParam();
  TempDir tmp("config");
  const auto cfg = tmp / "bad.json";
  if (!b.raw.empty()) {
    write_text(cfg, b.raw);
  } else {
    json c = quick_config();
    b.spoil(c);
    write_text(cfg, c.dump(2));
  }
  const auto dir = tmp / "x.ledger";
  const ChildResult r = run_jamlab({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path(), 60);
  EXPECT_TRUE(r.exited && r.code == 2) << r.describe();
  EXPECT_EQ(line_count(r.err), 1u) << r.describe();
  for (const auto& m : b.mentions) EXPECT_NE(r.err.find(m), std::string::npos) << "want \"" << m << "\": " << r.err;
  EXPECT_EQ(leftovers(tmp.path(), "x.ledger"), std::vector<std::string>{}) << "a failed run left a ledger behind";
}

/// Set a value at a dotted path.
std::function<void(json&)> set(const std::string& path, json value) {
  std::string pointer = "/" + path;
  for (char& ch : pointer) ch = ch == '.' ? '/' : ch;
  return [pointer, value](json& c) { c[json::json_pointer(pointer)] = value; };
}

const std::vector<BadConfig> kBadConfigs = {
    {"UnknownNestedKey",
     [](json& c) {
       c["grains"].erase("count");
       c["grains"]["cuont"] = 20;
     },
     {"grains.cuont", "unknown key", "did you mean \"grains.count\""}},
    {"UnknownTopLevelKey",
     [](json& c) {
       c["campaing"] = c["campaign"];
       c.erase("campaign");
     },
     {"campaing", "did you mean \"campaign\""}},
    {"StringForAnInteger", set("grains.count", "many"), {"grains.count", "expected an integer"}},
    {"FractionForAnInteger", set("grains.count", 2.5), {"grains.count"}},
    {"NumberForASection", set("campaign", 3), {"campaign", "expected an object"}},
    {"NumberForABoolean", set("contact.clip_tensile", 1), {"contact.clip_tensile"}},
    {"NullForANumber", set("grains.radius", nullptr), {"grains.radius"}},
    {"ArrayForANumber", set("campaign.friction", json::array({1, 2})), {"campaign.friction"}},
    {"StringForAChoice", set("campaign.selection.rule", "random"), {"campaign.selection.rule", "\"uniform\""}},
    {"NegativeRadius", set("grains.radius", -0.005), {"grains.radius"}},
    {"ZeroRadius", set("grains.radius", 0.0), {"grains.radius"}},
    {"RestitutionZero", set("contact.restitution", 0.0), {"contact.restitution"}},
    {"RestitutionAboveOne", set("contact.restitution", 1.5), {"contact.restitution"}},
    {"NegativeCampaignFriction", set("campaign.friction", -0.1), {"campaign.friction"}},
    {"NegativePreparationFriction", set("preparation.friction", -1.0), {"preparation.friction"}},
    {"ZeroGrains", set("grains.count", 0), {"grains.count"}},
    {"NegativeGrains", set("grains.count", -5), {"grains.count"}},
    {"NegativeSeed", set("seed", -1), {"seed"}},
    {"CylinderTooSmall", set("container.radius", 0.009), {"container.radius", "too small"}},
    {"PeriodicBoxTooSmall",
     [](json& c) {
       c["container"] = {{"kind", "periodic_box"}, {"size_x", 0.02}, {"size_y", 0.1}};
     },
     {"container.size_x"}},
    {"UnknownContainerKind", set("container.kind", "sphere"), {"container.kind"}},
    {"GravityOfTwoComponents", set("gravity", json::array({0.0, -9.81})), {"gravity"}},
    {"FluidDenserThanGrains", set("preparation.fluid_density", 3000.0), {"preparation.fluid_density"}},
    // core refuses a time step above the stability limit (t_c / 2 for these grains).
    {"DtAboveTheStabilityLimit", set("integration.dt", 1e-3), {"stability limit", "integration.force_dt"}},
    {"NegativeDt", set("integration.dt", -1e-6), {"integration.dt"}},
    {"StartFromAMissingLedger", set("from", json{{"ledger", "/nonexistent/jamlab-test.ledger"}, {"step", 0}}),
     {"/nonexistent/jamlab-test.ledger"}},
    {"TopLevelArray", {}, {"top level"}, "[1, 2, 3]"},
    {"MalformedJson", {}, {"not valid JSON"}, "{\"grains\": {\"count\": 20,"},
    {"EmptyFile", {}, {"not valid JSON"}, " "},
    // Regression guard for a fixed bug (experiments/config.cpp, parse_config): a number beyond the
    // double range makes nlohmann::json::parse throw json::out_of_range (406),
    // not json::parse_error; parse_config caught only the latter, so jamlab
    // reported a run failure (exit 1) instead of bad input (exit 2). It now
    // catches json::exception; this case fails again if that regresses.
    {"NumberOverflowIsBadInput", {}, {"1e400"}, "{\"grains\": {\"count\": 20, \"radius\": 1e400}}"},
};

INSTANTIATE_TEST_SUITE_P(Table, ConfigErrors, ::testing::ValuesIn(kBadConfigs),
                         [](const ::testing::TestParamInfo<BadConfig>& i) { return i.param.name; });

TEST(BadInput, MissingConfigFile) {
  TempDir tmp("badinput");
  const auto dir = tmp / "x.ledger";
  const ChildResult r =
      run_jamlab({"run", (tmp / "missing.json").string(), "--ledger", dir.string(), "-q"}, tmp.path(), 60);
  EXPECT_TRUE(r.exited && r.code == 2) << r.describe();
  EXPECT_EQ(line_count(r.err), 1u) << r.describe();
  EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir));
}

TEST(BadInput, LedgerThatExistsAlreadyIsLeftAlone) {
  TempDir tmp("badinput");
  const auto cfg = tmp / "quick.json";
  write_text(cfg, quick_config().dump(2));
  const auto dir = tmp / "x.ledger";
  const ChildResult first = run_jamlab({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path(), 60);
  ASSERT_TRUE(first.exited && first.code == 0) << first.describe();
  const auto before = read_table(dir);
  const ChildResult r = run_jamlab({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path(), 60);
  EXPECT_TRUE(r.exited && r.code == 2) << r.describe();
  EXPECT_EQ(line_count(r.err), 1u) << r.describe();
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;
  EXPECT_EQ(table_difference(before, read_table(dir)), "");
  // A non-empty folder that is not a ledger is not overwritten either.
  const auto other = tmp / "notes";
  fs::create_directory(other);
  write_text(other / "keep.txt", "mine");
  const ChildResult o = run_jamlab({"run", cfg.string(), "--ledger", other.string(), "-q"}, tmp.path(), 60);
  EXPECT_TRUE(o.exited && o.code == 2) << o.describe();
  EXPECT_EQ(read_text(other / "keep.txt"), "mine");
}

TEST(BadInput, VerbsOnAFolderThatIsNotALedger) {
  TempDir tmp("badinput");
  const auto plain = tmp / "plain";
  fs::create_directory(plain);
  write_text(plain / "readme.txt", "not a ledger");
  for (const auto& dir : {plain, tmp / "absent.ledger"})
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"resume", dir.string()}, std::vector<std::string>{"inspect", dir.string()},
          std::vector<std::string>{"verify", dir.string()},
          std::vector<std::string>{"replay", dir.string(), "--step", "1"},
          std::vector<std::string>{"branch", dir.string(), "--step", "0", "--out", (tmp / "b.ledger").string()}}) {
      const ChildResult r = run_jamlab(args, tmp.path(), 60);
      EXPECT_TRUE(r.exited && r.code == 2) << args[0] << " " << dir << ": " << r.describe();
      EXPECT_EQ(line_count(r.err), 1u) << r.describe();
      EXPECT_NE(r.err.find(dir.string()), std::string::npos) << r.err;
    }
  EXPECT_FALSE(fs::exists(tmp / "absent.ledger")) << "resume must not create a ledger";
  EXPECT_FALSE(fs::exists(tmp / "b.ledger"));
  EXPECT_EQ(read_text(plain / "readme.txt"), "not a ledger");
}

TEST(BadInput, CommandLineErrorsAreExitTwo) {
  TempDir tmp("badinput");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{}, std::vector<std::string>{"frobnicate"}, std::vector<std::string>{"run"},
        std::vector<std::string>{"run", "x.json"}, std::vector<std::string>{"replay", "x.ledger"},
        std::vector<std::string>{"run", "x.json", "--ledger", "y", "--threads", "-3"}}) {
    const ChildResult r = run_jamlab(args, tmp.path(), 60);
    EXPECT_TRUE(r.exited && r.code == 2) << (args.empty() ? "(no arguments)" : args[0]) << ": " << r.describe();
  }
  const ChildResult h = run_jamlab({"run", "--help"}, tmp.path(), 60);
  EXPECT_TRUE(h.exited && h.code == 0) << h.describe();
  const ChildResult d = run_jamlab({"config", "--defaults"}, tmp.path(), 60);
  EXPECT_TRUE(d.exited && d.code == 0) << d.describe();
  EXPECT_NE(d.out.find("\"bulk_margin_diameters\""), std::string::npos);
}

// Regression guard for a fixed bug (experiments/protocols/sedimentation.cpp, insertion_lattice, lines 29-33):
// the insertion lattice enumerated every site of one full layer of the
// cylinder, (2m+1)^2 candidates with m = reach / (2R (1 + gap)), however few
// grains were inserted. A valid config of 20 grains in a 1 km cylinder asked
// for ~3e10 sites (~0.5 TB): with the address space capped at 1 GiB jamlab
// died with "std::bad_alloc" (exit 1); uncapped it drove the machine into the
// OOM killer. The layer is now capped at what `grains` sites need (filled from
// the middle). Expected: a valid run (exit 0), or exit 2 naming container.radius.
TEST(Robustness, WideContainerWithFewGrainsRunsInBoundedMemory) {
  TempDir tmp("wide");
  json c = quick_config();
  c["container"]["radius"] = 1000.0;
  const auto cfg = tmp / "wide.json";
  write_text(cfg, c.dump(2));
  const auto dir = tmp / "x.ledger";
  const ChildResult r =
      // 1 GiB of address space: twice what a normal small run needs (the
      // binary, HDF5, OpenMP), and little enough that the runaway fails fast
      // without crowding the other tests of a shared CI machine.
      run_jamlab_limited({"run", cfg.string(), "--ledger", dir.string(), "-q"}, tmp.path(), 60, 1 << 20);
  ASSERT_FALSE(r.signaled || r.timed_out) << r.describe();
  if (r.code == 2) {
    EXPECT_EQ(line_count(r.err), 1u) << r.describe();
    EXPECT_NE(r.err.find("container.radius"), std::string::npos) << r.describe();
    EXPECT_FALSE(fs::exists(dir));
  } else {
    EXPECT_EQ(r.code, 0) << "20 grains in a wide cylinder: " << r.describe();
  }
}

}  // namespace
