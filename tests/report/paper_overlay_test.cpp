// jamlab report's overlay of the paper's stated values (examples/paper/paper-values.csv):
// the CSV holds the numbers of the paper's text, the report draws them as a
// reference series on Figs. 3, 5 and Z, and a malformed CSV is one clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "experiments/report.hpp"
#include "report_test_support.hpp"

namespace jamlab::experiments::test {
namespace {

const char* const kPaperValues = JAMLAB_PAPER_VALUES;

double value_of(const std::vector<report::PaperValue>& v, const std::string& scene, const std::string& q, double x) {
  for (const auto& p : v)
    if (p.scene == scene && p.quantity == q && p.x == x) return p.value;
  return NAN;
}

TEST(PaperValues, TheCsvHoldsTheNumbersOfThePapersText) {
  const auto v = report::load_paper_values(kPaperValues);
  // The paper's sentences (shared/seeds): start 0.593, below 0.575 after ~300
  // removals; D_avg/R 0.25 % at z = 3, 1.7 % at z = 2; ellipsoids 0.575 -> 0.548
  // after 700; chi_theta 0.145 -> 0.13 at 800; Z about 4.3.
  EXPECT_EQ(value_of(v, "spheres", "phi", 0), 0.593);
  EXPECT_EQ(value_of(v, "spheres", "phi", 300), 0.575);
  EXPECT_EQ(value_of(v, "spheres", "D_avg_over_R", 3), 0.0025);
  EXPECT_EQ(value_of(v, "spheres", "D_avg_over_R", 2), 0.017);
  EXPECT_EQ(value_of(v, "ellipsoids", "phi", 700), 0.548);
  EXPECT_EQ(value_of(v, "ellipsoids", "chi_theta", 800), 0.13);
  bool z = false;
  for (const auto& p : v) z = z || (p.quantity == "mean_Z" && p.value == 4.3 && std::isnan(p.x));
  EXPECT_TRUE(z);
}

TEST(PaperValues, AMalformedRowNamesItsLine) {
  TempDir tmp("paperbad");
  const fs::path bad = tmp / "bad.csv";
  std::ofstream(bad) << "# comment\nfigure,scene,quantity,x,x_end,value,kind,note\n3,spheres,phi,0,,0.593,point,ok\n"
                        "three,spheres,phi,1,,0.5,point,\n";
  try {
    report::load_paper_values(bad);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(report::load_paper_values(tmp / "absent.csv"), std::runtime_error);
}

TEST(PaperValues, TheReportDrawsThemAsAReferenceSeries) {
  TempDir tmp("paperrep");
  const fs::path led = make_ledger(tmp, "p.ledger", 50, 2);
  ASSERT_FALSE(led.empty());
  const auto paper = report::load_paper_values(kPaperValues);
  const fs::path out = tmp / "rep";
  report::write_report({report::load_series(led)}, out, &paper);
  const std::string phi = read_text(out / "phi_vs_removed.gp");
  EXPECT_NE(phi.find("\n0 0.593 0\n"), std::string::npos) << phi;
  EXPECT_NE(phi.find("\n300 0.575 0\n"), std::string::npos);
  EXPECT_NE(phi.find("title \"paper (text)\""), std::string::npos);
  const std::string d = read_text(out / "displacement_vs_z.gp");
  EXPECT_NE(d.find("\n3 0.0025 0\n"), std::string::npos) << d;
  const std::string z = read_text(out / "z_vs_removed.gp");
  EXPECT_NE(z.find("\n0 4.3 0\n"), std::string::npos) << z;
  EXPECT_NE(z.find("\n2 4.3 0\n"), std::string::npos);  // the whole-campaign value drawn to the last removal
  EXPECT_TRUE(fs::exists(out / "paper_values.csv"));
  EXPECT_NE(read_text(out / "report.md").find("values the paper states"), std::string::npos);
  // Without them the figures have no such series.
  const fs::path plain = tmp / "plain";
  report::write_report({report::load_series(led)}, plain);
  EXPECT_EQ(read_text(plain / "phi_vs_removed.gp").find("paper (text)"), std::string::npos);
  if (on_path("gnuplot")) {
    EXPECT_TRUE(png_size(out / "phi_vs_removed.png"));
  }
}

TEST(PaperValues, TheReportVerbTakesThemAndRefusesAMissingFile) {
  TempDir tmp("papercli");
  const fs::path led = make_ledger(tmp, "v.ledger", 50, 1);
  ASSERT_FALSE(led.empty());
  auto r = run_jamlab({"report", led.string(), "--out", (tmp / "a").string(), "--paper", kPaperValues, "-q"},
                      tmp.path());
  ASSERT_TRUE(r.exited && r.code == 0) << r.describe();
  EXPECT_NE(read_text(tmp / "a" / "phi_vs_removed.gp").find("paper (text)"), std::string::npos);
  r = run_jamlab({"report", led.string(), "--out", (tmp / "b").string(), "--paper", (tmp / "none.csv").string(), "-q"},
                 tmp.path());
  ASSERT_TRUE(r.exited);
  EXPECT_EQ(r.code, 2) << r.describe();
  EXPECT_NE(r.err.find("--paper"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace jamlab::experiments::test
