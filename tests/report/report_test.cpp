// jamlab report and analyse on small real ledgers: every figure is a real
// PNG/SVG of the documented size, every CSV holds what the ledger's records
// (read through the C++ API, independently of the report code) say.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <map>

#include "ledger/ledger.hpp"
#include "report_test_support.hpp"

namespace jamlab::experiments::test {
namespace {

const char* const kFigures[] = {"phi_vs_removed", "removed_z", "displacement_vs_z", "z_vs_removed"};

/// The documented figure size (docs/cli.md): 960 x 640 pixels.
constexpr std::uint32_t kWidth = 960, kHeight = 640;

double num(const std::string& s) { return s == "nan" ? std::nan("") : std::stod(s); }

TEST(Report, SmallLedgerFiguresAndData) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot not installed (scripts/install-deps.sh installs it)";
  TempDir tmp("report");
  const fs::path led = make_ledger(tmp, "small.ledger", 60, 5);
  ASSERT_FALSE(led.empty());
  const fs::path out = tmp / "rep";
  const auto r = run_jamlab({"report", led.string(), "--out", out.string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();

  for (const char* f : kFigures) {
    const auto size = png_size(out / (std::string(f) + ".png"));
    ASSERT_TRUE(size) << f << ".png is not a PNG";
    EXPECT_EQ(size->first, kWidth) << f;
    EXPECT_EQ(size->second, kHeight) << f;
    const std::string svg = read_text(out / (std::string(f) + ".svg"));
    EXPECT_GT(svg.size(), 2000u) << f << ".svg is too small to hold a plot";
    EXPECT_NE(svg.find("<svg"), std::string::npos) << f;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << f << ".svg is truncated";
    EXPECT_NE(svg.find("<?xml"), std::string::npos) << f;
    EXPECT_EQ(xml_problem(svg), "") << f << ".svg is not well-formed";
    EXPECT_NE(xml_problem(svg.substr(0, svg.size() / 2)), "") << "the checker must reject half an SVG";
  }
  // Spheres have no χ_θ: Fig. 7 is not drawn, and report.md says why.
  EXPECT_FALSE(fs::exists(out / "chi_theta_vs_removed.png"));
  const std::string md = read_text(out / "report.md");
  EXPECT_NE(md.find("no χ_θ"), std::string::npos);
  for (const char* f : kFigures) EXPECT_NE(md.find(std::string("](") + f + ".png)"), std::string::npos) << f;

  // The data, against the records read through the ledger API.
  const auto l = ledger::Ledger::open(led, ledger::Mode::Read);
  EXPECT_NE(md.find(l.provenance().ledger_id), std::string::npos) << "provenance: ledger id";
  EXPECT_NE(md.find(l.provenance().git_describe), std::string::npos) << "provenance: code revision";
  const Csv phi = read_csv(out / "phi_vs_removed.csv");
  ASSERT_EQ(static_cast<std::int64_t>(phi.rows.size()), l.steps()) << "one row per step";
  std::map<std::int64_t, std::vector<double>> by_z;
  std::size_t rises = 0;  // avalanches
  for (std::int64_t k = 0; k < l.steps(); ++k) {
    const auto& rec = l.summary(k);
    const auto& row = phi.rows[static_cast<std::size_t>(k)];
    EXPECT_EQ(row[phi.col("ledger")], "small.ledger");
    EXPECT_EQ(std::stoll(row[phi.col("step")]), k);
    EXPECT_EQ(std::stoll(row[phi.col("removed")]), k) << "a root ledger's step k has removed k grains";
    EXPECT_NEAR(num(row[phi.col("phi")]), rec.phi_after, 1e-8);
    if (k >= 1 && rec.removed_z >= 0) by_z[rec.removed_z].push_back(rec.displacement_avg);
    if (k >= 1) {
      // Avalanche triggers of docs/analysis.md §6 with their documented
      // defaults, from the record and the stored displacements.
      const auto obs = l.read_observables(k);
      const auto st = l.read_state(k);
      double rmean = 0, dmax = 0;
      for (double r : st.grains.radius) rmean += r / static_cast<double>(st.grains.size());
      std::int64_t moved = 0;  // |d| > R̄/10
      for (const auto& d : obs.displacement) {
        const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        dmax = std::max(dmax, len);
        if (len > 0.1 * rmean) ++moved;
      }
      if (rec.phi_after - rec.phi_before > 1e-4 || rec.displacement_avg > 0.05 || (dmax / rmean > 0.5 && moved >= 6))
        ++rises;
    }
  }
  const Csv hist = read_csv(out / "removed_z.csv");
  ASSERT_EQ(hist.rows.size(), by_z.size());
  const Csv disp = read_csv(out / "displacement_vs_z.csv");
  ASSERT_EQ(disp.rows.size(), by_z.size());
  std::size_t i = 0;
  for (const auto& [z, v] : by_z) {
    EXPECT_EQ(std::stoll(hist.rows[i][hist.col("z")]), z);
    EXPECT_EQ(std::stoull(hist.rows[i][hist.col("count")]), v.size());
    double mean = 0, ss = 0;
    for (double x : v) mean += x / static_cast<double>(v.size());
    for (double x : v) ss += (x - mean) * (x - mean);
    EXPECT_NEAR(num(disp.rows[i][disp.col("mean_D_over_R")]), mean, 1e-8 * std::abs(mean) + 1e-15);
    if (v.size() > 1)
      EXPECT_NEAR(num(disp.rows[i][disp.col("standard_error")]),
                  std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size())), 1e-8);
    else
      EXPECT_TRUE(std::isnan(num(disp.rows[i][disp.col("standard_error")]))) << "one removal: no error bar";
    ++i;
  }
  EXPECT_EQ(read_csv(out / "avalanches.csv").rows.size(), rises);
  EXPECT_EQ(read_csv(out / "z_vs_removed.csv").rows.size(), phi.rows.size());
}

TEST(Report, OneStepLedgerUnderAWriterLockSaysWhatIsMissing) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot not installed";
  TempDir tmp("report1");
  const fs::path led = make_ledger(tmp, "one.ledger", 50, 0);
  ASSERT_FALSE(led.empty());
  ASSERT_EQ(committed_steps(led), 1);
  // A writer holds the lock (as a running campaign does): readers go on.
  const auto writer = ledger::Ledger::open(led, ledger::Mode::Write);
  const fs::path out = tmp / "rep";
  const auto r = run_jamlab({"report", led.string(), "--out", out.string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const std::string md = read_text(out / "report.md");
  EXPECT_NE(md.find("only step 0"), std::string::npos) << md;
  EXPECT_NE(md.find("removed_z: no data, figure not drawn"), std::string::npos) << md;
  EXPECT_EQ(read_csv(out / "phi_vs_removed.csv").rows.size(), 1u);
  EXPECT_EQ(read_csv(out / "removed_z.csv").rows.size(), 0u);
  EXPECT_EQ(read_csv(out / "avalanches.csv").rows.size(), 0u);
  EXPECT_TRUE(png_size(out / "phi_vs_removed.png")) << "one point is still a figure";
  EXPECT_FALSE(fs::exists(out / "removed_z.png"));
}

TEST(Report, TwoLedgersOverlayWithBranchOffset) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot not installed";
  TempDir tmp("report2");
  const fs::path a = make_ledger(tmp, "a.ledger", 50, 3);
  ASSERT_FALSE(a.empty());
  // A branch from step 2: its step j has removed 2 + j grains of the root packing.
  const fs::path b = tmp / "b.ledger";
  auto br = run_jamlab({"branch", a.string(), "--step", "2", "--out", b.string(), "--no-run", "-q"}, tmp.path());
  ASSERT_TRUE(br.exited && br.code == 0) << br.describe();
  const fs::path out = tmp / "rep";
  const auto r = run_jamlab({"report", a.string(), b.string(), "--out", out.string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const Csv phi = read_csv(out / "phi_vs_removed.csv");
  std::map<std::string, std::vector<std::int64_t>> removed;
  for (const auto& row : phi.rows) removed[row[phi.col("ledger")]].push_back(std::stoll(row[phi.col("removed")]));
  ASSERT_EQ(removed.size(), 2u) << "two series";
  EXPECT_EQ(removed["a.ledger"], (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(removed["b.ledger"], (std::vector<std::int64_t>{2}));
  // The branch's step 0 is the parent's step 2: same φ.
  EXPECT_EQ(phi.rows[2][phi.col("phi")], phi.rows[4][phi.col("phi")]);
  const std::string gp = read_text(out / "phi_vs_removed.gp");
  EXPECT_NE(gp.find("title \"a.ledger\""), std::string::npos) << gp;
  EXPECT_NE(gp.find("title \"b.ledger\""), std::string::npos) << gp;
  EXPECT_TRUE(png_size(out / "phi_vs_removed.png"));
}

TEST(Report, WithoutGnuplotStillWritesDataAndReport) {
  TempDir tmp("report3");
  const fs::path led = make_ledger(tmp, "g.ledger", 50, 2);
  ASSERT_FALSE(led.empty());
  const fs::path out = tmp / "rep";
  ScopedEnv no_gnuplot("JAMLAB_GNUPLOT", "");
  const auto r = run_jamlab({"report", led.string(), "--out", out.string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  EXPECT_EQ(line_count(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("gnuplot not found"), std::string::npos) << r.err;
  EXPECT_EQ(read_csv(out / "phi_vs_removed.csv").rows.size(), 3u);
  EXPECT_FALSE(fs::exists(out / "phi_vs_removed.png"));
  EXPECT_NE(read_text(out / "report.md").find("gnuplot not found"), std::string::npos);
}

TEST(Report, DamagedStepIsReportedNotFatal) {
  TempDir tmp("report4");
  const fs::path led = make_ledger(tmp, "d.ledger", 50, 2);
  ASSERT_FALSE(led.empty());
  const fs::path last = led / "steps" / "000002.h5";
  fs::resize_file(last, fs::file_size(last) / 2);
  ScopedEnv no_gnuplot("JAMLAB_GNUPLOT", "");  // the data are what matters here
  const auto r = run_jamlab({"report", led.string(), "--out", (tmp / "rep").string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const std::string md = read_text(tmp / "rep" / "report.md");
  EXPECT_NE(md.find("steps/000002.h5"), std::string::npos) << md;
  EXPECT_NE(md.find("truncated"), std::string::npos) << md;
  const auto steps = ledger::Ledger::open(led, ledger::Mode::Read).steps();
  EXPECT_EQ(static_cast<std::int64_t>(read_csv(tmp / "rep" / "phi_vs_removed.csv").rows.size()), steps);
}

TEST(Report, ChiThetaFigureWhenTheMeasuresHaveIt) {
  // A sphere ledger's measures given χ_θ values through the sidecar (as
  // `analyse` writes them for shaped grains): Fig. 7 is drawn as PNG and SVG
  // and its CSV holds exactly those values, one row per step.
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot not installed";
  TempDir tmp("reportchi");
  const fs::path led = make_ledger(tmp, "c.ledger", 50, 3);
  ASSERT_FALSE(led.empty());
  auto r = run_jamlab({"analyse", led.string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  Csv sc = read_csv(led / "analysis" / "measures.csv");
  const double chi[4] = {0.12, 0.135, 0.15, 0.145};
  std::string csv;
  auto join = [](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
    return s + "\n";
  };
  csv = join(sc.header);
  for (std::size_t k = 0; k < sc.rows.size(); ++k) {
    sc.rows[k][sc.col("chi_theta")] = std::to_string(chi[k]);
    csv += join(sc.rows[k]);
  }
  ASSERT_EQ(sc.rows.size(), 4u);
  write_text(led / "analysis" / "measures.csv", csv);
  write_text(led / "analysis" / "measures.json", read_text(led / "analysis" / "measures.json"));
  const fs::path out = tmp / "rep";
  r = run_jamlab({"report", led.string(), "--out", out.string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const auto size = png_size(out / "chi_theta_vs_removed.png");
  ASSERT_TRUE(size) << "Fig. 7 not drawn";
  EXPECT_EQ(size->first, kWidth);
  EXPECT_EQ(xml_problem(read_text(out / "chi_theta_vs_removed.svg")), "");
  const Csv fig = read_csv(out / "chi_theta_vs_removed.csv");
  ASSERT_EQ(fig.rows.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(num(fig.rows[k][fig.col("chi_theta")]), chi[k]) << k;
    // The figure draws the normalised form, 2 χ_θ − 1 (docs/analysis.md).
    EXPECT_NEAR(num(fig.rows[k][fig.col("chi_theta_normalised")]), 2.0 * chi[k] - 1.0, 1e-12) << k;
  }
  const std::string md = read_text(out / "report.md");
  EXPECT_NE(md.find("](chi_theta_vs_removed.png)"), std::string::npos);
  EXPECT_EQ(md.find("no χ_θ"), std::string::npos);
}

TEST(Analyse, SidecarReproducesRecordsAndIsPreferredWhenNewer) {
  TempDir tmp("analyse");
  const fs::path led = make_ledger(tmp, "s.ledger", 60, 3);
  ASSERT_FALSE(led.empty());
  auto r = run_jamlab({"analyse", led.string()}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  // Same build as the campaign: every recomputed measure equals the record.
  EXPECT_NE(r.out.find(": 0 of 4 differ from the step records"), std::string::npos) << r.out;
  const Csv sc = read_csv(led / "analysis" / "measures.csv");
  const auto l = ledger::Ledger::open(led, ledger::Mode::Read);
  ASSERT_EQ(static_cast<std::int64_t>(sc.rows.size()), l.steps());
  for (std::int64_t k = 0; k < l.steps(); ++k) {
    const auto& row = sc.rows[static_cast<std::size_t>(k)];
    const auto& rec = l.summary(k);
    // %.17g reads back bit for bit.
    EXPECT_EQ(std::stod(row[sc.col("phi_after")]), rec.phi_after) << k;
    EXPECT_EQ(std::stoll(row[sc.col("removed_z")]), rec.removed_z) << k;
    if (k > 0) {
      EXPECT_EQ(std::stod(row[sc.col("displacement_avg")]), rec.displacement_avg) << k;
      EXPECT_EQ(std::stod(row[sc.col("displacement_avg_constrained")]), rec.displacement_avg_constrained) << k;
    }
  }
  // --full: every measure per step; φ and Z are those of measures.csv bit for
  // bit, and the contact columns obey the counting identities Σ_z z·n(z) =
  // 2 (grain–grain contacts) + (grain–wall contacts), Σ n(z) = grains,
  // rattlers = n(0) + n(1), mean over all = Σ z / grains.
  r = run_jamlab({"analyse", led.string(), "--full", "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const Csv full = read_csv(led / "analysis" / "full_measures.csv");
  ASSERT_EQ(full.rows.size(), sc.rows.size());
  for (std::size_t k = 0; k < full.rows.size(); ++k) {
    const auto& row = full.rows[k];
    EXPECT_EQ(std::stod(row[full.col("phi")]), std::stod(sc.rows[k][sc.col("phi_after")])) << k;
    EXPECT_EQ(std::stod(row[full.col("mean_z")]), std::stod(sc.rows[k][sc.col("mean_z")])) << k;
    std::vector<std::int64_t> n;
    std::stringstream hs(row[full.col("z_histogram")]);
    for (std::string c; std::getline(hs, c, ';');) n.push_back(std::stoll(c));
    std::int64_t grains = 0, zsum = 0;
    for (std::size_t z = 0; z < n.size(); ++z) {
      grains += n[z];
      zsum += static_cast<std::int64_t>(z) * n[z];
    }
    EXPECT_EQ(grains, std::stoll(row[full.col("grains")])) << k;
    EXPECT_EQ(zsum, 2 * std::stoll(row[full.col("grain_contacts")]) + std::stoll(row[full.col("wall_contacts")])) << k;
    EXPECT_EQ(std::stoll(row[full.col("rattlers")]), n.at(0) + n.at(1)) << k;
    EXPECT_NEAR(std::stod(row[full.col("mean_z_all")]), static_cast<double>(zsum) / static_cast<double>(grains), 1e-12);
    const double vor = std::stod(row[full.col("voronoi_bulk_phi")]);
    if (std::stoll(row[full.col("bulk_grains")]) > 0) {
      EXPECT_GT(vor, 0.3) << k;
      EXPECT_LT(vor, 0.8) << k;
    }
  }
  // Orientation columns (format 2): NaN for a sphere state, as in its records.
  for (const char* col : {"chi_theta", "chi_theta_normalised", "s2", "q_eigenvalue_1", "q_eigenvalue_3"})
    EXPECT_TRUE(std::isnan(num(sc.rows[1][sc.col(col)]))) << col;
  // verify does not count the sidecar as damage.
  r = run_jamlab({"verify", led.string()}, tmp.path());
  EXPECT_TRUE(r.exited && r.code == 0) << r.describe();
  // The report reads the format-2 sidecar it just got.
  r = run_jamlab({"report", led.string(), "--out", (tmp / "rep0").string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  EXPECT_NE(read_text(tmp / "rep0" / "report.md").find("4 of 4 steps from the analysis sidecar"), std::string::npos);

  // Alter step 2's φ in the sidecar (rewriting it, so it is newer than the
  // step files), written in format 1 (no columns after chi_theta, as an
  // older build wrote it): the report must read it and show the sidecar's value.
  Csv altered = sc;
  altered.rows[2][sc.col("phi_after")] = "0.25";
  const std::size_t v1 = sc.col("chi_theta") + 1;
  altered.header.resize(v1);
  for (auto& row : altered.rows) row.resize(v1);
  auto join = [](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + cells[i];
    return s + "\n";
  };
  std::string csv = join(altered.header);
  for (const auto& row : altered.rows) csv += join(row);
  write_text(led / "analysis" / "measures.csv", csv);
  write_text(led / "analysis" / "measures.json", read_text(led / "analysis" / "measures.json"));
  r = run_jamlab({"report", led.string(), "--out", (tmp / "rep").string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  Csv phi = read_csv(tmp / "rep" / "phi_vs_removed.csv");
  EXPECT_EQ(num(phi.rows[2][phi.col("phi")]), 0.25) << "the sidecar is used when newer";
  EXPECT_NE(read_text(tmp / "rep" / "report.md").find("4 of 4 steps from the analysis sidecar"), std::string::npos);

  // A step file newer than the sidecar: its record wins again.
  const fs::path step2 = led / "steps" / "000002.h5";
  fs::last_write_time(step2, fs::last_write_time(led / "analysis" / "measures.json") + std::chrono::seconds(10));
  r = run_jamlab({"report", led.string(), "--out", (tmp / "rep2").string(), "-q"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  phi = read_csv(tmp / "rep2" / "phi_vs_removed.csv");
  EXPECT_NEAR(num(phi.rows[2][phi.col("phi")]), l.summary(2).phi_after, 1e-8);
}

}  // namespace
}  // namespace jamlab::experiments::test
