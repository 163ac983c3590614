// D_avg/R statistics by the removed grain's z, and the summary of one removal.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "analysis/displacement.hpp"
#include "analysis/packing.hpp"
#include "test_support.hpp"

using namespace jamlab;
using namespace jamlab::analysis;
using core::Vec3;

TEST(DisplacementByZ, HandComputedBins) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<std::int64_t, double>> pairs{{4, 0.2}, {3, 0.1}, {4, 0.4}, {-1, 9.0}, {5, 1.0},
                                                           {3, 0.3}, {4, 0.9}, {6, nan}};
  const auto bins = displacement_by_removed_z(pairs);
  ASSERT_EQ(bins.size(), 3u);  // z = -1 (not recorded) and the NaN are skipped
  EXPECT_EQ(bins[0].z, 3);
  EXPECT_EQ(bins[0].count, 2);
  EXPECT_NEAR(bins[0].mean, 0.2, 1e-15);
  EXPECT_NEAR(bins[0].std_dev, std::sqrt(0.02), 1e-15);  // ((0.1)² + (0.1)²) / 1
  EXPECT_NEAR(bins[0].sem, 0.1, 1e-15);
  EXPECT_EQ(bins[1].z, 4);
  EXPECT_EQ(bins[1].count, 3);
  EXPECT_NEAR(bins[1].mean, 0.5, 1e-15);
  EXPECT_NEAR(bins[1].std_dev, std::sqrt(0.26 / 2), 1e-15);  // 0.09 + 0.01 + 0.16
  EXPECT_NEAR(bins[1].sem, std::sqrt(0.26 / 2 / 3), 1e-15);
  EXPECT_EQ(bins[2].z, 5);
  EXPECT_EQ(bins[2].count, 1);
  EXPECT_DOUBLE_EQ(bins[2].mean, 1.0);
  EXPECT_TRUE(std::isnan(bins[2].sem));
  EXPECT_TRUE(std::isnan(bins[2].std_dev));
}

TEST(DisplacementSummary, ConstructedPairOfStates) {
  const double R = 0.005, L = 0.1;
  auto then = analysis::testing::state_of({{0, 0, 0}, {0.01, 0, 0}, {0.02, 0, 0}, {0.0995, 0, 0}}, R);
  // Grain 1 is removed; grain 0 moves 0.3 R up, grain 2 0.05 R sideways, grain 3 crosses x = L by 0.2 R.
  auto now = analysis::testing::state_of({{0, 0, 0.3 * R}, {0.02 + 0.05 * R, 0, 0}, {0.0995 + 0.2 * R - L, 0, 0}}, R);
  now.id = {0, 2, 3};
  now.image_x = {0, 0, 1};
  const auto d = displacements(then, now, L, 0.0);
  EXPECT_NEAR(d[2].x, 0.2 * R, 1e-15);
  const DisplacementSummary s = summarise_displacements(d, now, 0.1);
  EXPECT_NEAR(s.mean_over_r, (0.3 + 0.05 + 0.2) / 3, 1e-12);
  EXPECT_NEAR(s.max, 0.3 * R, 1e-15);
  EXPECT_NEAR(s.max_over_r, 0.3, 1e-12);
  EXPECT_EQ(s.moved, 2);  // 0.3 R and 0.2 R exceed 0.1 R
  EXPECT_NEAR(s.mean_over_r, mean_displacement_over_radius(d, now), 1e-15);
}

TEST(DisplacementSummary, ConstrainedGrainsOnly) {
  // Three grains of radius R: the free one (z = 2) moved 0.3 R, the
  // constrained ones 0.05 R and 0.01 R. Over the constrained grains only the
  // mean is 0.03 R; with the free grain it is 0.12 R.
  const double R = 0.005;
  const auto now = analysis::testing::state_of({{0, 0, 0}, {0.01, 0, 0}, {0.02, 0, 0}}, R);
  const std::vector<core::Vec3> d{{0, 0, 0.3 * R}, {0.05 * R, 0, 0}, {0, 0.01 * R, 0}};
  EXPECT_NEAR(mean_displacement_over_radius(d, now, {2, 3, 5}, 3), 0.03, 1e-14);
  EXPECT_NEAR(mean_displacement_over_radius(d, now), 0.12, 1e-14);
  EXPECT_EQ(mean_displacement_over_radius(d, now, {0, 1, 2}, 3), 0.0);
  EXPECT_THROW(mean_displacement_over_radius(d, now, {3, 3}, 3), std::invalid_argument);
}
