// Branch: a branch from step K with the parent's seed and parameters
// reproduces the parent's steps K+1.. exactly; another seed draws other
// removals; lineage is recorded (issue 4, "Tests").
#include <gtest/gtest.h>

#include <sstream>

#include "cli_harness.hpp"
#include "experiments/config.hpp"
#include "experiments/setup.hpp"
#include "ledger/ledger.hpp"

namespace {

using namespace jamlab;
using namespace jamlab::experiments::test;

constexpr std::int64_t kRemovals = 5;
constexpr std::int64_t kFrom = 2;  // branch point K

TEST(Branch, SameSeedReproducesTheParentAndAnotherSeedDiffersAndLineageIsRecorded) {
  TempDir tmp("branch");
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, tiny_config(70, kRemovals).dump(2));
  const auto parent_dir = tmp / "parent.ledger";
  const ChildResult p = run_jamlab({"run", cfg.string(), "--ledger", parent_dir.string(), "-q"}, tmp.path());
  ASSERT_TRUE(p.exited && p.code == 0) << p.describe();
  const auto parent = read_table(parent_dir);
  ASSERT_EQ(parent.size(), static_cast<std::size_t>(kRemovals + 1));
  const std::string parent_id = ledger::Ledger::open(parent_dir).provenance().ledger_id;

  // Same seed, no overrides: the branch runs the parent's remaining removals.
  const auto same_dir = tmp / "same.ledger";
  const ChildResult b = run_jamlab(
      {"branch", parent_dir.string(), "--step", std::to_string(kFrom), "--out", same_dir.string(), "-q"}, tmp.path());
  ASSERT_TRUE(b.exited && b.code == 0) << b.describe();
  const auto same = read_table(same_dir);
  ASSERT_EQ(same.size(), parent.size() - kFrom) << "the branch should run removals " << kFrom + 1 << ".."
                                                 << kRemovals;
  // Branch step j is parent step K + j in everything the physics decides.
  // (Step hashes differ by design: the branch's chain starts from its own
  // step 0, whose parent hash is the parent's step K hash.)
  // Step 0 of a branch is a copy of the parent's state K (its record is the
  // branch's own): compare the state there, and every reproducible field from
  // step 1 on (table_difference ignores the step numbers themselves).
  EXPECT_EQ(same[0].state_hash, parent[kFrom].state_hash);
  EXPECT_EQ(same[0].grains, parent[kFrom].grains);
  EXPECT_EQ(table_difference(std::vector<StepRow>(parent.begin() + kFrom + 1, parent.end()),
                             std::vector<StepRow>(same.begin() + 1, same.end()), false),
            "");
  EXPECT_EQ(same[0].parent_hash, parent[kFrom].step_hash)
      << "branch step 0 must record the parent's step " << kFrom << " hash";
  for (std::size_t j = 1; j < same.size(); ++j) {
    EXPECT_EQ(same[j].parent_hash, same[j - 1].step_hash) << "hash chain broken at branch step " << j;
    EXPECT_NE(same[j].step_hash, parent[kFrom + j].step_hash) << "branch step " << j;
  }
  const ChildResult v = run_jamlab({"verify", same_dir.string()}, tmp.path(), 60);
  EXPECT_TRUE(v.exited && v.code == 0) << v.describe();

  // Lineage, human-readable: inspect names the parent ledger's id.
  const ChildResult ins = run_jamlab({"inspect", same_dir.string()}, tmp.path(), 60);
  ASSERT_TRUE(ins.exited && ins.code == 0) << ins.describe();
  EXPECT_NE(ins.out.find(parent_id), std::string::npos) << ins.out;
  // ... and machine-readable: two entries, this ledger then its parent.
  const ChildResult js = run_jamlab({"inspect", same_dir.string(), "--json"}, tmp.path(), 60);
  ASSERT_TRUE(js.exited && js.code == 0) << js.describe();
  const auto j = nlohmann::json::parse(js.out);
  ASSERT_EQ(j.at("lineage").size(), 2u) << js.out;
  EXPECT_EQ(j["lineage"][0]["ledger_id"], ledger::Ledger::open(same_dir).provenance().ledger_id);
  EXPECT_EQ(j["lineage"][1]["ledger_id"], parent_id);
  EXPECT_EQ(j["lineage"][1]["branched_at"], kFrom);
  EXPECT_EQ(j["lineage"][1]["found"], true);
  ASSERT_EQ(j.at("steps").size(), same.size());
  for (std::size_t k = 0; k < same.size(); ++k) {
    EXPECT_EQ(j["steps"][k]["state_hash"], same[k].state_hash.hex());
    EXPECT_EQ(j["steps"][k]["step_hash"], same[k].step_hash.hex());
  }

