// Sweeps (`jamlab sweep ...`, issue 19): plan errors, plan stability, the
// local executor (ledgers, skips, retries) and a killed task resumed
// bit-exactly, judged against plain `jamlab run`s of the tasks' configs and
// against the spheroid geometry computed here.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <sstream>
#include <set>
#include <thread>

#include "cli_harness.hpp"
#include "experiments/config.hpp"
#include "experiments/sweep/fig2.hpp"

namespace jamlab::experiments::test {
namespace {

using nlohmann::json;

/// A spec of tiny tasks: 30 spheres, `removals` removals, grid over the
/// removal count, two protocols (preparation friction), two seeds.
json tiny_spec(std::int64_t grains = 30) {
  json base = tiny_config(grains, 1, 3);
  return {{"base", base},
          {"grid", {{"campaign.removals", {0, 1}}}},
          {"protocols", {{"rough", {{"preparation.friction", 0.5}}}, {"smooth", {{"preparation.friction", 0.0}}}}},
          {"seeds", {1, 2}}};
}

ChildResult plan(const json& spec, const fs::path& out, TempDir& tmp, const std::string& name = "spec.json") {
  write_text(tmp / name, spec.dump(1));
  return run_jamlab({"sweep", "plan", (tmp / name).string(), "--out", out.string()}, tmp.path());
}

json sweep_json(const fs::path& dir) { return json::parse(read_text(dir / "sweep.json")); }

TEST(Sweep, BadSpecsAreOneLineAndExit2) {
  TempDir tmp("sweep-bad");
  struct Case {
    std::string name;
    std::function<void(json&)> edit;
    std::string says;
  };
  const std::vector<Case> cases{
      {"unknown top key", [](json& s) { s["grids"] = json::object(); }, "unknown key \"grids\""},
      {"unknown config key", [](json& s) { s["grid"]["campaign.removal"] = {1, 2}; }, "campaign.removal"},
      {"grid value not a list", [](json& s) { s["grid"]["campaign.removals"] = 3; }, "non-empty list"},
      {"empty grid list", [](json& s) { s["grid"]["campaign.removals"] = json::array(); }, "non-empty list"},
      {"duplicate grid value", [](json& s) { s["grid"]["campaign.removals"] = {1, 1}; }, "lists 1 twice"},
      {"value the config refuses", [](json& s) { s["grid"]["campaign.removals"] = {1, -4}; }, "campaign.removals"},
      {"bad seed", [](json& s) { s["seeds"] = {1, -2}; }, "seed -2"},
      {"duplicate seed", [](json& s) { s["seeds"] = {1, 1}; }, "seed 1 is listed twice"},
      {"aspect ratio <= 0", [](json& s) { s["grid"]["grains.aspect_ratio"] = {0.5, 0}; }, "must be a number > 0"},
      {"aspect ratio and semi-axes",
       [](json& s) {
         s["grid"]["grains.aspect_ratio"] = {0.5};
         s["grid"]["grains.semi_axes"] = {{0.001, 0.001, 0.002}};
       },
       "the helper sets both"},
      {"protocol sets a grid key", [](json& s) { s["protocols"]["rough"]["campaign.removals"] = 2; },
       "which the grid also sets"},
      {"seed as a key", [](json& s) { s["protocols"]["rough"]["seed"] = 2; }, "\"seeds\" list"},
      {"no base", [](json& s) { s.erase("base"); }, "\"base\""},
      {"bad base", [](json& s) { s["base"]["grains"]["cuont"] = 3; }, "cuont"},
      {"key through a value", [](json& s) { s["grid"]["seed.x"] = json::array({1}); }, "\"seed\" is a value in the config"},
  };
  int i = 0;
  for (const auto& c : cases) {
    json spec = tiny_spec();
    c.edit(spec);
    const auto r = plan(spec, tmp / ("out-" + std::to_string(i++)), tmp);
    EXPECT_TRUE(r.exited && r.code == 2) << c.name << ": " << r.describe();
    EXPECT_EQ(line_count(r.err), 1u) << c.name << ": " << r.describe();
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.name << ": expected \"" << c.says << "\" in " << r.err;
  }
  // Not JSON at all.
  write_text(tmp / "broken.json", "{\"base\": ");
  const auto r = run_jamlab({"sweep", "plan", (tmp / "broken.json").string(), "--out", (tmp / "o").string()}, tmp.path());
  EXPECT_TRUE(r.exited && r.code == 2) << r.describe();
  EXPECT_EQ(line_count(r.err), 1u) << r.describe();
}

TEST(Sweep, PlanIsStableAndEachConfigIsTheBaseWithItsKeys) {
  TempDir tmp("sweep-plan");
  json spec = tiny_spec();
  spec["grid"]["grains.aspect_ratio"] = {0.5, 2.0};
  spec["equivalent_diameter"] = 0.008;
  ASSERT_EQ(plan(spec, tmp / "a", tmp).code, 0);
  ASSERT_EQ(plan(spec, tmp / "b", tmp).code, 0);
  const json a = sweep_json(tmp / "a"), b = sweep_json(tmp / "b");
  ASSERT_EQ(a["tasks"].size(), 2u * 2u * 2u * 2u);  // protocols x removals x aspect ratios x seeds
  EXPECT_EQ(a["tasks"], b["tasks"]);

  // Planning the same spec into the same folder changes nothing; another spec is refused.
  const auto again = plan(spec, tmp / "a", tmp);
  EXPECT_EQ(again.code, 0) << again.describe();
  EXPECT_NE(again.out.find("unchanged"), std::string::npos) << again.describe();
  json other = spec;
  other["seeds"] = {1, 2, 3};
  const auto refused = plan(other, tmp / "a", tmp);
  EXPECT_EQ(refused.code, 2) << refused.describe();

  // Each task's config: the base with the protocol's and grid point's keys,
  // as the config parser resolves it; the spheroid at the fixed volume.
  std::set<std::string> ids, hashes;
  for (const auto& t : a["tasks"]) {
    ids.insert(t["id"]);
    hashes.insert(t["config_hash"]);
    json expect = spec["base"];
    expect["seed"] = t["seed"];
    expect["preparation"]["friction"] = t["protocol"] == "rough" ? 0.5 : 0.0;
    expect["campaign"]["removals"] = t["values"]["campaign.removals"];
    const double alpha = t["values"]["grains.aspect_ratio"];
    const auto& axes = t["config"]["grains"]["semi_axes"];
    const double ax = axes[0], ay = axes[1], az = axes[2];
    EXPECT_EQ(ax, ay);
    EXPECT_NEAR(az / ax, alpha, 1e-12 * alpha) << t["id"];
    EXPECT_NEAR(std::cbrt(ax * ay * az), 0.004, 1e-15) << t["id"];
    expect["grains"]["shape"] = "superellipsoid";
    expect["grains"]["semi_axes"] = axes;
    EXPECT_EQ(json::parse(to_json(parse_config(expect.dump()))), t["config"]) << t["id"];
    EXPECT_EQ(json::parse(read_text(tmp / "a" / "tasks" / t["id"].get<std::string>() / "config.json")), t["config"]);
  }
  EXPECT_EQ(ids.size(), a["tasks"].size());
  EXPECT_EQ(hashes.size(), a["tasks"].size());
  EXPECT_TRUE(ids.count("rough_removals=1_aspect_ratio=0.5_s2")) << a["tasks"][0]["id"];
}

TEST(Sweep, RunWithTwoJobsWritesEveryLedgerAndARerunSkipsThem) {
  TempDir tmp("sweep-run");
  json spec = tiny_spec();
  spec["protocols"].erase("smooth");
  ASSERT_EQ(plan(spec, tmp / "s", tmp).code, 0);
  const json p = sweep_json(tmp / "s");
  ASSERT_EQ(p["tasks"].size(), 4u);
  const auto r = run_jamlab({"sweep", "run", (tmp / "s").string(), "--jobs", "2"}, tmp.path(), 240);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  for (const auto& t : p["tasks"]) {
    const auto led = tmp / "s" / "tasks" / t["id"].get<std::string>() / "ledger";
    EXPECT_EQ(committed_steps(led), t["values"]["campaign.removals"].get<std::int64_t>() + 1) << t["id"];
  }
  // One task against a plain `jamlab run` of its config: the same ledger, bit for bit.
  const std::string id = "rough_removals=1_s2";
  const auto ref = run_jamlab({"run", (tmp / "s" / "tasks" / id / "config.json").string(), "--ledger",
                               (tmp / "ref").string(), "-q"},
                              tmp.path());
  ASSERT_EQ(ref.code, 0) << ref.describe();
  EXPECT_EQ(table_difference(read_table(tmp / "ref"), read_table(tmp / "s" / "tasks" / id / "ledger")), "");

  const auto st = run_jamlab({"sweep", "status", (tmp / "s").string()}, tmp.path());
  EXPECT_NE(st.out.find("4 tasks: 4 done, 0 running, 0 failed, 0 pending"), std::string::npos) << st.describe();
  const auto before = fs::last_write_time(tmp / "s" / "tasks" / id / "ledger" / "index.h5");
  const auto again = run_jamlab({"sweep", "run", (tmp / "s").string(), "--jobs", "2"}, tmp.path());
  ASSERT_EQ(again.code, 0) << again.describe();
  EXPECT_NE(again.out.find("4 done already, 0 running elsewhere, 0 to run"), std::string::npos) << again.describe();
  EXPECT_EQ(fs::last_write_time(tmp / "s" / "tasks" / id / "ledger" / "index.h5"), before);
  // `sweep task` on a complete task skips it too.
  const auto skip = run_jamlab({"sweep", "task", (tmp / "s").string(), id}, tmp.path());
  EXPECT_EQ(skip.code, 0) << skip.describe();
  EXPECT_NE(skip.out.find("complete; skipped"), std::string::npos) << skip.describe();
}

TEST(Sweep, ATaskPlannedBeforeAKeyExistedRunsAsTheCodeThatPlannedItDid) {
  // A plan written before `integration.adaptive` existed (the key taken out
  // of its stored config) runs its unstarted task as a stored ledger of that
  // age resumes: full dynamics, not today's default (on for spheres).
  TempDir tmp("sweep-old-plan");
  json spec = tiny_spec();
  spec["protocols"].erase("smooth");
  spec["seeds"] = {1};
  spec["grid"] = {{"campaign.removals", {1}}};
  ASSERT_EQ(plan(spec, tmp / "s", tmp).code, 0);
  json p = sweep_json(tmp / "s");
  ASSERT_EQ(p["tasks"].size(), 1u);
  ASSERT_TRUE(p["tasks"][0]["config"]["integration"]["adaptive"]["enabled"].get<bool>());
  p["tasks"][0]["config"]["integration"]["adaptive"].erase("enabled");
  write_text(tmp / "s" / "sweep.json", p.dump(1));
  const std::string id = p["tasks"][0]["id"];
  const fs::path task_config = tmp / "s" / "tasks" / id / "config.json";
  json old = json::parse(read_text(task_config));
  old["integration"]["adaptive"].erase("enabled");
  write_text(task_config, old.dump(1));
  const auto r = run_jamlab({"sweep", "task", (tmp / "s").string(), id, "-q"}, tmp.path(), 240);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const auto led = tmp / "s" / "tasks" / id / "ledger";
  const auto in = run_jamlab({"inspect", led.string(), "--json"}, tmp.path());
  ASSERT_EQ(in.code, 0) << in.describe();
  const json stored = json::parse(in.out)["config"];
  EXPECT_FALSE(stored["integration"]["adaptive"]["enabled"].get<bool>());
  // The independent run: `jamlab run` of the task's config with the key set
  // off by hand writes the same steps.
  json cfg = json::parse(read_text(task_config));
  cfg["integration"]["adaptive"]["enabled"] = false;
  write_text(tmp / "off.json", cfg.dump(1));
  const auto ref = run_jamlab({"run", (tmp / "off.json").string(), "--ledger", (tmp / "ref").string(), "-q"},
                              tmp.path());
  ASSERT_EQ(ref.code, 0) << ref.describe();
  EXPECT_EQ(table_difference(read_table(tmp / "ref"), read_table(led)), "");
}

TEST(Sweep, AKilledTaskIsReportedAndResumesBitExactly) {
  TempDir tmp("sweep-kill");
  json base = tiny_config(70, 5, 11);
  base["campaign"]["max_relax_time"] = 0.2;
  const json spec{{"base", base}, {"seeds", json::array({11})}};
  ASSERT_EQ(plan(spec, tmp / "s", tmp).code, 0);
  const std::string id = "default_s11";
  const fs::path led = tmp / "s" / "tasks" / id / "ledger";
  const auto ref = run_jamlab({"run", (tmp / "s" / "tasks" / id / "config.json").string(), "--ledger",
                               (tmp / "ref").string(), "-q"},
                              tmp.path());
  ASSERT_EQ(ref.code, 0) << ref.describe();
  {
    Child c({"sweep", "task", (tmp / "s").string(), id, "-q"}, tmp.path());
    while (c.running() && committed_steps(led) < 2) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    c.send(SIGKILL);
    const auto r = c.wait(60);
    ASSERT_TRUE(r.signaled) << "the task ended before it could be killed: " << r.describe();
  }
  const std::int64_t at = committed_steps(led);
  ASSERT_GE(at, 2);
  ASSERT_LT(at, 6) << "the kill came after the last step";
  const auto st = run_jamlab({"sweep", "status", (tmp / "s").string()}, tmp.path());
  EXPECT_NE(st.out.find("killed or lost during attempt 1"), std::string::npos) << st.describe();
  EXPECT_NE(st.out.find("1 tasks: 0 done, 0 running, 1 failed, 0 pending"), std::string::npos) << st.describe();

  const auto r = run_jamlab({"sweep", "run", (tmp / "s").string()}, tmp.path());
  ASSERT_EQ(r.code, 0) << r.describe();
  EXPECT_EQ(table_difference(read_table(tmp / "ref"), read_table(led)), "");
  const json status = json::parse(read_text(tmp / "s" / "tasks" / id / "status.json"));
  EXPECT_EQ(status["state"], "done");
  EXPECT_EQ(status["attempts"], 2);
}

TEST(Sweep, AFailingTaskIsRetriedThenReportedAndTheOthersRun) {
  TempDir tmp("sweep-fail");
  json spec = tiny_spec();
  spec["grid"]["campaign.removals"] = json::array({0});
  spec["seeds"] = json::array({5});
  // A stored packing that does not exist: valid config, a run that fails.
  spec["protocols"]["smooth"]["from"] = {{"ledger", (tmp / "no-such-ledger").string()}, {"step", 0}};
  ASSERT_EQ(plan(spec, tmp / "s", tmp).code, 0);
  const auto r = run_jamlab({"sweep", "run", (tmp / "s").string(), "--jobs", "2", "--retries", "2"}, tmp.path());
  EXPECT_TRUE(r.exited && r.code == 1) << r.describe();
  EXPECT_NE(r.out.find("FAILED smooth_removals=0_s5"), std::string::npos) << r.describe();
  const json bad = json::parse(read_text(tmp / "s" / "tasks" / "smooth_removals=0_s5" / "status.json"));
  EXPECT_EQ(bad["state"], "failed");
  EXPECT_EQ(bad["attempts"], 3);  // 1 + 2 retries
  EXPECT_EQ(bad["exit_code"], 2);
  EXPECT_EQ(committed_steps(tmp / "s" / "tasks" / "rough_removals=0_s5" / "ledger"), 1);
  const auto st = run_jamlab({"sweep", "status", (tmp / "s").string(), "--json"}, tmp.path());
  const json v = json::parse(st.out);
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0]["state"], "done");
  EXPECT_EQ(v[1]["state"], "failed");
}

