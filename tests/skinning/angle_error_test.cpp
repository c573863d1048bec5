// Angle and statistics definitions of skinning/README.md ("Angle error").
#include "skinning/angle_error.h"

#include <cmath>

#include <gtest/gtest.h>

namespace skinray {
namespace {

TEST(AngleError, Atan2FormIsAccurateNearZeroAndPi) {
  const double e = 1e-7;  // acos(cos e) would be 0 in double
  EXPECT_NEAR(angle_degrees({1, 0, 0}, {std::cos(e), std::sin(e), 0}), glm::degrees(e), 1e-12);
  EXPECT_NEAR(angle_degrees({2, 0, 0}, {0, 5, 0}), 90.0, 1e-12);  // inputs need not be unit
  EXPECT_NEAR(angle_degrees({1, 0, 0}, {-1, 1e-9, 0}), 180.0, 1e-6);
  EXPECT_NEAR(angle_degrees({0, 0, 1}, {0, 1, 1}), 45.0, 1e-12);
}

TEST(AngleError, SummaryStatisticsClosedForm) {
  std::vector<double> angles;
  for (int i = 20; i >= 1; --i) angles.push_back(i);  // 1..20, unsorted
  const AngleErrorStats s = summarize_angles(angles);
  EXPECT_EQ(s.count, 20u);
  EXPECT_DOUBLE_EQ(s.mean_deg, 10.5);
  EXPECT_DOUBLE_EQ(s.rms_deg, std::sqrt(2870.0 / 20.0));  // sum k^2 = 2870
  EXPECT_DOUBLE_EQ(s.p95_deg, 19.0);                      // nearest rank ceil(0.95 * 20) = 19
  EXPECT_DOUBLE_EQ(s.p99_deg, 20.0);                      // ceil(0.99 * 20) = 20
  EXPECT_DOUBLE_EQ(s.max_deg, 20.0);
  EXPECT_DOUBLE_EQ(s.over5, 15.0 / 20.0);
  EXPECT_DOUBLE_EQ(s.over15, 5.0 / 20.0);
  EXPECT_DOUBLE_EQ(s.over30, 0.0);
  EXPECT_DOUBLE_EQ(s.over90, 0.0);
  const std::vector<double> mixed = {0, 31, 31, 4, 90, 145};
  const AngleErrorStats m = summarize_angles(mixed);
  EXPECT_DOUBLE_EQ(m.p95_deg, 145.0);
  EXPECT_DOUBLE_EQ(m.over30, 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(m.over90, 1.0 / 6.0);  // 90 itself is not over
  EXPECT_EQ(summarize_angles({}).count, 0u);
  std::vector<double> one_to_200;
  for (int i = 1; i <= 200; ++i) one_to_200.push_back(i);
  EXPECT_DOUBLE_EQ(summarize_angles(one_to_200).p99_deg, 198.0);  // ceil(0.99 * 200) = 198
  EXPECT_DOUBLE_EQ(summarize_angles(one_to_200).p95_deg, 190.0);
}

}  // namespace
}  // namespace skinray
