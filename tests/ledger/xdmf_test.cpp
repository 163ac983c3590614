// XDMF sidecar: one grid per step, pointing at datasets that exist.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "experiments/export.hpp"
#include "ledger/ledger.hpp"
#include "ledger_test_support.hpp"

namespace jamlab::ledger::test {
namespace {

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(Xdmf, OneGridPerStepWithPointData) {
  TempDir tmp;
  auto cp = synthetic_checkpoint(40, 1);
  GrainObservables obs;
  obs.contact_number.assign(40, 5);
  auto led = Ledger::create(tmp / "x.ledger", "{}", Provenance::current(1), cp, sample_record(0), obs);
  led.append(synthetic_checkpoint(39, 1, 1), sample_record(1));
  led.append(synthetic_checkpoint(38, 1, 2), sample_record(2));
  const StepLayout l = led.step_layout(2);
  EXPECT_EQ(l.grains, 38);
  EXPECT_TRUE(l.has_contact_number == false && l.has_displacement == false);
  EXPECT_TRUE(led.step_layout(0).has_contact_number);
  EXPECT_EQ(l.file.filename(), "000002.h5");
  experiments::exporting::write_xdmf(led, tmp / "x.xdmf", 0, 2);
  std::ifstream f(tmp / "x.xdmf");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string x = ss.str();
  EXPECT_EQ(count(x, "<Grid Name=\"step_"), 3u);
  EXPECT_EQ(count(x, "Name=\"radius\""), 3u);
  EXPECT_EQ(count(x, "Name=\"orientation\""), 3u);
  EXPECT_EQ(count(x, "Name=\"velocity\""), 3u);
  EXPECT_EQ(count(x, "Name=\"contact_number\""), 1u);  // stored with step 0 only
  EXPECT_NE(x.find("x.ledger/steps/000002.h5:/particles/grains/position/value"), std::string::npos);
  EXPECT_NE(x.find("NumberOfElements=\"38\""), std::string::npos);
  EXPECT_THROW(experiments::exporting::write_xdmf(led, tmp / "y.xdmf", 1, 5), std::invalid_argument);
  EXPECT_THROW((void)led.step_layout(3), Error);
}

}  // namespace
}  // namespace jamlab::ledger::test