TEST(Sweep, SlurmScriptIsAnArrayOfTheTasksNotDone) {
  TempDir tmp("sweep-slurm");
  json spec = tiny_spec();
  ASSERT_EQ(plan(spec, tmp / "s", tmp).code, 0);
  const auto r = run_jamlab({"sweep", "slurm", (tmp / "s").string(), "--partition", "debug", "--time", "0:10:00",
                             "--cpus", "2", "--max-parallel", "3"},
                            tmp.path());
  ASSERT_EQ(r.code, 0) << r.describe();
  const std::string s = read_text(tmp / "s" / "sweep.sbatch");
  EXPECT_NE(s.find("#SBATCH --array=0-7%3\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --partition=debug\n"), std::string::npos) << s;
  EXPECT_NE(s.find("#SBATCH --cpus-per-task=2\n"), std::string::npos) << s;
  EXPECT_NE(s.find("sweep task " + (tmp / "s").string() + " \"${ids[$SLURM_ARRAY_TASK_ID]}\" --threads 2"),
            std::string::npos)
      << s;
  const json p = sweep_json(tmp / "s");
  EXPECT_NE(s.find("  '" + p["tasks"][7]["id"].get<std::string>() + "'\n)"), std::string::npos) << s;
  const auto bad = run_jamlab({"sweep", "slurm", (tmp / "s").string(), "--time", "1:00\n#SBATCH"}, tmp.path());
  EXPECT_EQ(bad.code, 2) << bad.describe();
}

