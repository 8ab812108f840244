// Tests of the detector initial trajectory in 3D: the joint limits, the detector's depth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "vmocap/trajectory/detector_trajectory.h"
#include "vmocap/trajectory/joint_limits.h"
#include "vmocap/trajectory/testing/detector_scene.h"
#include "vmocap/trajectory/testing/walk_scene.h"

namespace vmocap {
namespace {

using testing::DetectorScene;
using testing::ExpectPose;

// Where the detector bends an elbow the way no elbow bends (its wrist mirrored across the upper
// arm's line), the 3D fit finds a pose within the joint limits (the arm turned instead); without
// the limits it bends the elbow backwards.
TEST(DetectorTrajectory, KeepsTheJointsWithinTheirLimitsIn3d) {
  DetectorScene scene;
  for (int f = 8; f <= 22; ++f) {
    auto& joints = scene.observations[f].joints;
    const Eigen::Vector2d shoulder = joints[Index(Landmark::kRShoulder)]->pixel;
    const Eigen::Vector2d elbow = joints[Index(Landmark::kRElbow)]->pixel;
    const Eigen::Vector2d axis = (elbow - shoulder).normalized();
    Eigen::Vector2d& wrist = joints[Index(Landmark::kRWrist)]->pixel;
    const Eigen::Vector2d off = wrist - elbow;
    wrist = elbow + 2 * off.dot(axis) * axis - off;
  }
  // The worst joint beyond its limit (radians) and the worst mirrored wrist's distance from its
  // detection (px) over frames 8-22.
  const auto fit = [&](MotionMode mode, double limit_px_per_rad) {
    DetectorTrajectoryOptions options;
    options.mode = mode;
    options.limit_px_per_rad = limit_px_per_rad;
    const Trajectory t = DetectorTrajectory(
        scene.model, scene.camera, scene.keyframes, 30, scene.observations, {}, options);
    const PoseResiduals limits = JointLimitResidualsPx(1.0);
    std::vector<double> r(limits.count);
    double worst = 0, wrist_px = 0;
    for (int f = 8; f <= 22; ++f) {
      limits.evaluate(t.at(f), r.data());
      for (double v : r) worst = std::max(worst, std::abs(v));
      const Eigen::Vector2d wrist = scene.Pixels(t.at(f))[Index(Landmark::kRWrist)];
      wrist_px = std::max(
          wrist_px, (wrist - scene.observations[f].joints[Index(Landmark::kRWrist)]->pixel).norm());
    }
    return std::pair{worst, wrist_px};
  };
  const auto [with, with_px] = fit(MotionMode::k3d, DetectorTrajectoryOptions{}.limit_px_per_rad);
  const auto [without, without_px] = fit(MotionMode::k3d, 0);
  EXPECT_LT(with, 0.05);
  EXPECT_LT(with_px, 3.0);  // the arm turned to the detection, not held off it
  EXPECT_GT(without, 0.2);
  EXPECT_LT(without_px, 3.0);
  // The planar model cannot turn the arm: the limits are not used there.
  EXPECT_EQ(fit(MotionMode::kPlanar, 50), fit(MotionMode::kPlanar, 0));
}

// MediaPipe sometimes draws a limb much shorter in 3D than the person's (a forearm thrown toward
// the camera, arms overhead): a walk seen in 3D whose detector's right forearm has a third of its
// extent across the line of sight in frames 10-20, its depth component kept. Its direction would
// then point two to three times as steeply out of the image plane; taken over its usual length it
// keeps its depth. The frames' confidence says the detector is less sure there.
TEST(DetectorTrajectory, ADetectorsShortLimbDoesNotTurnSteeperInDepth) {
  DetectorScene scene;  // turned to face the camera: the arms swing in depth
  for (BodyPose& pose : scene.truth) {
    pose.rotation[0] = Eigen::Quaterniond(FacingRotation(Facing::kCamera));
    pose.root_position.x() = 0;
  }
  scene.KeyTheEnds();
  scene.observations = scene.Reobserved();
  scene.GiveTheTruthsDepth();
  double worst_depth = 0;
  for (int f = 0; f < scene.num_frames; ++f) {
    auto& joints = scene.observations[f].joints;
    if (f < 10 || f > 20) continue;
    const Eigen::Vector3d elbow = *joints[Index(Landmark::kRElbow)]->world;
    Eigen::Vector3d& wrist = *joints[Index(Landmark::kRWrist)]->world;
    const Eigen::Vector3d forearm = wrist - elbow;
    wrist = elbow + Eigen::Vector3d(forearm.x() / 3, forearm.y() / 3, forearm.z());
    worst_depth = std::max(worst_depth, std::abs(forearm.z()));
  }
  ASSERT_GT(worst_depth, 0.03);  // the walk's forearm leaves the image plane
  DetectorTrajectoryOptions options;
  options.mode = MotionMode::k3d;
  DetectorTrajectoryStats stats;
  const Trajectory t = scene.Track(options, &stats);
  for (int f = 1; f < scene.num_frames - 1; ++f) {
    const bool short_limb = f >= 10 && f <= 20;
    if (short_limb)
      EXPECT_LT(stats.confidence[f], 0.75) << f;  // 0.9 without the 3D lengths
    else
      EXPECT_GT(stats.confidence[f], 0.85) << f;
  }
  // The fitted forearm's depth (wrist behind elbow, metres) against the truth's, frames 10-20.
  double worst = 0;
  for (int f = 10; f <= 20; ++f) {
    const auto depth = [&](const BodyPose& pose) {
      BodyKinematics k;
      ForwardKinematics(scene.model, pose, &k);
      const Landmarks3d l = LandmarkPositions(scene.model, k);
      return l[Index(Landmark::kRWrist)].z() - l[Index(Landmark::kRElbow)].z();
    };
    worst = std::max(worst, std::abs(depth(t.at(f)) - depth(scene.truth[f])));
  }
  EXPECT_LT(worst, 0.003);  // 0.015 m taken over the short length
}

// A detector that loses a limb for a moment draws it short in 3D as well as in the wrong place
// in 2D: a walk whose right wrist is detected 7 px off, its forearm a third as long in 3D, in
// frames 14 and 15. The arm turns between frames 13 and 16 instead of following the detector
// there (and the frames either side stay as fitted).
TEST(DetectorTrajectory, BridgesAMomentTheDetectorLostALimb) {
  DetectorScene scene;
  scene.GiveTheTruthsDepth();
  for (int f = 0; f < scene.num_frames; ++f) {
    auto& joints = scene.observations[f].joints;
    if (f != 14 && f != 15) continue;
    auto& wrist = *joints[Index(Landmark::kRWrist)];
    const Eigen::Vector3d elbow = *joints[Index(Landmark::kRElbow)]->world;
    wrist.world = elbow + (*wrist.world - elbow) / 3;
    wrist.pixel += Eigen::Vector2d(7, 0);  // under the outlier distance (8 px)
  }
  // The worst distance of the right wrist from the truth's in frames 14 and 15, pixels.
  const auto worst = [&](double shrunk_limb_max_s) {
    DetectorTrajectoryOptions options;
    options.mode = MotionMode::k3d;
    options.shrunk_limb_max_s = shrunk_limb_max_s;
    const Trajectory t = scene.Track(options);
    double px = 0;
    for (int f : {14, 15})
      px = std::max(px,
                    (scene.Pixels(t.at(f))[Index(Landmark::kRWrist)] -
                     scene.Pixels(scene.truth[f])[Index(Landmark::kRWrist)])
                        .norm());
    return px;
  };
  EXPECT_LT(worst(DetectorTrajectoryOptions{}.shrunk_limb_max_s), 2.0);  // 1.1 (3 frames at 30 fps)
  EXPECT_GT(worst(0), 5.0);         // 6.9: followed the detector
  EXPECT_GT(worst(1.0 / 30), 5.0);  // a loss longer than the bridge (1 frame) is followed too
}

// The joint limits' per-part blocks are the whole residuals' rows, and the solver taking its
// Jacobian block by block reaches the very pose it reaches differentiating the whole.
TEST(JointLimitResidualsPx, PerPartBlocksMatchTheWhole) {
  const DetectorScene scene;
  BodyPose pose = scene.truth[7];
  for (int i = 1; i < kNumParts; ++i)  // every joint turned, some beyond their limits
    pose.rotation[i] =
        pose.rotation[i] * Eigen::Quaterniond(Eigen::AngleAxisd(
                               0.9, Eigen::Vector3d(std::sin(i), 1, std::cos(i)).normalized()));
  const PoseResiduals limits = JointLimitResidualsPx(50);
  std::vector<double> whole(limits.count), block(limits.count);
  limits.evaluate(pose, whole.data());
  int rows = 0, beyond = 0;
  for (int i = 0; i < kNumParts; ++i) {
    const auto [first, count] = limits.blocks[i];
    limits.evaluate_part(PartAt(i), pose.rotation[i], block.data());
    for (int r = 0; r < count; ++r) EXPECT_EQ(block[r], whole[first + r]) << "part " << i;
    rows += count;
  }
  for (double v : whole) beyond += v != 0;
  EXPECT_EQ(rows, limits.count);
  EXPECT_GT(beyond, 3);
  PoseResiduals whole_only = limits;
  whole_only.evaluate_part = nullptr;
  const auto targets = [&] {
    std::vector<PixelTarget> t;
    const auto pixels = scene.Pixels(scene.truth[8]);
    for (int i = 0; i < kNumLandmarks; ++i) {
      const LandmarkAnchor& anchor = scene.model.anchor(LandmarkAt(i));
      t.push_back({anchor.part, anchor.point_in_part, pixels[i], 1.0});
    }
    return t;
  }();
  const auto solve = [&](const PoseResiduals& prior) {
    return SolveDampedLeastSquaresIk(
        scene.model, scene.camera, pose, DofMask::Full3d(), targets, {}, nullptr, {}, &prior);
  };
  ExpectPose(solve(limits), solve(whole_only));
}

// A head turned to look aside (frames 10-20) with the shoulders kept: the ears' middle barely
// moves, the nose does. With the nose the fitted head turns with it; without, it keeps the
// keyframes' interpolation.
TEST(DetectorTrajectory, TheNoseTurnsTheHead) {
  DetectorScene scene;
  for (BodyPose& pose : scene.truth) {  // facing the camera
    pose.rotation[0] = Eigen::Quaterniond(FacingRotation(Facing::kCamera));
    pose.root_position.x() = 0;
  }
  for (int f = 10; f <= 20; ++f)
    scene.truth[f].rotation[Index(Part::kHead)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()));
  scene.KeyTheEnds();
  scene.observations = scene.Reobserved();
  scene.GiveTheTruthsDepth();
  DetectorTrajectoryOptions options;
  options.mode = MotionMode::k3d;
  for (int f = 0; f < scene.num_frames; ++f) {
    BodyKinematics k;
    ForwardKinematics(scene.model, scene.truth[f], &k);
    const auto seen = [&](const Eigen::Vector3d& in_head) {
      return ObservedLandmark{
          scene.camera.Project(k.ToCamera(Part::kHead, in_head)), 0.9, std::nullopt};
    };
    const Eigen::Vector3d crown = scene.model.end_in_part(Part::kHead);
    scene.observations[f].head = seen(options.head_fraction * crown);
    scene.observations[f].nose =
        seen(options.nose_in_head->x() * crown +
             options.nose_in_head->y() * crown.norm() * Eigen::Vector3d(0, 0, -1));
  }
  // The worst angle between the fitted head's rotation (in the camera frame) and the truth's over
  // frames 12-18, radians.
  const auto worst_turn = [&](const DetectorTrajectoryOptions& o) {
    const Trajectory t = scene.Track(o);
    double worst = 0;
    for (int f = 12; f <= 18; ++f) {
      BodyKinematics a, b;
      ForwardKinematics(scene.model, t.at(f), &a);
      ForwardKinematics(scene.model, scene.truth[f], &b);
      const Eigen::Quaterniond qa(a.camera_from_part[Index(Part::kHead)]);
      const Eigen::Quaterniond qb(b.camera_from_part[Index(Part::kHead)]);
      worst = std::max(worst, qa.angularDistance(qb));
    }
    return worst;
  };
  DetectorTrajectoryOptions without = options;
  without.nose_in_head.reset();
  EXPECT_LT(worst_turn(options), 0.1);
  EXPECT_GT(worst_turn(without), 0.5);
}

}  // namespace
}  // namespace vmocap
