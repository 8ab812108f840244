// Tests of the detector trajectory's per-landmark confidence (DetectorTrajectoryStats::
// landmark_confidence) and of where its landmarks sit on the model.
#include <gtest/gtest.h>

#include <algorithm>
#include <tuple>

#include "vmocap/trajectory/detector_landmarks_internal.h"
#include "vmocap/trajectory/detector_trajectory.h"
#include "vmocap/trajectory/testing/detector_scene.h"
#include "vmocap/trajectory/testing/walk_scene.h"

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

// Keyframes at frames 3 and 30: the first keys neither the trunk's middle nor the right wrist. The
// trunk's middle follows the keyed shoulders and hips; the wrist is the detector's.
TEST(LandmarkConfidence, AKeyframesUnkeyedLandmarksAreTheDetectorsAndItsTrunkTheKeyedOnes) {
  DetectorScene scene;
  scene.keyframes = {testing::ExactKeyframe(scene.model, scene.camera, 3, scene.truth[3]),
                     testing::ExactKeyframe(scene.model, scene.camera, 30, scene.truth[30])};
  for (Landmark l : {Landmark::kNeck, Landmark::kChest, Landmark::kRWrist})
    scene.keyframes[0].measured[Index(l)] = false;
  DetectorTrajectoryStats stats;
  DetectorTrajectory(
      scene.model, scene.camera, scene.keyframes, 30, scene.observations, {}, {}, &stats);
  ASSERT_EQ(stats.landmark_confidence.size(), 28u);  // frames 3..30
  const auto at = [&](int frame, Landmark l) {
    return stats.landmark_confidence[frame - 3][Index(l)];
  };
  EXPECT_EQ(at(3, Landmark::kNeck), 1);
  EXPECT_EQ(at(3, Landmark::kChest), 1);
  EXPECT_EQ(at(3, Landmark::kLWrist), 1);
  EXPECT_NEAR(at(3, Landmark::kRWrist), 0.9, 0.02);  // the detector's score, where it agrees
  EXPECT_NEAR(at(6, Landmark::kLWrist), 0.9 * stats.confidence[3], 0.02);
}

// The head's middle and the knuckles, detected where the model has them, are as sure as the rest.
TEST(LandmarkConfidence, TheHeadAndTheHandTipsFromTheirOwnPoints) {
  DetectorScene scene;
  const DetectorTrajectoryOptions options;
  for (int f = 0; f < scene.num_frames; ++f) {
    BodyKinematics k;
    ForwardKinematics(scene.model, scene.truth[f], &k);
    const auto seen = [&](Part part, const Eigen::Vector3d& in_part) {
      return ObservedLandmark{scene.camera.Project(k.ToCamera(part, in_part)), 0.9, std::nullopt};
    };
    scene.observations[f].head =
        seen(Part::kHead, options.head_fraction * scene.model.end_in_part(Part::kHead));
    for (Landmark l : {Landmark::kLHandTip, Landmark::kRHandTip}) {
      const LandmarkAnchor& anchor = scene.model.anchor(l);
      scene.observations[f].joints[Index(l)] =
          seen(anchor.part, options.hand_fraction * anchor.point_in_part);
    }
  }
  DetectorTrajectoryStats stats;
  scene.Track(options, &stats);
  for (int f : {5, 12, 20})
    for (Landmark l : {Landmark::kHeadTop, Landmark::kLHandTip, Landmark::kRHandTip})
      EXPECT_NEAR(At(stats, f, l), 0.9 * stats.confidence[f], 0.03) << f << " " << LandmarkName(l);
}

