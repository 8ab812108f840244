// Tests of the analytic two-link IK and its image-plane limb solve.
#include "vmocap/ik/two_link_ik.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace vmocap {
namespace {

TEST(SolveTwoLink, RoundTripsRandomReachableTargetsOnBothBranches) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> length(0.1, 0.5),
      angle(-std::numbers::pi, std::numbers::pi), bend(0.05, std::numbers::pi - 0.05);
  for (int trial = 0; trial < 2000; ++trial) {
    const double l1 = length(rng), l2 = length(rng);
    const double sign = trial % 2 ? 1.0 : -1.0;
    const TwoLinkSolution truth{angle(rng), sign * bend(rng), true};
    const Eigen::Vector2d target = TwoLinkEnd(l1, l2, truth);
    const TwoLinkSolution solved = SolveTwoLink(l1, l2, target, sign);
    ASSERT_TRUE(solved.reachable);
    EXPECT_LT((TwoLinkEnd(l1, l2, solved) - target).norm(), 1e-9);
    EXPECT_NEAR(solved.theta2, truth.theta2, 1e-6);  // same branch: the same angles
    EXPECT_NEAR(std::remainder(solved.theta1 - truth.theta1, 2 * std::numbers::pi), 0, 1e-6);
    EXPECT_EQ(solved.theta2 > 0, sign > 0);
  }
}

TEST(SolveTwoLink, DefaultBranchBendsPositively) {
  const TwoLinkSolution s = SolveTwoLink(0.3, 0.25, Eigen::Vector2d(0.2, 0.3));
  EXPECT_GT(s.theta2, 0);
  const TwoLinkSolution other = SolveTwoLink(0.3, 0.25, Eigen::Vector2d(0.2, 0.3), -1);
  EXPECT_NEAR(other.theta2, -s.theta2, 1e-12);
  EXPECT_LT((TwoLinkEnd(0.3, 0.25, other) - Eigen::Vector2d(0.2, 0.3)).norm(), 1e-12);
}

TEST(SolveTwoLink, UnreachableTargetsStretchOrFoldTowardsThem) {
  // Too far: the straight chain points at the target.
  const TwoLinkSolution far = SolveTwoLink(0.3, 0.2, Eigen::Vector2d(-1.0, 1.0));
  EXPECT_FALSE(far.reachable);
  EXPECT_DOUBLE_EQ(far.theta2, 0);
  EXPECT_NEAR(far.theta1, std::atan2(1.0, -1.0), 1e-12);
  EXPECT_LT((TwoLinkEnd(0.3, 0.2, far).normalized() - Eigen::Vector2d(-1, 1).normalized()).norm(),
            1e-12);
  // Too near (inside |l1 - l2|): folded, the end on the target's side.
  const TwoLinkSolution near = SolveTwoLink(0.3, 0.2, Eigen::Vector2d(0.0, 0.05));
  EXPECT_FALSE(near.reachable);
  EXPECT_NEAR(std::abs(near.theta2), std::numbers::pi, 1e-12);
  EXPECT_LT((TwoLinkEnd(0.3, 0.2, near) - Eigen::Vector2d(0.0, 0.1)).norm(), 1e-12);
  // Degenerate: equal links and the target at the base. Finite angles.
  const TwoLinkSolution zero = SolveTwoLink(0.3, 0.3, Eigen::Vector2d::Zero());
  EXPECT_TRUE(std::isfinite(zero.theta1) && std::isfinite(zero.theta2));
  EXPECT_LT(TwoLinkEnd(0.3, 0.3, zero).norm(), 1e-12);
}

