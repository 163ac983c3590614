// What README.md tells a new user to run (issue 20, item 3): every shipped
// example config parses (the folder is globbed at test time, so a new
// example is covered without editing this file); the main job's verbs
// (`run`, `report`, `inspect`) on a scene derived from spheres-quick.json but
// small enough for CI; and `jamlab sediment`.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "cli_harness.hpp"
#include "experiments/config.hpp"
#include "ledger/ledger.hpp"

#ifndef JAMLAB_EXAMPLES_DIR
#error "JAMLAB_EXAMPLES_DIR (the examples/ folder) must be defined by the build"
#endif

namespace {

using namespace jamlab::experiments::test;
using json = nlohmann::json;
namespace ex = jamlab::experiments;
namespace ledger = jamlab::ledger;

std::vector<fs::path> example_configs() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(JAMLAB_EXAMPLES_DIR))
    if (e.is_regular_file() && e.path().extension() == ".json" &&
        !json::parse(read_text(e.path()), nullptr, false).contains("base"))  // sweep specs: sweep_test.cpp
      out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

/// The value at a dotted path of the example's own JSON, or `fallback` (the
/// parser's default) when the example does not set it.
template <typename T>
T raw(const json& j, const std::string& path, T fallback) {
  std::string pointer = "/" + path;
  for (char& ch : pointer) ch = ch == '.' ? '/' : ch;
  const json::json_pointer p(pointer);
  return j.contains(p) ? j.at(p).get<T>() : fallback;
}

TEST(Examples, EveryExampleConfigParses) {
  const auto files = example_configs();
  // README.md's table lists six; more is fine, fewer means the glob is broken.
  ASSERT_GE(files.size(), 6u) << "no example configs found in " << JAMLAB_EXAMPLES_DIR;
  const ex::Config defaults;
  for (const auto& f : files) {
    SCOPED_TRACE(f.filename().string());
    ex::Config c;
    ASSERT_NO_THROW(c = ex::load_config(f.string()));
    // The parse kept what the file says (read independently with nlohmann).
    const json j = json::parse(read_text(f));
    EXPECT_EQ(c.seed, raw<std::uint64_t>(j, "seed", defaults.seed));
    EXPECT_EQ(c.grains.count, raw<std::int64_t>(j, "grains.count", defaults.grains.count));
    EXPECT_EQ(ex::name_of(c.grains.shape), raw<std::string>(j, "grains.shape", ex::name_of(defaults.grains.shape)));
    EXPECT_EQ(c.campaign.removals, raw<std::int64_t>(j, "campaign.removals", defaults.campaign.removals));
    EXPECT_EQ(c.campaign.medium.friction, raw<double>(j, "campaign.friction", defaults.campaign.medium.friction));
    EXPECT_EQ(ex::name_of(c.container.kind), raw<std::string>(j, "container.kind", ex::name_of(defaults.container.kind)));
    // The parser is strict: the same file with one unknown key is refused,
    // so a config that parses here is one jamlab reads as written.
    json spoiled = j;
    spoiled["grains"]["cuont"] = 1;
    EXPECT_THROW(ex::parse_config(spoiled.dump()), ex::ConfigError);
  }
}

/// CSV rows (after the header) of `p`, split at commas.
std::vector<std::vector<std::string>> csv_rows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(p));
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

