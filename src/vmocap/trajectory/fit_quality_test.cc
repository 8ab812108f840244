#include "vmocap/trajectory/fit_quality.h"

#include <gtest/gtest.h>

namespace vmocap {
namespace {

// Two keyframes whose model landmarks span 0..400 px vertically, every landmark clicked `offset`
// px to the right of the model's, except frame 30's r_wrist, `wrist_offset` px off.
struct Fixture {
  KeyframeFit fit;
  KeysFile keys;

  Fixture(double offset, double wrist_offset) {
    for (int frame : {10, 30}) {
      FittedKeyframe fitted;
      fitted.frame = frame;
      Keyframe keyframe;
      keyframe.frame = frame;
      double sum_sq = 0;
      for (int l = 0; l < kNumLandmarks; ++l) {
        fitted.pixel[l] = Eigen::Vector2d(100 + l, 400.0 * l / (kNumLandmarks - 1));
        fitted.measured[l] = true;
        const double e = frame == 30 && LandmarkAt(l) == Landmark::kRWrist ? wrist_offset : offset;
        keyframe.joints[l] = fitted.pixel[l] + Eigen::Vector2d(e, 0);
        sum_sq += e * e;
      }
      fitted.rms_px = std::sqrt(sum_sq / kNumLandmarks);
      fit.keyframes.push_back(fitted);
      keys.keyframes.push_back(keyframe);
    }
    fit.rms_px = std::hypot(fit.keyframes[0].rms_px, fit.keyframes[1].rms_px) / std::sqrt(2.0);
  }
};

TEST(FitQuality, VerdictRelativeToBodyHeight) {
  const Fixture good(2.0, 4.0);  // 0.5% of 400 px
  FitQuality q = AssessFit(good.fit, good.keys, MotionMode::k3d);
  EXPECT_DOUBLE_EQ(q.body_height_px, 400);
  EXPECT_EQ(q.verdict, FitVerdict::kGood);
  EXPECT_EQ(q.worst_frame, 30);
  EXPECT_EQ(q.worst_landmark, Landmark::kRWrist);
  EXPECT_DOUBLE_EQ(q.worst_landmark_px, 4.0);
  const Fixture fair(8.0, 8.0);  // 2%: check in 3D, good in the planar model
  EXPECT_EQ(AssessFit(fair.fit, fair.keys, MotionMode::k3d).verdict, FitVerdict::kCheck);
  EXPECT_EQ(AssessFit(fair.fit, fair.keys, MotionMode::kPlanar).verdict, FitVerdict::kGood);
  const Fixture poor(4.0, 150.0);  // one wrist far off
  q = AssessFit(poor.fit, poor.keys, MotionMode::k3d);
  EXPECT_EQ(q.verdict, FitVerdict::kPoor);
  EXPECT_GT(q.rms_fraction, FitThresholdsFor(MotionMode::k3d).poor);
  const std::string line = FitQualityLine(q);
  EXPECT_NE(line.find(": poor (good below 1.5%, poor above 3%); worst keyframe: frame 30"),
            std::string::npos)
      << line;
  EXPECT_NE(line.find("r_wrist 150.0 px off"), std::string::npos) << line;
}

TEST(FitQuality, UnmeasuredLandmarksAreNotTheWorst) {
  Fixture f(1.0, 90.0);
  f.fit.keyframes[1].measured[static_cast<int>(Landmark::kRWrist)] = false;
  const FitQuality q = AssessFit(f.fit, f.keys, MotionMode::kPlanar);
  EXPECT_NE(q.worst_landmark, Landmark::kRWrist);
  EXPECT_DOUBLE_EQ(q.worst_landmark_px, 1.0);
}

TEST(DepthGuessesLine, NamesEachKeyframesGuessesAndNothingWhereThereAreNone) {
  KeyframeDepth a{0, {}, {}, {}}, b{30, {}, {}, {}}, c{60, {}, {}, {}};
  a.unsure[Index(Part::kRForearm)] = a.unsure[Index(Part::kLFoot)] = true;
  c.unsure[Index(Part::kWaist)] = true;
  const std::string line = DepthGuessesLine({a, b, c});
  EXPECT_NE(line.find("depth hint): frame 0: r_forearm, l_foot; frame 60: waist"),
            std::string::npos)
      << line;
  EXPECT_EQ(line.find("frame 30"), std::string::npos) << line;
  EXPECT_EQ(DepthGuessesLine({b}), "");
  EXPECT_EQ(DepthGuessesLine({}), "");
}

TEST(SideDoubtsLine, GroupsEachKeyframesLimbsAndIsEmptyWithoutDoubts) {
  const std::string line =
      SideDoubtsLine({{0, false, 113.2, 43.6}, {0, true, 98, 23}, {75, true, 107, 24}});
  EXPECT_NE(line.find("follow the keys): frame 0: arms (113 px from its landmarks as labelled, 44 "
                      "px swapped), legs (98 px from its landmarks as labelled, 23 px swapped); "
                      "frame 75: legs (107"),
            std::string::npos)
      << line;
  EXPECT_EQ(SideDoubtsLine({}), "");
}

TEST(DepthSideIsAGuess, BelowTwiceTheClicksSquaredSpreadAtLeastAPixel) {
  EXPECT_TRUE(DepthSideIsAGuess(1.9, 0.1));  // exact keys: within 2 px^2
  EXPECT_FALSE(DepthSideIsAGuess(2.1, 0.1));
  EXPECT_TRUE(DepthSideIsAGuess(49, 5));  // hand keys 5 px RMS: within 50 px^2
  EXPECT_FALSE(DepthSideIsAGuess(51, 5));
}

}  // namespace
}  // namespace vmocap
