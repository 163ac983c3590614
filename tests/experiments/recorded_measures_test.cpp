// The campaign records its measures and `analyse` recomputes them through the
// one measurement (analysis::measure_state, analysis::record_measures): on a
// small campaign in a periodic box, every state-measure field of every
// record equals the Recomputer's value bit for bit, field by field, and the
// removal fields (D_avg over the constrained grains included) are computed,
// not NaN.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "experiments/protocols/campaign.hpp"
#include "experiments/sidecar.hpp"
#include "ledger/provenance.hpp"

using namespace jamlab;

namespace {

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    std::string t = (std::filesystem::temp_directory_path() / "recorded-measures-XXXXXX").string();
    path = mkdtemp(t.data());
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

/// 80 spheres in a periodic box (displacements unwrap through the images), two removals.
experiments::Config small_campaign() {
  experiments::Config c;
  c.seed = 11;
  c.threads = 1;
  c.grains.count = 80;
  c.grains.radius = 0.005;
  c.container.kind = experiments::ContainerKind::PeriodicBox;
  c.container.size_x = 0.04;
  c.container.size_y = 0.04;
  c.preparation.max_time = 1.0;
  c.campaign.removals = 2;
  c.campaign.max_relax_time = 0.1;
  c.measure.bulk_margin_diameters = 1.0;
  return c;
}

/// One named double field of a measures row.
struct Field {
  const char* name;
  double experiments::StepMeasures::*member;
};

std::uint64_t bits(double v) { return std::bit_cast<std::uint64_t>(v); }

}  // namespace

TEST(RecordedMeasures, EveryRecordedMeasureEqualsTheRecomputedOne) {
  TempDir tmp;
  const experiments::Config c = small_campaign();
  const experiments::Setup s = experiments::resolve(c);
  experiments::StepResult prep;
  auto e = experiments::prepare(s, prep, nullptr, {});
  ASSERT_FALSE(prep.interrupted);
  auto led = ledger::Ledger::create(tmp.path / "m.ledger", experiments::ledger_config_json(c),
                                    ledger::Provenance::current(1), e->checkpoint(), prep.record, prep.observables,
                                    s.box);
  ASSERT_EQ(experiments::run_campaign(led, *e, s, nullptr, {}), experiments::CampaignStatus::Complete);
  ASSERT_EQ(led.steps(), 3);

  const Field doubles[] = {{"phi_before", &experiments::StepMeasures::phi_before},
                           {"phi_after", &experiments::StepMeasures::phi_after},
                           {"displacement_avg", &experiments::StepMeasures::displacement_avg},
                           {"displacement_avg_constrained", &experiments::StepMeasures::displacement_avg_constrained},
                           {"mean_z", &experiments::StepMeasures::mean_z},
                           {"chi_theta", &experiments::StepMeasures::chi_theta},
                           {"chi_theta_normalised", &experiments::StepMeasures::chi_theta_normalised},
                           {"s2", &experiments::StepMeasures::s2}};
  experiments::Recomputer rc(led, s);
  for (std::int64_t k = 0; k < led.steps(); ++k) {
    const experiments::StepMeasures recorded = experiments::measures_of(led.summary(k));
    const experiments::StepMeasures recomputed = rc.step(k);
    EXPECT_EQ(recomputed.step, recorded.step) << k;
    EXPECT_EQ(recomputed.grains, recorded.grains) << k;
    EXPECT_EQ(recomputed.removed_id, recorded.removed_id) << k;
    EXPECT_EQ(recomputed.removed_z, recorded.removed_z) << k;
    for (const Field& f : doubles)
      EXPECT_EQ(bits(recomputed.*f.member), bits(recorded.*f.member))
          << "step " << k << ", " << f.name << ": recomputed " << recomputed.*f.member << ", recorded "
          << recorded.*f.member;
    for (int j = 0; j < 3; ++j)
      EXPECT_EQ(bits(recomputed.q_eigenvalues[j]), bits(recorded.q_eigenvalues[j])) << "step " << k << ", q " << j;
    EXPECT_EQ(experiments::measures_difference(recomputed, recorded), "") << k;
    EXPECT_TRUE(std::isfinite(recorded.phi_after)) << k;
    EXPECT_TRUE(std::isfinite(recorded.mean_z)) << k;
    if (k >= 1) {
      EXPECT_GE(recorded.removed_z, 0) << k;
      EXPECT_TRUE(std::isfinite(recorded.phi_before)) << k;
      EXPECT_TRUE(std::isfinite(recorded.displacement_avg)) << k;
      EXPECT_TRUE(std::isfinite(recorded.displacement_avg_constrained)) << k;
    }
  }
  // Out of order too: a step recomputed without the previous one cached.
  experiments::Recomputer cold(led, s);
  EXPECT_EQ(experiments::measures_difference(cold.step(2), experiments::measures_of(led.summary(2))), "");
  EXPECT_EQ(experiments::measures_difference(cold.step(1), experiments::measures_of(led.summary(1))), "");
}