// A forearm the detector draws a third of its length in 3D: its wrist is unsure, more than the
// elbow above it (the whole frame is: its confidence falls with the least length).
TEST(LandmarkConfidence, ALimbTheDetectorDrawsShortIsUnsureBelowTheShortPart) {
  DetectorScene scene;
  scene.GiveTheTruthsDepth();
  for (int f = 10; f <= 20; ++f) {
    auto& joints = scene.observations[f].joints;
    // The right forearm and, shifted with its foot, the left shin a third of their length.
    for (auto [top, end, below] :
         {std::tuple{Landmark::kRElbow, Landmark::kRWrist, Landmark::kRWrist},
          std::tuple{Landmark::kLKnee, Landmark::kLAnkle, Landmark::kLToe}}) {
      const Eigen::Vector3d from = *joints[Index(top)]->world;
      Eigen::Vector3d& to = *joints[Index(end)]->world;
      const Eigen::Vector3d shift = (from + (to - from) / 3) - to;
      to += shift;
      if (below != end) *joints[Index(below)]->world += shift;
    }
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
    const double knee = At(stats, f, Landmark::kLKnee);
    EXPECT_NEAR(At(stats, f, Landmark::kLAnkle), knee / 3, 0.05) << f;
    EXPECT_NEAR(At(stats, f, Landmark::kLToe), knee / 3, 0.05) << f;  // the foot keeps its length
    EXPECT_NEAR(knee, At(stats, f, Landmark::kRKnee), 0.05) << f;
  }
  EXPECT_GT(At(stats, 8, Landmark::kRWrist), 0.8);
}

// A wrist beyond the joint sits on the hand's axis where the frame's knuckles are seen, else on the
// forearm's line; short of it, and an ankle, on the segment; the other landmarks at their anchors.
TEST(DetectedPoint, PlacesTheWristsAndAnklesAlongTheirSegments) {
  using detector_internal::DetectedPoint;
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  DetectorTrajectoryOptions options;
  options.along[Index(Landmark::kLWrist)] = 0.2;
  options.along[Index(Landmark::kRWrist)] = -0.1;
  options.along[Index(Landmark::kLAnkle)] = -0.1;
  options.along[Index(Landmark::kLKnee)] = 0.3;  // not a landmark `along` places
  detector_internal::Observed joints{};
  const Eigen::Vector3d forearm = model.end_in_part(Part::kLForearm);
  const Eigen::Vector3d hand = model.end_in_part(Part::kLHand);
  const auto expect = [](const detector_internal::PointOnModel& p, Part part, Eigen::Vector3d at) {
    EXPECT_EQ(p.part, part) << PartName(part);
    EXPECT_NEAR((p.point_in_part - at).norm(), 0, 1e-12) << PartName(part);
  };
  expect(DetectedPoint(model, Landmark::kLWrist, joints, options), Part::kLForearm, 1.2 * forearm);
  joints[Index(Landmark::kLHandTip)] = ObservedLandmark{{0, 0}, 0.9, std::nullopt};
  expect(DetectedPoint(model, Landmark::kLWrist, joints, options),
         Part::kLHand,
         0.2 * forearm.norm() / hand.norm() * hand);
  expect(DetectedPoint(model, Landmark::kRWrist, joints, options),
         Part::kRForearm,
         0.9 * model.end_in_part(Part::kRForearm));
  // The right wrist beyond its joint goes onto the hand by its own knuckles, not the left's; the
  // knuckles not used by the fit (options.use) do not hold the hand; at most to the hand's tip.
  options.along[Index(Landmark::kRWrist)] = 0.2;
  expect(DetectedPoint(model, Landmark::kRWrist, joints, options),
         Part::kRForearm,
         1.2 * model.end_in_part(Part::kRForearm));
  joints[Index(Landmark::kRHandTip)] = ObservedLandmark{{0, 0}, 0.9, std::nullopt};
  options.use[Index(Landmark::kRHandTip)] = false;
  expect(DetectedPoint(model, Landmark::kRWrist, joints, options),
         Part::kRForearm,
         1.2 * model.end_in_part(Part::kRForearm));
  options.use[Index(Landmark::kRHandTip)] = true;
  options.along[Index(Landmark::kRWrist)] = 0.9;
  expect(DetectedPoint(model, Landmark::kRWrist, joints, options),
         Part::kRHand,
         model.end_in_part(Part::kRHand));
  expect(DetectedPoint(model, Landmark::kLAnkle, joints, options),
         Part::kLShin,
         0.9 * model.end_in_part(Part::kLShin));
  expect(DetectedPoint(model, Landmark::kLKnee, joints, options),
         model.anchor(Landmark::kLKnee).part,
         model.anchor(Landmark::kLKnee).point_in_part);
  expect(DetectedPoint(model, Landmark::kRAnkle, joints, options),
         model.anchor(Landmark::kRAnkle).part,
         model.anchor(Landmark::kRAnkle).point_in_part);
}

}  // namespace
}  // namespace vmocap
