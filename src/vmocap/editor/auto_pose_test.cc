// Auto-pose: the detector's landmarks completed to the contract's 20, the neighbouring keyframes'
// reference, and the left/right check.
#include "vmocap/editor/auto_pose.h"

#include <gtest/gtest.h>

namespace vmocap::editor {
namespace {

using L = Landmark;

// A detection with every mapped landmark at (10 l, 5 l) and the extra points the estimates use.
FrameDetection Detection() {
  FrameDetection d;
  for (int l = 0; l < kNumLandmarks; ++l) {
    const L landmark = LandmarkAt(l);
    if (landmark == L::kHeadTop || landmark == L::kChest || landmark == L::kLHandTip ||
        landmark == L::kRHandTip)
      continue;
    d.joints[l] = DetectedPoint{Eigen::Vector2d(10.0 * l, 5.0 * l), 0.9};
  }
  d.joints[Index(L::kNeck)] = DetectedPoint{Eigen::Vector2d(100, 100), 0.8};
  d.joints[Index(L::kPelvis)] = DetectedPoint{Eigen::Vector2d(100, 200), 0.9};
  d.joints[Index(L::kLWrist)] = DetectedPoint{Eigen::Vector2d(150, 150), 0.9};
  d.extra_joints["left_ear"] = {Eigen::Vector2d(90, 60), 0.7};
  d.extra_joints["right_ear"] = {Eigen::Vector2d(110, 60), 0.9};
  d.extra_joints["left_index"] = {Eigen::Vector2d(160, 160), 0.5};
  d.extra_joints["left_pinky"] = {Eigen::Vector2d(160, 170), 0.9};
  d.extra_joints["right_index"] = {Eigen::Vector2d(0, 0), 0.9};
  d.extra_joints["right_pinky"] = {Eigen::Vector2d(0, 0), 0.9};
  return d;
}

TEST(AutoPoseFromDetection, CompletesTheFourLandmarksTheDetectorLacks) {
  const auto pose = AutoPoseFromDetection(Detection());
  ASSERT_TRUE(pose.has_value());
  for (int l = 0; l < kNumLandmarks; ++l) ASSERT_TRUE(pose->joints[l].has_value()) << l;
  // The crown beyond the ears' midpoint (100, 60) on the line from the neck (100, 100).
  const Eigen::Vector2d crown = *pose->joints[Index(L::kHeadTop)];
  EXPECT_NEAR(crown.x(), 100, 1e-9);
  EXPECT_LT(crown.y(), 60);
  EXPECT_GT(crown.y(), 20);
  EXPECT_DOUBLE_EQ(pose->score[Index(L::kHeadTop)], 0.7);  // the lowest of its points
  // The chest between the pelvis and the neck, nearer the neck.
  const Eigen::Vector2d chest = *pose->joints[Index(L::kChest)];
  EXPECT_NEAR(chest.x(), 100, 1e-9);
  EXPECT_GT(chest.y(), 100);
  EXPECT_LT(chest.y(), 150);
  // The hand tip beyond the knuckles' midpoint (160, 165) from the wrist (150, 150).
  const Eigen::Vector2d tip = *pose->joints[Index(L::kLHandTip)];
  EXPECT_GT(tip.x(), 160);
  EXPECT_NEAR((tip.y() - 150) / (tip.x() - 150), 1.5, 1e-9);
  EXPECT_TRUE(pose->estimated[Index(L::kLHandTip)]);
  EXPECT_FALSE(pose->estimated[Index(L::kLWrist)]);
  EXPECT_EQ(*pose->joints[Index(L::kLKnee)], Detection().joints[Index(L::kLKnee)]->pixel);
  // The trunk's landmarks moved along MediaPipe's hips-to-shoulders line onto the contract's.
  EXPECT_NEAR(pose->joints[Index(L::kNeck)]->y(), 120, 1e-9);
  EXPECT_NEAR(pose->joints[Index(L::kPelvis)]->y(), 186, 1e-9);
}

TEST(AutoPoseFromDetection, NoPersonNoPose) {
  EXPECT_FALSE(AutoPoseFromDetection(FrameDetection{}).has_value());
  FrameDetection no_ears = Detection();
  no_ears.extra_joints.erase("left_ear");
  EXPECT_FALSE(AutoPoseFromDetection(no_ears).has_value());
}

Keyframe Key(int frame, double x) {
  Keyframe k;
  k.frame = frame;
  for (int l = 0; l < kNumLandmarks; ++l) k.joints[l] = Eigen::Vector2d(x, l);
  return k;
}

TEST(NeighbourReference, InterpolatesTheNearestKeyframesAndSkipsTheFrameItself) {
  const std::vector<Keyframe> keys = {Key(0, 0), Key(10, 100), Key(20, 500), Key(30, 900)};
  EXPECT_DOUBLE_EQ(NeighbourReference(keys, 15)[0]->x(), 300);
  EXPECT_DOUBLE_EQ(NeighbourReference(keys, 20)[0]->x(), 500);  // 10 and 30, halfway
  EXPECT_DOUBLE_EQ(NeighbourReference(keys, 40)[0]->x(), 900);  // the last one only
  std::vector<Keyframe> gaps = keys;
  gaps[1].joints[3].reset();
  EXPECT_DOUBLE_EQ(NeighbourReference(gaps, 15)[3]->x(), 500);  // the other one's
  EXPECT_FALSE(NeighbourReference({}, 5)[0].has_value());
}

TEST(CheckLeftRight, SwapsTheLimbsThatAgreeWithTheNeighboursSwapped) {
  const auto proposed = AutoPoseFromDetection(Detection());
  ASSERT_TRUE(proposed.has_value());
  // The reference: the proposal with its legs exchanged and everything moved by a few pixels.
  Landmarks2d reference = proposed->joints;
  for (auto& p : reference) *p += Eigen::Vector2d(3, -2);
  for (auto [l, r] : {std::pair{L::kLHip, L::kRHip},
                      std::pair{L::kLKnee, L::kRKnee},
                      std::pair{L::kLAnkle, L::kRAnkle},
                      std::pair{L::kLToe, L::kRToe}})
    std::swap(reference[Index(l)], reference[Index(r)]);
  AutoPose pose = *proposed;
  CheckLeftRight(reference, &pose);
  EXPECT_TRUE(pose.swapped_legs);
  EXPECT_FALSE(pose.swapped_arms);
  EXPECT_EQ(*pose.joints[Index(L::kLKnee)], *proposed->joints[Index(L::kRKnee)]);
  EXPECT_EQ(*pose.joints[Index(L::kLWrist)], *proposed->joints[Index(L::kLWrist)]);
  // Without a reference nothing changes.
  AutoPose alone = *proposed;
  CheckLeftRight(Landmarks2d{}, &alone);
  EXPECT_FALSE(alone.swapped_legs || alone.swapped_arms);
}

}  // namespace
}  // namespace vmocap::editor
