// The four verbs on a real ledger of superellipsoid grains (80 prolate
// ellipsoids in a periodic box, one removal): analyse reproduces every
// record (shaped φ, χ_θ, S2, Q eigenvalues) bit for bit, and its χ_θ equals
// an independent computation from the stored quaternions; report draws
// Fig. 7; render draws POV-Ray superellipsoids; the LAMMPS dump holds the
// config's full axis lengths.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>

#include "ledger/ledger.hpp"
#include "report_test_support.hpp"

namespace jamlab::experiments::test {
namespace {

constexpr double kA = 0.0035, kC = 0.005;  // the paper's prolate grain (semi-axes)

TEST(ShapedLedger, AnalyseReportRenderExport) {
  TempDir tmp("shapedledger");
  const fs::path cfg = tmp / "e.json";
  write_text(cfg, R"({"seed": 7,
    "grains": {"count": 80, "shape": "superellipsoid", "semi_axes": [0.0035, 0.0035, 0.005], "exponent": 2.0},
    "container": {"kind": "periodic_box", "size_x": 0.035, "size_y": 0.035},
    "preparation": {"max_time": 0.5}, "campaign": {"removals": 1, "max_relax_time": 0.05},
    "measure": {"bulk_margin_diameters": 1}})");
  const fs::path led = tmp / "e.ledger";
  auto r = run_jamlab({"run", cfg.string(), "--ledger", led.string(), "-q"}, tmp.path(), 300);
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();

  r = run_jamlab({"analyse", led.string()}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  EXPECT_NE(r.out.find(": 0 of 2 differ from the step records"), std::string::npos) << r.out;
  const Csv sc = read_csv(led / "analysis" / "measures.csv");
  const auto l = ledger::Ledger::open(led, ledger::Mode::Read);
  for (std::int64_t k = 0; k < 2; ++k) {
    const auto& row = sc.rows[static_cast<std::size_t>(k)];
    const auto st = l.read_state(k);
    ASSERT_TRUE(st.grains.has_shapes());
    // θ from the quaternion directly: cos θ = (R e_z)·e_z = 1 − 2(x² + y²).
    double sin2 = 0;
    for (const auto& q : st.grains.orientation) {
      const double c = 1 - 2 * (q.x * q.x + q.y * q.y);
      sin2 += (1 - c * c) / static_cast<double>(st.grains.size());
    }
    EXPECT_NEAR(std::stod(row[sc.col("chi_theta")]), 1.5 * (sin2 - 1.0 / 3.0), 1e-12) << k;
    EXPECT_NEAR(std::stod(row[sc.col("chi_theta_normalised")]), 2 * 1.5 * (sin2 - 1.0 / 3.0) - 1, 1e-12) << k;
    const double q1 = std::stod(row[sc.col("q_eigenvalue_1")]), q2 = std::stod(row[sc.col("q_eigenvalue_2")]),
                 q3 = std::stod(row[sc.col("q_eigenvalue_3")]);
    EXPECT_NEAR(q1 + q2 + q3, 0.0, 1e-12) << "Q is traceless";
    EXPECT_EQ(std::stod(row[sc.col("s2")]), q3);
    const double phi = std::stod(row[sc.col("phi_after")]);
    EXPECT_GT(phi, 0.45) << k;
    EXPECT_LT(phi, 0.75) << k;
  }

  // `inspect --json` carries the recorded orientational order, equal to the
  // sidecar's recomputation checked above.
  r = run_jamlab({"inspect", led.string(), "--json"}, tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const auto js = nlohmann::json::parse(r.out);
  ASSERT_EQ(js["steps"].size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& row = sc.rows[k];
    EXPECT_EQ(js["steps"][k]["chi_theta"].get<double>(), std::stod(row[sc.col("chi_theta")])) << k;
    EXPECT_EQ(js["steps"][k]["s2"].get<double>(), std::stod(row[sc.col("s2")])) << k;
  }

  if (on_path("gnuplot")) {
    r = run_jamlab({"report", led.string(), "--out", (tmp / "rep").string(), "-q"}, tmp.path());
    ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
    EXPECT_TRUE(png_size(tmp / "rep" / "chi_theta_vs_removed.png")) << "Fig. 7 drawn for shaped grains";
    EXPECT_EQ(read_csv(tmp / "rep" / "chi_theta_vs_removed.csv").rows.size(), 2u);
  }

  r = run_jamlab({"export", led.string(), "--step", "1", "--format", "lammps-dump", "--out",
                  (tmp / "e.dump").string(), "-q"},
                 tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  std::stringstream dump(read_text(tmp / "e.dump"));
  std::string line;
  for (int k = 0; k < 9; ++k) std::getline(dump, line);
  std::int64_t rows = 0;
  while (std::getline(dump, line) && !line.empty()) {
    std::stringstream ls(line);
    std::vector<double> v;
    for (double x; ls >> x;) v.push_back(x);
    ASSERT_EQ(v.size(), 18u);
    EXPECT_DOUBLE_EQ(v[13], 2 * kA);
    EXPECT_DOUBLE_EQ(v[14], 2 * kA);
    EXPECT_DOUBLE_EQ(v[15], 2 * kC);
    ++rows;
  }
  EXPECT_EQ(rows, 79);

  r = run_jamlab({"export", led.string(), "--step", "1", "--format", "pov", "--out", (tmp / "e.pov").string(), "-q"},
                 tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const std::string pov = read_text(tmp / "e.pov");
  std::size_t supers = 0;
  for (std::size_t at = 0; (at = pov.find("\nsuperellipsoid { <1, 1> scale <0.0035, 0.0035, 0.005>", at)) != std::string::npos; ++at)
    ++supers;
  EXPECT_EQ(supers, 79u) << "every grain an ellipsoid <1, 1> with the config's semi-axes";
  if (!on_path("povray")) GTEST_SKIP() << "povray not installed";
  r = run_jamlab({"render", led.string(), "--step", "1", "--out", (tmp / "e.png").string(), "--width", "120",
                  "--height", "90", "-q"},
                 tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  const auto size = png_size(tmp / "e.png");
  ASSERT_TRUE(size);
  EXPECT_EQ(size->first, 120u);
}

}  // namespace
}  // namespace jamlab::experiments::test