TEST(Sweep, TheExampleSpecsPlan) {
  TempDir tmp("sweep-examples");
  int specs = 0;
  for (const auto& e : fs::directory_iterator(JAMLAB_EXAMPLES_DIR)) {
    if (e.path().extension() != ".json") continue;
    const json j = json::parse(read_text(e.path()), nullptr, false);
    if (!j.contains("base")) continue;
    ++specs;
    const auto out = tmp / e.path().stem().string();
    const auto r = run_jamlab({"sweep", "plan", e.path().string(), "--out", out.string()}, tmp.path());
    ASSERT_EQ(r.code, 0) << e.path() << ": " << r.describe();
    const json p = sweep_json(out);
    // Both protocols at every aspect ratio and seed, each spheroid at the paper grain's volume.
    EXPECT_EQ(p["tasks"].size(), 2 * j["grid"]["grains.aspect_ratio"].size() * j["seeds"].size()) << e.path();
    for (const auto& t : p["tasks"]) {
      const auto& ax = t["config"]["grains"]["semi_axes"];
      EXPECT_NEAR(std::cbrt(ax[0].get<double>() * ax[1].get<double>() * ax[2].get<double>()), 0.00394, 1e-12);
      EXPECT_EQ(t["config"]["campaign"]["removals"], 0);
    }
  }
  EXPECT_GE(specs, 2);
}

