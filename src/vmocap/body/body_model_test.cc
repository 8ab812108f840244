#include "vmocap/body/body_model.h"

#include <gtest/gtest.h>

#include <random>

namespace vmocap {
namespace {

BodyPose RandomPose(std::mt19937& rng, double max_angle) {
  std::uniform_real_distribution<double> u(-1, 1);
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0.2 * u(rng), 0.1 * u(rng), 3 + 0.5 * u(rng));
  for (auto& q : pose.rotation) {
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    q = Eigen::Quaterniond(Eigen::AngleAxisd(max_angle * u(rng), axis));
  }
  return pose;
}

TEST(BodyModel, RestPoseLandmarksMatchProportions) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  EXPECT_NEAR(model.height(), 1.7, 1e-12);
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0, 0, 3);
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Landmarks3d l = LandmarkPositions(model, k);
  // Crown above the pelvis by the spine length; toes below by the leg length; subject's left is +x.
  EXPECT_NEAR(l[Index(Landmark::kHeadTop)].y(), -0.47 * 1.7, 1e-9);
  EXPECT_NEAR(l[Index(Landmark::kLToe)].y(), 0.53 * 1.7, 1e-9);
  EXPECT_GT(l[Index(Landmark::kLShoulder)].x(), 0);
  EXPECT_LT(l[Index(Landmark::kRHip)].x(), 0);
  EXPECT_LT(l[Index(Landmark::kLToe)].z(), 3.0);  // toes point toward the camera when facing it
  EXPECT_NEAR(
      (l[Index(Landmark::kLElbow)] - l[Index(Landmark::kLShoulder)]).norm(), 0.186 * 1.7, 1e-9);
}

TEST(BodyModel, ChainsRunFromTheRoot) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const std::vector<Part> expected = {
      Part::kWaist, Part::kChest, Part::kLUpperArm, Part::kLForearm, Part::kLHand};
  EXPECT_EQ(model.chain(Part::kLHand), expected);
  EXPECT_EQ(model.chain(Part::kWaist), std::vector<Part>{Part::kWaist});
}

// The analytic point Jacobian against central finite differences of Apply + ForwardKinematics, for
// every landmark and every parameter, in 3D and planar parameterisations.
void CheckJacobianAgainstFiniteDifferences(const DofMask& mask, std::uint32_t seed) {
  const BodyModel model(BodyDimensions::ForHeight(1.75));
  std::mt19937 rng(seed);
  const BodyPose pose = RandomPose(rng, 1.0);
  const PoseParameterization param(mask);
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, param.num_parameters());
  const double h = 1e-6;
  for (int l = 0; l < kNumLandmarks; ++l) {
    const LandmarkAnchor& anchor = model.anchor(LandmarkAt(l));
    const Eigen::Vector3d p = k.ToCamera(anchor.part, anchor.point_in_part);
    param.PointJacobian(model, k, anchor.part, p, J);
    for (int c = 0; c < param.num_parameters(); ++c) {
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(param.num_parameters());
      dx[c] = h;
      BodyKinematics kp, km;
      ForwardKinematics(model, param.Apply(pose, dx), &kp);
      ForwardKinematics(model, param.Apply(pose, -dx), &km);
      const Eigen::Vector3d numeric = (kp.ToCamera(anchor.part, anchor.point_in_part) -
                                       km.ToCamera(anchor.part, anchor.point_in_part)) /
                                      (2 * h);
      EXPECT_LT((numeric - J.col(c)).norm(), 1e-7)
          << LandmarkName(LandmarkAt(l)) << " column " << c << " analytic " << J.col(c).transpose()
          << " numeric " << numeric.transpose();
    }
  }
}

TEST(PoseParameterization, JacobianMatchesFiniteDifferences3d) {
  CheckJacobianAgainstFiniteDifferences(DofMask::Full3d(), 1);
  CheckJacobianAgainstFiniteDifferences(DofMask::Full3d(), 2);
}

TEST(PoseParameterization, JacobianMatchesFiniteDifferencesPlanar) {
  CheckJacobianAgainstFiniteDifferences(DofMask::Planar(), 3);
}

TEST(PoseParameterization, PlanarHasOneRotationPerPart) {
  const PoseParameterization planar(DofMask::Planar());
  EXPECT_EQ(planar.num_parameters(), 2 + kNumParts);
  DofMask frozen = DofMask::Planar();
  frozen.Freeze(Part::kRForearm);
  const PoseParameterization p(frozen);
  EXPECT_EQ(p.num_parameters(), 1 + kNumParts);
  EXPECT_EQ(p.rotation_column(Part::kRForearm, 2), -1);
}

TEST(PoseParameterization, PlanarIncrementKeepsDepth) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PoseParameterization planar(DofMask::Planar());
  const BodyPose rest;
  Eigen::VectorXd x = Eigen::VectorXd::Constant(planar.num_parameters(), 0.3);
  BodyKinematics before, after;
  ForwardKinematics(model, rest, &before);
  ForwardKinematics(model, planar.Apply(rest, x), &after);
  for (int i = 0; i < kNumParts; ++i) {
    EXPECT_NEAR(after.joint_position[i].z(), before.joint_position[i].z(), 1e-12);
  }
}

TEST(InterpolatePoses, EndsAndMidpoint) {
  std::mt19937 rng(7);
  const BodyPose a = RandomPose(rng, 1.0), b = RandomPose(rng, 1.0);
  const BodyPose m0 = InterpolatePoses(a, b, 0), m1 = InterpolatePoses(a, b, 1);
  for (int i = 0; i < kNumParts; ++i) {
    EXPECT_LT(m0.rotation[i].angularDistance(a.rotation[i]), 1e-9);
    EXPECT_LT(m1.rotation[i].angularDistance(b.rotation[i]), 1e-9);
    // Rotation about one axis, angle split evenly: the midpoint is equally far from both ends.
    const BodyPose mid = InterpolatePoses(a, b, 0.5);
    EXPECT_NEAR(mid.rotation[i].angularDistance(a.rotation[i]),
                mid.rotation[i].angularDistance(b.rotation[i]),
                1e-9);
  }
  EXPECT_LT((InterpolatePoses(a, b, 0.25).root_position -
             (0.75 * a.root_position + 0.25 * b.root_position))
                .norm(),
            1e-12);
}

TEST(InterpolatePoses, EachPartAtItsOwnFraction) {
  std::mt19937 rng(8);
  const BodyPose a = RandomPose(rng, 1.0), b = RandomPose(rng, 1.0);
  std::array<double, kNumParts> t;
  for (int i = 0; i < kNumParts; ++i) t[i] = (i + 1.0) / (kNumParts + 1);
  const BodyPose mixed = InterpolatePoses(a, b, t);
  for (int i = 0; i < kNumParts; ++i) {
    EXPECT_LT(mixed.rotation[i].angularDistance(InterpolatePoses(a, b, t[i]).rotation[i]), 1e-12)
        << PartName(PartAt(i));
  }
  // The root position goes with the root part.
  EXPECT_LT((mixed.root_position - InterpolatePoses(a, b, t[0]).root_position).norm(), 1e-12);
}

}  // namespace
}  // namespace vmocap
