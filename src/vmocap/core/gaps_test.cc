#include "vmocap/core/gaps.h"

#include <gtest/gtest.h>

#include "vmocap/core/angles.h"

namespace vmocap {
namespace {

double Lerp(double a, double b, double t) { return (1 - t) * a + t * b; }

TEST(FillGapsTest, InterpolatesInsideAndHoldsTheEnds) {
  const std::vector<std::optional<double>> in = {
      std::nullopt, 1.0, std::nullopt, std::nullopt, 4.0, std::nullopt};
  const auto out = FillGaps(in, Lerp);
  const std::vector<double> expected = {1, 1, 2, 3, 4, 4};
  ASSERT_EQ(out.size(), expected.size());
  for (size_t i = 0; i < out.size(); ++i) {
    ASSERT_TRUE(out[i].has_value()) << i;
    EXPECT_DOUBLE_EQ(*out[i], expected[i]) << i;
  }
}

TEST(FillGapsTest, AllMissingStaysMissing) {
  const std::vector<std::optional<double>> in(3);
  for (const auto& v : FillGaps(in, Lerp)) EXPECT_FALSE(v.has_value());
}

TEST(WrapAngleTest, WrapsIntoHalfOpenRange) {
  EXPECT_DOUBLE_EQ(WrapAngle(3 * std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(WrapAngle(-std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(WrapAngle(2 * std::numbers::pi + 0.5), 0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(-0.5), -0.5, 1e-15);
}

}  // namespace
}  // namespace vmocap