TEST(Sweep, ReportDrawsPhiAgainstAspectRatioPerProtocolWithSeedScatter) {
  TempDir tmp("sweep-report");
  // A narrow column, so that 30 grains make three layers and a bulk region.
  json base = tiny_config(30, 0, 1);
  base["container"]["radius"] = 0.015;
  base["measure"]["bulk_margin_diameters"] = 0.5;
  base["preparation"]["max_time"] = 0.6;
  json spec{{"base", base},
            {"grid", {{"grains.aspect_ratio", {0.8, 1.25}}}},
            {"protocols", {{"a", json::object()}, {"b", {{"from", {{"ledger", (tmp / "none").string()}, {"step", 0}}}}}}},
            {"seeds", {1, 2}}};
  ASSERT_EQ(plan(spec, tmp / "s", tmp).code, 0);
  const auto r = run_jamlab({"sweep", "run", (tmp / "s").string(), "--jobs", "2", "--retries", "0"}, tmp.path(), 240);
  ASSERT_EQ(r.code, 1) << r.describe();  // protocol b fails
  const auto rep = run_jamlab({"report", (tmp / "s").string(), "--out", (tmp / "r").string()}, tmp.path());
  ASSERT_EQ(rep.code, 0) << rep.describe();
  // The CSV against φ of step 0 read from each ledger here, mean and sample sd over the two seeds.
  const std::string csv = read_text(tmp / "r" / "fig2_phi_vs_aspect.csv");
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "protocol,aspect_ratio,seeds,phi_mean,phi_sd,phis");
  int rows = 0;
  for (const char* alpha : {"0.8", "1.25"}) {
    std::getline(in, line);
    ++rows;
    const double p1 = read_table(tmp / "s" / "tasks" / (std::string("a_aspect_ratio=") + alpha + "_s1") / "ledger")[0].phi_after;
    const double p2 = read_table(tmp / "s" / "tasks" / (std::string("a_aspect_ratio=") + alpha + "_s2") / "ledger")[0].phi_after;
    const double mean = (p1 + p2) / 2, sd = std::abs(p1 - p2) / std::sqrt(2.0);
    char expect[128];
    std::snprintf(expect, sizeof expect, "a,%s,2,%.6f,%.6f,", alpha, mean, sd);
    EXPECT_EQ(line.substr(0, std::string(expect).size()), expect) << csv;
  }
  EXPECT_EQ(rows, 2);
  EXPECT_EQ(csv.find(",0.000000,"), std::string::npos) << "a packing without bulk tests nothing: " << csv;
  EXPECT_FALSE(std::getline(in, line)) << "protocol b has no packing and no row: " << csv;
  const std::string md = read_text(tmp / "r" / "report.md");
  EXPECT_NE(md.find("b_aspect_ratio=0.8_s1: no prepared packing yet (failed)"), std::string::npos) << md;
  EXPECT_NE(read_text(tmp / "r" / "tasks.csv").find("b_aspect_ratio=1.25_s2,b,2,1.25,failed,nan,"), std::string::npos);
}