  // Another seed: another removal sequence (70 grains, 3 draws: the chance
  // that all three coincide is ~3e-6, and the seeds are fixed).
  const auto other_dir = tmp / "other.ledger";
  const ChildResult o = run_jamlab({"branch", parent_dir.string(), "--step", std::to_string(kFrom), "--out",
                                    other_dir.string(), "--seed", "99", "-q"},
                                   tmp.path());
  ASSERT_TRUE(o.exited && o.code == 0) << o.describe();
  const auto other = read_table(other_dir);
  ASSERT_EQ(other.size(), same.size());
  EXPECT_EQ(other[0].state_hash, parent[kFrom].state_hash);
  bool differs = false;
  for (std::size_t k = 1; k < other.size(); ++k) differs |= other[k].removed_id != same[k].removed_id;
  EXPECT_TRUE(differs) << "--seed 99 removed the same grains as the parent's seed";
  EXPECT_EQ(experiments::parse_config(ledger::Ledger::open(other_dir).config()).seed, 99u);
}

TEST(Branch, OverridesAndNoRunAndBadArgumentsLeaveNoHalfCreatedBranch) {
  TempDir tmp("branch-set");
  const auto cfg = tmp / "tiny.json";
  write_text(cfg, tiny_config(60, 2).dump(2));
  const auto parent_dir = tmp / "parent.ledger";
  const ChildResult p = run_jamlab({"run", cfg.string(), "--ledger", parent_dir.string(), "-q"}, tmp.path());
  ASSERT_TRUE(p.exited && p.code == 0) << p.describe();
  const auto parent = read_table(parent_dir);

  // --set and --no-run: a one-step branch holding parent step 1 and the new μ.
  const auto set_dir = tmp / "set.ledger";
  const ChildResult s = run_jamlab({"branch", parent_dir.string(), "--step", "1", "--out", set_dir.string(), "--set",
                                    "campaign.friction=0.3", "--no-run", "-q"},
                                   tmp.path(), 60);
  ASSERT_TRUE(s.exited && s.code == 0) << s.describe();
  const auto led = ledger::Ledger::open(set_dir);
  EXPECT_EQ(led.steps(), 1);
  EXPECT_EQ(led.summary(0).state_hash, parent[1].state_hash);
  const auto c = experiments::parse_config(led.config());
  EXPECT_EQ(c.campaign.medium.friction, 0.3);
  EXPECT_EQ(c.campaign.removals, 1) << "the branch continues to the parent's count";
  EXPECT_EQ(c.campaign.rng_step_offset, 1);

  // Bad input: exit 2, one line, and no branch folder left behind.
  struct Bad {
    std::vector<std::string> extra;
    std::string mentions;
  };
  const std::vector<Bad> bad = {
      {{"--step", "9"}, "step 9"},
      {{"--step", "-1"}, "step -1"},
      {{"--step", "1", "--set", "campaign.fricton=0.3"}, "did you mean \"campaign.friction\""},
      {{"--step", "1", "--set", "campaign.friction=-1"}, "campaign.friction"},
      {{"--step", "1", "--set", "grains=3"}, "grains"},
      {{"--step", "1", "--set", "=3"}, "key=value"},
  };
  int n = 0;
  for (const auto& b : bad) {
    const auto out = tmp / ("bad-" + std::to_string(n++) + ".ledger");
    std::vector<std::string> args = {"branch", parent_dir.string(), "--out", out.string(), "-q"};
    args.insert(args.end(), b.extra.begin(), b.extra.end());
    const ChildResult r = run_jamlab(args, tmp.path(), 60);
    EXPECT_TRUE(r.exited && r.code == 2) << b.mentions << ": " << r.describe();
    EXPECT_EQ(line_count(r.err), 1u) << r.describe();
    EXPECT_NE(r.err.find(b.mentions), std::string::npos) << r.describe();
    EXPECT_FALSE(fs::exists(out)) << "a failed branch left " << out;
  }
  // An existing target is refused, and left alone.
  const ChildResult again = run_jamlab(
      {"branch", parent_dir.string(), "--step", "1", "--out", set_dir.string(), "--no-run", "-q"}, tmp.path(), 60);
  EXPECT_TRUE(again.exited && again.code == 2) << again.describe();
  EXPECT_EQ(ledger::Ledger::open(set_dir).summary(0).state_hash, parent[1].state_hash);
}

/// A parent ledger holding only a quick, uncertified step 0 of 20 grains.
void quick_parent(const TempDir& tmp, const fs::path& parent_dir) {
  nlohmann::json c = tiny_config(20, 0);
  c["container"]["radius"] = 0.02;
  c["preparation"]["max_time"] = 0.01;
  const auto cfg = tmp / "quick.json";
  write_text(cfg, c.dump(2));
  const ChildResult p = run_jamlab({"run", cfg.string(), "--ledger", parent_dir.string(), "-q"}, tmp.path(), 60);
  ASSERT_TRUE(p.exited && p.code == 0) << p.describe();
}

