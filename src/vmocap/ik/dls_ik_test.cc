// Tests of the damped least squares IK.
#include "vmocap/ik/dls_ik.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

namespace vmocap {
namespace {

// From 2D targets the 3D problem has stationary points where a link lies in the image plane (the
// fold of its projection: a first-order step cannot tell towards or away from the camera), so the
// poses here reach towards the camera, and the goal lies within ~0.4 rad of the start, as for a
// pose interpolated between keyframes.
TEST(SolveDampedLeastSquaresIk, ReachesPixelTargetsOfANearbyPoseIn3d) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    BodyPose start;
    start.root_position = Eigen::Vector3d(0, 0, 3);
    start.rotation[Index(Part::kRUpperArm)] = Eigen::AngleAxisd(-0.9, Eigen::Vector3d::UnitX());
    start.rotation[Index(Part::kRForearm)] = Eigen::AngleAxisd(-0.6, Eigen::Vector3d::UnitX());
    BodyPose goal = start;
    for (Part p : {Part::kRUpperArm, Part::kRForearm}) {
      goal.rotation[Index(p)] =
          goal.rotation[Index(p)] *
          Eigen::Quaterniond(Eigen::AngleAxisd(
              0.4 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()));
    }
    BodyKinematics k;
    ForwardKinematics(model, goal, &k);
    std::vector<PixelTarget> targets;
    for (Landmark l : {Landmark::kRElbow, Landmark::kRWrist}) {
      const LandmarkAnchor& a = model.anchor(l);
      targets.push_back(
          {a.part, a.point_in_part, camera.Project(k.ToCamera(a.part, a.point_in_part))});
    }
    DofMask mask = DofMask::Full3d();
    mask.root_translation = {false, false, false};
    for (int i = 0; i < kNumParts; ++i) {
      if (PartAt(i) != Part::kRUpperArm && PartAt(i) != Part::kRForearm) mask.Freeze(PartAt(i));
    }
    DlsIkSummary summary;
    const BodyPose solved =
        SolveDampedLeastSquaresIk(model, camera, start, mask, targets, {}, &summary);
    EXPECT_GT(summary.initial_rms_px, 1.0);
    EXPECT_LT(summary.final_rms_px, 1e-6)
        << "trial " << trial << " iterations " << summary.iterations;
    // Frozen parts did not move.
    EXPECT_TRUE(
        solved.rotation[Index(Part::kLUpperArm)].isApprox(start.rotation[Index(Part::kLUpperArm)]));
    EXPECT_TRUE(solved.root_position.isApprox(start.root_position));
  }
}

// A forearm turned toward the camera, only its rotation free, and its wrist's pixel as the one
// target: the pixels leave its depth open (towards or away from the camera).
struct ForearmScene {
  BodyModel model{BodyDimensions::ForHeight(1.7)};
  PinholeCamera camera = PinholeCamera::Default(640, 480);
  BodyPose start;
  DofMask mask = DofMask::Full3d();
  const LandmarkAnchor& elbow = model.anchor(Landmark::kRElbow);
  const LandmarkAnchor& wrist = model.anchor(Landmark::kRWrist);
  std::vector<PixelTarget> targets;

  ForearmScene() {
    start.root_position = Eigen::Vector3d(0, 0, 3);
    start.rotation[Index(Part::kRForearm)] = Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitX());
    mask.root_translation = {false, false, false};
    for (int i = 0; i < kNumParts; ++i)
      if (PartAt(i) != Part::kRForearm) mask.Freeze(PartAt(i));
    targets = {{wrist.part, wrist.point_in_part, Wrist(start)}};
  }
  Eigen::Vector2d Wrist(const BodyPose& pose) const {
    BodyKinematics k;
    ForwardKinematics(model, pose, &k);
    return camera.Project(k.ToCamera(wrist.part, wrist.point_in_part));
  }
  // How far the wrist lies behind the elbow, metres.
  double WristBehindElbow(const BodyPose& pose) const {
    BodyKinematics k;
    ForwardKinematics(model, pose, &k);
    return k.ToCamera(wrist.part, wrist.point_in_part).z() -
           k.ToCamera(elbow.part, elbow.point_in_part).z();
  }
};

// A depth target (a detector's 3D) picks the side and the pixels still fit.
TEST(SolveDampedLeastSquaresIk, ADepthTargetSetsWhatThePixelsLeaveOpen) {
  const ForearmScene scene;
  const double dz = scene.WristBehindElbow(scene.start);
  ASSERT_LT(dz, -0.05);  // the start's wrist is nearer the camera than its elbow
  // The same pixels with the wrist as far behind the elbow: the other solution.
  const std::vector<DepthTarget> depths = {{scene.elbow.part,
                                            scene.wrist.part,
                                            scene.elbow.point_in_part,
                                            scene.wrist.point_in_part,
                                            -dz,
                                            200}};
  DlsIkOptions options;
  options.max_iterations = 200;
  const BodyPose solved = SolveDampedLeastSquaresIk(
      scene.model, scene.camera, scene.start, scene.mask, scene.targets, options, nullptr, depths);
  EXPECT_NEAR(scene.WristBehindElbow(solved), -dz, 0.01);
  EXPECT_LT((scene.Wrist(solved) - scene.targets[0].pixel).norm(), 1.0);
}

// A prior on the pose alone (here: the wrist not nearer the camera than the elbow, as a joint
// limit would say) picks the side, and the pixels still fit.
TEST(SolveDampedLeastSquaresIk, APriorOnThePoseSetsWhatThePixelsLeaveOpen) {
  const ForearmScene scene;
  const double dz = scene.WristBehindElbow(scene.start);
  ASSERT_LT(dz, -0.05);
  PoseResiduals prior;
  prior.count = 1;
  prior.evaluate = [&](const BodyPose& pose, double* r) {
    r[0] = 500 * std::min(0.0, scene.WristBehindElbow(pose));
  };
  DlsIkOptions options;
  options.max_iterations = 200;
  const BodyPose solved = SolveDampedLeastSquaresIk(scene.model,
                                                    scene.camera,
                                                    scene.start,
                                                    scene.mask,
                                                    scene.targets,
                                                    options,
                                                    nullptr,
                                                    {},
                                                    &prior);
  EXPECT_GT(scene.WristBehindElbow(solved), -0.01);
  EXPECT_LT((scene.Wrist(solved) - scene.targets[0].pixel).norm(), 1.0);
  // Without it the start's side stays.
  const BodyPose unheld = SolveDampedLeastSquaresIk(
      scene.model, scene.camera, scene.start, scene.mask, scene.targets, options, nullptr);
  EXPECT_LT(scene.WristBehindElbow(unheld), -0.05);
}

TEST(SolveDampedLeastSquaresIk, WithoutTargetsReturnsThePose) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose pose;
  const BodyPose solved = SolveDampedLeastSquaresIk(
      model, PinholeCamera::Default(640, 480), pose, DofMask::Full3d(), {});
  EXPECT_TRUE(solved.root_position.isApprox(pose.root_position));
}

TEST(DlsIkOptions, CheckNamesTheFieldOutOfRange) {
  DlsIkOptions options;
  EXPECT_NO_THROW(options.Check());
  options.damping = 0;
  EXPECT_THAT([&] { options.Check(); },
              testing::ThrowsMessage<std::logic_error>(testing::HasSubstr("damping = 0")));
}

}  // namespace
}  // namespace vmocap