TEST(Sweep, Fig2DrawsOneLinePerValueOfAnotherGridKeyInsteadOfAveragingOverIt) {
  TempDir tmp("sweep-fig2-lines");
  const json spec{{"base", tiny_config(30, 0, 1)},
                  {"grid", {{"grains.aspect_ratio", {0.8, 1.25}}, {"preparation.friction", {0.1, 0.5}}}},
                  {"protocols", {{"a", json::object()}}},
                  {"seeds", {1, 2}}};
  const auto tasks = sweep::expand(spec.dump(), tmp.path());
  ASSERT_EQ(tasks.size(), 8u);
  // φ by hand: 0.60 at μ = 0.1, 0.55 at μ = 0.5, plus 0.001 × seed.
  std::vector<sweep::TaskResult> results;
  for (const auto& t : tasks) {
    sweep::TaskResult r;
    r.protocol = t.protocol;
    r.line = sweep::fig2_line(t);
    r.seed = t.seed;
    r.alpha = sweep::aspect_ratio_of(t.config);
    r.phi = (t.values["preparation.friction"].get<double>() == 0.1 ? 0.60 : 0.55) + 0.001 * static_cast<double>(t.seed);
    results.push_back(r);
  }
  const auto pts = sweep::fig2_points(results);
  ASSERT_EQ(pts.size(), 4u);  // two lines of two aspect ratios each, not one line averaged over μ
  for (const auto& p : pts) {
    const bool low = p.protocol == "a preparation.friction=0.1";
    EXPECT_TRUE(low || p.protocol == "a preparation.friction=0.5") << p.protocol;
    EXPECT_NEAR(p.mean, (low ? 0.60 : 0.55) + 0.0015, 1e-12) << p.protocol << " at " << p.alpha;
    EXPECT_EQ(p.phis.size(), 2u);
  }
}

}  // namespace
}  // namespace jamlab::experiments::test