// Regression guard for a fixed bug (experiments/config.cpp, apply_override, line ~403): the value of
// --set is parsed with nlohmann::json::parse, and only json::parse_error was
// caught; a number beyond the double range ("1e400") throws json::out_of_range
// (406), which escaped to main()'s std::exception handler: exit 1 ("run
// failed") and a message that named no key, instead of exit 2. Same root cause
// as ConfigErrors/NumberOverflowIsBadInput. Fixed: apply_override (and
// parse_config) catch json::exception and rethrow a ConfigError naming the key.
TEST(Branch, SetNumberOverflowIsBadInput) {
  TempDir tmp("branch-overflow");
  const fs::path parent_dir = tmp / "parent.ledger";
  ASSERT_NO_FATAL_FAILURE(quick_parent(tmp, parent_dir));
  const auto out = tmp / "b.ledger";
  const ChildResult r = run_jamlab({"branch", parent_dir.string(), "--step", "0", "--out", out.string(), "--set",
                                    "campaign.friction=1e400", "--no-run", "-q"},
                                   tmp.path(), 60);
  EXPECT_TRUE(r.exited && r.code == 2) << r.describe();
  EXPECT_EQ(line_count(r.err), 1u) << r.describe();
  EXPECT_NE(r.err.find("campaign.friction"), std::string::npos) << r.describe();
  EXPECT_FALSE(fs::exists(out));
}

/// The base time step of a stored state: the adaptive step (on by default
/// for spheres) may have grown the current one above it.
double base_step(const core::Checkpoint& cp) { return cp.base_dt > 0.0 ? cp.base_dt : cp.dt; }

TEST(Branch, DtFractionOnAStoredPackingIsFlaggedAndAnExplicitDtIsApplied) {
  // A stored packing keeps its dt: integration.dt_fraction on a branch
  // changes nothing and says so; integration.dt changes the step.
  TempDir tmp("branch-dt");
  const fs::path parent_dir = tmp / "parent.ledger";
  ASSERT_NO_FATAL_FAILURE(quick_parent(tmp, parent_dir));
  const double parent_dt = base_step(ledger::Ledger::open(parent_dir).read_state(0));
  const auto frac = tmp / "frac.ledger";
  const ChildResult r = run_jamlab({"branch", parent_dir.string(), "--step", "0", "--out", frac.string(), "--set",
                                    "integration.dt_fraction=0.04", "--set", "campaign.removals=1", "-q"},
                                   tmp.path(), 60);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  EXPECT_NE((r.out + r.err).find("integration.dt_fraction does not change"), std::string::npos) << r.describe();
  EXPECT_EQ(base_step(ledger::Ledger::open(frac).read_state(1)), parent_dt);
  const auto dt = tmp / "dt.ledger";
  std::ostringstream half;
  half.precision(17);
  half << 0.5 * parent_dt;
  const ChildResult e = run_jamlab({"branch", parent_dir.string(), "--step", "0", "--out", dt.string(), "--set",
                                    "integration.dt=" + half.str(), "--set",
                                    "campaign.removals=1", "-q"},
                                   tmp.path(), 60);
  ASSERT_TRUE(e.exited && e.code == 0) << e.describe();
  EXPECT_EQ((e.out + e.err).find("dt_fraction"), std::string::npos) << e.describe();
  EXPECT_EQ(base_step(ledger::Ledger::open(dt).read_state(1)), 0.5 * parent_dt);
}

}  // namespace