TEST(Examples, MainJobOfTheReadmeOnASmallerScene) {
  // examples/spheres-quick.json with fewer grains, a narrower cylinder,
  // 3 removals and shorter time limits; every other key as shipped.
  json c = json::parse(read_text(fs::path(JAMLAB_EXAMPLES_DIR) / "spheres-quick.json"));
  c["grains"]["count"] = 60;
  c["container"]["radius"] = 0.02;
  c["preparation"]["max_time"] = 0.6;
  c["campaign"]["removals"] = 3;
  c["campaign"]["max_relax_time"] = 0.2;
  c["measure"]["bulk_margin_diameters"] = 1;
  TempDir tmp("mainjob");
  const auto cfg = tmp / "quick.json";
  write_text(cfg, c.dump(2));
  const auto dir = tmp / "quick.ledger", rep = tmp / "quick-report";
  const ChildResult run = run_jamlab({"run", cfg.string(), "--ledger", dir.string()}, tmp.path(), 240);
  ASSERT_TRUE(run.exited && run.code == 0) << run.describe();
  EXPECT_NE((run.out + run.err).find("campaign complete: 4 steps"), std::string::npos) << run.describe();
  const auto led = ledger::Ledger::open(dir, ledger::Mode::Read);
  ASSERT_EQ(led.steps(), 4);
  EXPECT_EQ(ex::parse_stored_config(led.config()).grains.count, 60);

  const ChildResult r = run_jamlab({"report", dir.string(), "--out", rep.string()}, tmp.path(), 240);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const std::string md = read_text(rep / "report.md");
  EXPECT_NE(md.find(led.provenance().ledger_id), std::string::npos) << "report.md lacks the ledger's provenance";
  for (const char* fig : {"phi_vs_removed", "removed_z", "displacement_vs_z", "z_vs_removed"})
    EXPECT_TRUE(fs::exists(rep / (std::string(fig) + ".csv"))) << fig;
  // Fig. 3's data are the ledger's φ, one row per step.
  const auto rows = csv_rows(rep / "phi_vs_removed.csv");
  ASSERT_EQ(rows.size(), 4u) << read_text(rep / "phi_vs_removed.csv");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(rows[k].size(), 4u);
    EXPECT_EQ(rows[k][2], std::to_string(k));
    EXPECT_NEAR(std::stod(rows[k][3]), led.summary(static_cast<std::int64_t>(k)).phi_after, 1e-8) << "step " << k;
  }

  const ChildResult i = run_jamlab({"inspect", dir.string()}, tmp.path(), 60);
  ASSERT_TRUE(i.exited && i.code == 0) << i.describe();
  // The step table: a header and one row per step, each with its hash prefix.
  for (std::int64_t k = 0; k < 4; ++k)
    EXPECT_NE(i.out.find(led.summary(k).state_hash.hex().substr(0, 16)), std::string::npos) << i.out;
}

/// The number after "packing fraction (...): " in sediment's output, NaN when absent.
double printed_phi(const std::string& out, std::size_t* grains) {
  const auto at = out.find("packing fraction");
  if (at == std::string::npos) return std::nan("");
  const auto colon = out.find("): ", at);
  const auto semi = out.find("; ", at);
  if (colon == std::string::npos || semi == std::string::npos) return std::nan("");
  *grains = std::stoul(out.substr(semi + 2));
  return std::stod(out.substr(colon + 3));
}

TEST(Sediment, PrintsAPlausibleBulkPackingFraction) {
  // 300 spheres (R = 5 mm) in a cylinder of radius 3.5 cm, a soft contact
  // (k_n = 1e4 N/m, three times the default time step) and strong damping
  // (e = 0.2), so they settle in seconds: the bulk region (centres two
  // diameters from wall, floor and free surface) then holds about 20 grains.
  // A poured frictional packing lies between random loose (0.55) and random
  // close (0.64) packing; the centre count over so few grains adds about
  // ±0.07 (one grain in 20 is 5 %).
  TempDir tmp("sediment");
  const ChildResult r = run_jamlab({"sediment", "--grains", "300", "--container-radius", "0.035", "--kn", "1e4",
                                    "--restitution", "0.2", "--max-time", "1.5", "-q"},
                                   tmp.path(), 280);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  std::size_t grains = 0;
  const double phi = printed_phi(r.out, &grains);
  ASSERT_TRUE(std::isfinite(phi)) << r.out;
  EXPECT_GE(grains, 10u) << r.out;
  EXPECT_GT(phi, 0.50) << r.out;
  EXPECT_LT(phi, 0.72) << r.out;
  EXPECT_NE(r.out.find("state hash: "), std::string::npos) << r.out;
}

TEST(Sediment, BadOptionsExitTwoWithOneLine) {
  TempDir tmp("sediment-bad");
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"sediment", "--max-time", "nan"},
           {"sediment", "--grains", "0"},
           {"sediment", "--restitution", "2"},
           {"sediment", "--radius", "inf"},
           {"sediment", "--frobnicate"},
           {"sediment", "--grains"},
           // Finite and in range alone, but the spheres do not fit the cylinder.
           {"sediment", "--radius", "0.05", "--container-radius", "0.04"},
       }) {
    const ChildResult r = run_jamlab(args, tmp.path(), 60);
    EXPECT_TRUE(r.exited && r.code == 2) << args[1] << ": " << r.describe();
    EXPECT_EQ(line_count(r.err), 1u) << args[1] << ": " << r.describe();
  }
}

}  // namespace