// A pose whose limbs move in the image plane: the body turned to face `facing_rad` about the
// vertical, and every part rotated about the optical axis.
BodyPose RandomPlanarPose(std::mt19937& rng, double facing_rad) {
  std::uniform_real_distribution<double> u(-1, 1);
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0.3 * u(rng), 0.1 * u(rng), 3.5 + 0.5 * u(rng));
  const Eigen::Matrix3d facing =
      Eigen::AngleAxisd(facing_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // Every part frame is R_z(alpha_part) * facing; relative rotations are facing^T R_z(phi) facing.
  for (int i = 0; i < kNumParts; ++i) {
    const Eigen::Matrix3d rz =
        Eigen::AngleAxisd(1.2 * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    pose.rotation[i] = Eigen::Quaterniond(i == 0 ? Eigen::Matrix3d(rz * facing)
                                                 : facing.transpose() * rz * facing);
  }
  return pose;
}

TEST(SolveLimbInImagePlane, RoundTripsPlanarPosesThroughForwardKinematics) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  int tested = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const BodyPose truth = RandomPlanarPose(rng, trial % 4 * std::numbers::pi / 2);
    for (Part distal : {Part::kLHand, Part::kRHand, Part::kLFoot, Part::kRFoot}) {
      const Eigen::Vector3d point = 0.4 * model.end_in_part(distal);
      const LimbChain limb = LimbEndingIn(distal, point);
      BodyKinematics k;
      ForwardKinematics(model, truth, &k);
      const Eigen::Vector3d truth_point = k.ToCamera(distal, point);
      // Start from a different bend of the same limb (same branch) and solve back.
      BodyPose start = truth;
      for (Part p : {limb.upper, limb.middle}) {
        start.rotation[Index(p)] =
            start.rotation[Index(p)] *
            Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * u(rng), Eigen::Vector3d::UnitX()));
      }
      const double bend = LimbBend(model, truth, limb);
      if (std::abs(bend) < 0.05) continue;  // near-straight limbs have no well-defined branch
      const LimbIkResult result = SolveLimbInImagePlane(
          model, camera, truth, limb, camera.Project(truth_point), bend > 0 ? 1 : -1);
      ASSERT_TRUE(result.reachable);
      ForwardKinematics(model, result.pose, &k);
      EXPECT_LT((k.ToCamera(distal, point) - truth_point).norm(), 1e-9) << PartName(distal);
      EXPECT_NEAR(LimbBend(model, result.pose, limb), bend, 1e-9);
      ++tested;
    }
  }
  EXPECT_GT(tested, 1000);
}

TEST(SolveLimbInImagePlane, OtherBranchBendsTheOtherWayToTheSamePixel) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  std::mt19937 rng(11);
  const BodyPose pose = RandomPlanarPose(rng, std::numbers::pi / 2);
  const LimbChain leg = LimbEndingIn(Part::kLFoot, Eigen::Vector3d::Zero());  // the ankle
  const double bend = LimbBend(model, pose, leg);
  ASSERT_GT(std::abs(bend), 0.05);
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Eigen::Vector2d pixel = camera.Project(k.ToCamera(Part::kLFoot, leg.point_in_distal));
  const LimbIkResult other =
      SolveLimbInImagePlane(model, camera, pose, leg, pixel, bend > 0 ? -1 : 1);
  EXPECT_NEAR(LimbBend(model, other.pose, leg), -bend, 1e-9);
  ForwardKinematics(model, other.pose, &k);
  EXPECT_LT((camera.Project(k.ToCamera(Part::kLFoot, leg.point_in_distal)) - pixel).norm(), 1e-9);
}

TEST(SolveLimbInImagePlane, UnreachablePixelStretchesTheLimbTowardsIt) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  BodyPose pose;  // rest pose, facing the camera
  pose.root_position = Eigen::Vector3d(0, 0, 3);
  const LimbChain arm = LimbEndingIn(Part::kLHand, Eigen::Vector3d::Zero());  // the wrist
  const Eigen::Vector2d far_pixel(639, 0);
  const LimbIkResult result = SolveLimbInImagePlane(model, camera, pose, arm, far_pixel, 1);
  EXPECT_FALSE(result.reachable);
  BodyKinematics k;
  ForwardKinematics(model, result.pose, &k);
  const Eigen::Vector2d shoulder = camera.Project(k.joint_position[Index(Part::kLUpperArm)]);
  const Eigen::Vector2d elbow = camera.Project(k.joint_position[Index(Part::kLForearm)]);
  const Eigen::Vector2d wrist = camera.Project(k.ToCamera(Part::kLHand, Eigen::Vector3d::Zero()));
  for (const Eigen::Vector2d& p : {elbow, wrist}) {
    ASSERT_TRUE(p.allFinite());
    const Eigen::Vector2d d = (p - shoulder).normalized(),
                          want = (far_pixel - shoulder).normalized();
    EXPECT_LT((d - want).norm(), 1e-6);
  }
  EXPECT_NEAR(std::abs(LimbBend(model, result.pose, arm)), 0, 1e-9);
}

}  // namespace
}  // namespace vmocap
