// The CLI's option parsers: names, errors naming the option, the thread count.
#include "options_parse.h"

#include <gtest/gtest.h>

#include "vmocap/core/error.h"

namespace vmocap::cli {
namespace {

TEST(ParseInitialTrajectory, NamesAndErrors) {
  EXPECT_EQ(ParseInitialTrajectory("linear"), InitialTrajectoryKind::kLinear);
  EXPECT_EQ(ParseInitialTrajectory("template-ik"), InitialTrajectoryKind::kTemplateIk);
  EXPECT_EQ(ParseInitialTrajectory("detector"), InitialTrajectoryKind::kDetector);
  EXPECT_THROW(ParseInitialTrajectory("spline"), InputError);
}

TEST(ParseMotionMode, NamesAndErrorsNamingTheOption) {
  EXPECT_EQ(ParseMotionMode("planar"), MotionMode::kPlanar);
  EXPECT_EQ(ParseMotionMode("3d"), MotionMode::k3d);
  try {
    ParseMotionMode("4d", "--mode");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "--mode") << e.what();
  }
}

TEST(ParseFrameRange, BothEndsOneEndAndErrorsNamingTheOption) {
  const FrameRange both = ParseFrameRange("5:20");
  EXPECT_EQ(both.first, 5);
  EXPECT_EQ(both.last, 20);
  EXPECT_FALSE(ParseFrameRange(":20").first.has_value());
  EXPECT_FALSE(ParseFrameRange("5:").last.has_value());
  for (const char* bad : {"5", "20:5", "a:b", "1:2:3", "-1:4", "1.5:3", ""}) {
    try {
      ParseFrameRange(bad, "--frames");
      FAIL() << bad << ": expected InputError";
    } catch (const InputError& e) {
      EXPECT_EQ(e.place(), "--frames") << e.what();
    }
  }
}

TEST(ParseBvhUnits, NamesAndErrorsNamingTheOption) {
  EXPECT_EQ(ParseBvhUnits("cm"), BvhUnits::kCentimetres);
  EXPECT_EQ(ParseBvhUnits("m"), BvhUnits::kMetres);
  try {
    ParseBvhUnits("mm");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.place(), "--bvh-units") << e.what();
  }
}

TEST(UseThreads, SetsBothPassesAndChecksTheRange) {
  TrackOptions options;
  UseThreads(1, &options);
  EXPECT_FALSE(options.tracker.parallel_passes);
  EXPECT_FALSE(options.refinement.parallel_passes);
  UseThreads(kMaxTrackThreads, &options);
  EXPECT_TRUE(options.tracker.parallel_passes);
  EXPECT_TRUE(options.refinement.parallel_passes);
  EXPECT_THROW(UseThreads(0, &options), std::logic_error);
  EXPECT_THROW(UseThreads(kMaxTrackThreads + 1, &options), std::logic_error);
}

}  // namespace
}  // namespace vmocap::cli
