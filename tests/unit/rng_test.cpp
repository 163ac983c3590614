// Counter-based RNG: reproducible, purpose-separated, unbiased.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "core/rng.hpp"

using jamlab::core::CounterRng;
using jamlab::core::RngPurpose;

TEST(CounterRng, SameKeyAndCounterGiveSameWords) {
  const CounterRng a(42, RngPurpose::Removal), b(42, RngPurpose::Removal);
  const auto x = a.words(7, 11, 0), y = b.words(7, 11, 0);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(x.w[k], y.w[k]);
}

TEST(CounterRng, PurposeSeedAndCounterSeparateStreams) {
  const CounterRng a(42, RngPurpose::Removal), b(42, RngPurpose::Insertion), c(43, RngPurpose::Removal);
  EXPECT_NE(a.words(1, 2, 3).w[0], b.words(1, 2, 3).w[0]);
  EXPECT_NE(a.words(1, 2, 3).w[0], c.words(1, 2, 3).w[0]);
  EXPECT_NE(a.words(1, 2, 3).w[0], a.words(1, 2, 4).w[0]);
}

TEST(CounterRng, UnitIntervalIsHalfOpenAndExact) {
  EXPECT_EQ(CounterRng::to_unit(0), 0.0);
  EXPECT_LT(CounterRng::to_unit(~0ull), 1.0);
  EXPECT_EQ(CounterRng::to_unit(1ull << 63), 0.5);
}

// Chi-square test of below(n) over n = 10 bins; with 9 degrees of freedom the
// 99.9% quantile is 27.9, and the draws are deterministic, so this cannot flake.
TEST(CounterRng, BelowIsUniform) {
  const CounterRng r(2026, RngPurpose::Removal);
  constexpr int kBins = 10, kDraws = 200000;
  std::array<int, kBins> count{};
  for (int s = 0; s < kDraws; ++s) {
    const auto v = r.below(kBins, static_cast<std::uint64_t>(s), 0, 0);
    ASSERT_LT(v, static_cast<std::uint64_t>(kBins));
    ++count[v];
  }
  const double expect = static_cast<double>(kDraws) / kBins;
  double chi2 = 0;
  for (int c : count) chi2 += (c - expect) * (c - expect) / expect;
  EXPECT_LT(chi2, 27.9);
  // Mean of to_unit over many draws: 0.5 within 4 standard errors (1/sqrt(12 N)).
  double sum = 0;
  for (int s = 0; s < kDraws; ++s) sum += CounterRng::to_unit(r.words(s, 1, 0).w[0]);
  EXPECT_NEAR(sum / kDraws, 0.5, 4.0 / std::sqrt(12.0 * kDraws));
}
