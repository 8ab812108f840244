// Tests of the detector trajectory's per-landmark confidence (DetectorTrajectoryStats::
// landmark_confidence).
#include <gtest/gtest.h>

#include <algorithm>

#include "vmocap/trajectory/detector_trajectory.h"
#include "vmocap/trajectory/testing/detector_scene.h"

namespace vmocap {
namespace {

using testing::DetectorScene;

double At(const DetectorTrajectoryStats& stats, int frame, Landmark l) {
  return stats.landmark_confidence[frame][Index(l)];
}

TEST(LandmarkConfidence, SaysWhichLandmarkTheDetectorLostInAFrame) {
  DetectorScene scene;
  auto& wrist = *scene.observations[12].joints[Index(Landmark::kRWrist)];
  wrist.pixel += Eigen::Vector2d(0, 10);  // the far wrist, placed badly and scored low
  wrist.score = 0.3;
  DetectorTrajectoryStats stats;
  scene.Track({}, &stats);
  ASSERT_EQ(stats.landmark_confidence.size(), 31u);
  EXPECT_LT(At(stats, 12, Landmark::kRWrist), 0.1);
  EXPECT_GT(At(stats, 11, Landmark::kRWrist), 0.8);
  // The frame's other landmarks are sure but for the frame's worse fit (its confidence).
  for (Landmark l : {Landmark::kLWrist, Landmark::kRElbow, Landmark::kLKnee, Landmark::kRAnkle})
    EXPECT_GT(At(stats, 12, l), 0.55) << LandmarkName(l);
  // The keyed landmarks of a keyframe are sure; every landmark the detector gives agrees with a
  // frame's confidence where it fits (the scores are 0.9).
  for (int i = 0; i < kNumLandmarks; ++i) {
    EXPECT_EQ(stats.landmark_confidence[0][i], 1);
    EXPECT_EQ(stats.landmark_confidence[30][i], 1);
    if (testing::DetectorHas(LandmarkAt(i)) && LandmarkAt(i) != Landmark::kNeck &&
        LandmarkAt(i) != Landmark::kPelvis) {
      EXPECT_NEAR(stats.landmark_confidence[5][i], stats.confidence[5] * 0.9, 0.02)
          << LandmarkName(LandmarkAt(i));
    }
  }
  // What the detector does not give: the trunk's middle from the shoulders and hips; no head's
  // middle or hand knuckles in this scene.
  for (int f : {5, 12}) {
    EXPECT_EQ(At(stats, f, Landmark::kNeck),
              std::min(At(stats, f, Landmark::kLShoulder), At(stats, f, Landmark::kRShoulder)));
    EXPECT_EQ(At(stats, f, Landmark::kPelvis),
              std::min(At(stats, f, Landmark::kLHip), At(stats, f, Landmark::kRHip)));
    EXPECT_EQ(At(stats, f, Landmark::kChest),
              std::min(At(stats, f, Landmark::kNeck), At(stats, f, Landmark::kPelvis)));
    EXPECT_EQ(At(stats, f, Landmark::kHeadTop), 0);
    EXPECT_EQ(At(stats, f, Landmark::kLHandTip), 0);
  }
}

TEST(LandmarkConfidence, AFrameTheDetectorSkippedTakesTheLessOfItsNeighbours) {
  DetectorScene scene;
  std::vector<LandmarkObservation> every_other;
  for (const LandmarkObservation& o : scene.observations)
    if (o.frame % 2 == 0 || o.frame == 29) every_other.push_back(o);
  for (auto& j : every_other[5].joints)  // frame 10, scored low
    if (j) j->score = 0.3;
  scene.observations = every_other;
  DetectorTrajectoryStats stats;
  scene.Track({}, &stats);
  for (int f = 1; f < 29; f += 2)
    for (int i = 0; i < kNumLandmarks; ++i)
      EXPECT_EQ(stats.landmark_confidence[f][i],
                std::min(stats.landmark_confidence[f - 1][i], stats.landmark_confidence[f + 1][i]))
          << f << " " << LandmarkName(LandmarkAt(i));
  EXPECT_LT(At(stats, 9, Landmark::kLShoulder), 0.15);
  EXPECT_LT(At(stats, 11, Landmark::kLShoulder), 0.15);
  EXPECT_GT(At(stats, 13, Landmark::kLShoulder), 0.75);
}

// A forearm the detector draws a third of its length in 3D: its wrist is unsure, more than the
// elbow above it (the whole frame is: its confidence falls with the least length).
TEST(LandmarkConfidence, ALimbTheDetectorDrawsShortIsUnsureBelowTheShortPart) {
  DetectorScene scene;
  scene.GiveTheTruthsDepth();
  for (int f = 10; f <= 20; ++f) {
    auto& joints = scene.observations[f].joints;
    const Eigen::Vector3d elbow = *joints[Index(Landmark::kRElbow)]->world;
    Eigen::Vector3d& wrist = *joints[Index(Landmark::kRWrist)]->world;
    wrist = elbow + (wrist - elbow) / 3;
  }
  DetectorTrajectoryOptions options;
  options.mode = MotionMode::k3d;
  options.shrunk_limb_max_s = 0;  // followed, not bridged
  DetectorTrajectoryStats stats;
  scene.Track(options, &stats);
  for (int f = 10; f <= 20; ++f) {
    const double elbow = At(stats, f, Landmark::kRElbow);
    EXPECT_NEAR(At(stats, f, Landmark::kRWrist), elbow / 3, 0.05) << f;
    EXPECT_NEAR(elbow, At(stats, f, Landmark::kLElbow), 0.05) << f;
    EXPECT_LT(elbow, 0.4) << f;
  }
  EXPECT_GT(At(stats, 8, Landmark::kRWrist), 0.8);
}

}  // namespace
}  // namespace vmocap