namespace {

using namespace jamlab;

/// A ledger written before `stability.constrained_contacts` existed was
/// certified with the two-contact rule; parse_stored_config keeps that rule so
/// resume, branch and replay run the code the ledger was made with, while a
/// fresh config (and a ledger that names the key) gets the value it says.
TEST(StoredConfig, KeysNewerThanTheLedgerKeepTheOldRule) {
  nlohmann::json j = nlohmann::json::parse(experiments::to_json(experiments::Config{}));
  EXPECT_EQ(experiments::parse_config(j.dump()).stability.constrained_contacts, 3);
  EXPECT_EQ(experiments::parse_stored_config(j.dump()).stability.constrained_contacts, 3);
  j["stability"]["constrained_contacts"] = 4;
  EXPECT_EQ(experiments::parse_stored_config(j.dump()).stability.constrained_contacts, 4);
  j["stability"].erase("constrained_contacts");
  EXPECT_EQ(experiments::parse_stored_config(j.dump()).stability.constrained_contacts, 2);
  EXPECT_EQ(experiments::parse_config(j.dump()).stability.constrained_contacts, 3);
  // Before free_force_ratio existed every grain was held to max_force_ratio.
  j["stability"]["max_force_ratio"] = 0.02;
  EXPECT_EQ(experiments::parse_stored_config(j.dump()).stability.free_force_ratio, 0.1);
  j["stability"].erase("free_force_ratio");
  EXPECT_EQ(experiments::parse_stored_config(j.dump()).stability.free_force_ratio, 0.02);
  EXPECT_EQ(experiments::parse_config(j.dump()).stability.free_force_ratio, 0.1);
  // The active set's later keys: no guard, no wake radius, no turn bound
  // before they existed; a fresh config gets the documented defaults.
  j["integration"]["active_set"]["avalanche_kinetic"] = 1e-4;
  j["integration"]["active_set"]["removal_wake_radii"] = 6.0;
  j["integration"]["active_set"]["rest_rotation"] = true;
  const auto named = experiments::parse_stored_config(j.dump()).integration.active_set;
  EXPECT_EQ(named.avalanche_kinetic, 1e-4);
  EXPECT_EQ(named.removal_wake_radii, 6.0);
  EXPECT_TRUE(named.rest_rotation);
  for (const char* key : {"avalanche_kinetic", "removal_wake_radii", "rest_rotation"})
    j["integration"]["active_set"].erase(key);
  const auto old = experiments::parse_stored_config(j.dump()).integration.active_set;
  EXPECT_EQ(old.avalanche_kinetic, 0.0);
  EXPECT_EQ(old.removal_wake_radii, 0.0);
  EXPECT_FALSE(old.rest_rotation);
  const auto fresh = experiments::parse_config(j.dump()).integration.active_set;
  EXPECT_EQ(fresh.avalanche_kinetic, 0.0);
  EXPECT_EQ(fresh.removal_wake_radii, 0.0);
  EXPECT_TRUE(fresh.rest_rotation);
}

/// The cost levers default on for sphere scenes where a config does not name
/// them, off for superellipsoids, off in a ledger stored before the keys;
/// a named choice is kept; the sedimentation runs without them unless
/// preparation.full_dynamics is false (docs/physics.md).
TEST(StoredConfig, CostLeversDefaultOnForSpheresOffForShapesAndOldLedgers) {
  const nlohmann::json spheres = {{"grains", {{"count", 10}, {"radius", 0.005}}}};
  const experiments::Config c = experiments::parse_config(spheres.dump());
  EXPECT_TRUE(c.integration.adaptive.enabled);
  EXPECT_TRUE(c.integration.active_set.enabled);
  EXPECT_TRUE(c.preparation.full_dynamics);
  const experiments::Setup s = experiments::resolve(c);
  EXPECT_TRUE(s.campaign.integration.adaptive.enabled);
  EXPECT_TRUE(s.campaign.integration.active_set.enabled);
  EXPECT_FALSE(s.preparation.integration.adaptive.enabled);
  EXPECT_FALSE(s.preparation.integration.active_set.enabled);

  nlohmann::json named = spheres;
  named["integration"] = {{"adaptive", {{"enabled", false}}}, {"active_set", {{"enabled", false}}}};
  named["preparation"] = {{"full_dynamics", false}};
  const experiments::Config off = experiments::parse_config(named.dump());
  EXPECT_FALSE(off.integration.adaptive.enabled);
  EXPECT_FALSE(off.integration.active_set.enabled);
  named["integration"]["adaptive"]["enabled"] = true;
  const experiments::Setup prep_too = experiments::resolve(experiments::parse_config(named.dump()));
  EXPECT_TRUE(prep_too.preparation.integration.adaptive.enabled);

  const nlohmann::json shapes = {{"grains",
                                  {{"count", 10},
                                   {"shape", "superellipsoid"},
                                   {"semi_axes", {0.005, 0.005, 0.0035}},
                                   {"exponent", 2.0}}},
                                 {"container", {{"kind", "periodic_box"}, {"size_x", 0.05}, {"size_y", 0.05}}}};
  const experiments::Config e = experiments::parse_config(shapes.dump());
  EXPECT_FALSE(e.integration.adaptive.enabled);
  EXPECT_FALSE(e.integration.active_set.enabled);

  // A stored config lists every key it knew: one written before the levers
  // (and preparation.full_dynamics) existed ran full dynamics, with the
  // preparation under whatever integration said.
  nlohmann::json stored = nlohmann::json::parse(experiments::to_json(c));
  EXPECT_TRUE(experiments::parse_stored_config(stored.dump()).integration.active_set.enabled);
  stored["integration"].erase("adaptive");
  stored["integration"].erase("active_set");
  stored["preparation"].erase("full_dynamics");
  const experiments::Config old = experiments::parse_stored_config(stored.dump());
  EXPECT_FALSE(old.integration.adaptive.enabled);
  EXPECT_FALSE(old.integration.active_set.enabled);
  EXPECT_FALSE(old.preparation.full_dynamics);
}

}  // namespace
