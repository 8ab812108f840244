// Tests of the template-ik trajectory: gap filling, head and limb following, twin following.
#include "vmocap/trajectory/template_ik.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "vmocap/ik/two_link_ik.h"
#include "vmocap/trajectory/interpolation.h"
#include "vmocap/trajectory/testing/walk_scene.h"

namespace vmocap {
namespace {

using testing::WalkPose;

// A planar side-view squat: both legs bend alike (hips and knees flex) and the root drops,
// standing at the first and last frame. The trunk stays upright: with two equal keyframes the head
// track says nothing about how much of its motion is lean. Knees stay bent by at least 0.4 rad (see
// WalkPose).
BodyPose SquatPose(int frame, int num_frames) {
  const double depth =
      std::sin(std::numbers::pi * frame / (num_frames - 1));  // 0 standing, 1 lowest
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0.1, 0.1 + 0.25 * depth, 3.0);
  pose.rotation[0] = Eigen::Quaterniond(FacingRotation(Facing::kImageLeft));
  auto flex = [&](Part p, double angle) {
    pose.rotation[Index(p)] = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX());
  };
  for (Part thigh : {Part::kLThigh, Part::kRThigh}) flex(thigh, -0.2 - 0.8 * depth);
  for (Part shin : {Part::kLShin, Part::kRShin}) flex(shin, 0.4 + 1.2 * depth);
  flex(Part::kLUpperArm, -0.3 * depth);
  flex(Part::kRUpperArm, -0.3 * depth);
  flex(Part::kLForearm, -0.3);
  flex(Part::kRForearm, -0.3);
  return pose;
}

// WalkPose with the feet flexing at the ankles out of phase with the legs: between two keyframes
// the interpolated foot angle misses the truth.
BodyPose AnkleWalkPose(int frame, int num_frames) {
  BodyPose pose = WalkPose(frame, num_frames);
  const double phase = 2 * std::numbers::pi * 1.5 * frame / (num_frames - 1);
  pose.rotation[Index(Part::kLFoot)] =
      Eigen::AngleAxisd(0.35 * std::sin(phase + 0.8), Eigen::Vector3d::UnitX());
  pose.rotation[Index(Part::kRFoot)] =
      Eigen::AngleAxisd(-0.35 * std::sin(phase + 0.8), Eigen::Vector3d::UnitX());
  return pose;
}

struct Scene : testing::WalkScene {
  std::optional<TrackedTarget> head;
  std::vector<TrackedTarget> limbs;

  explicit Scene(BodyPose (*pose_at)(int frame, int num_frames) = WalkPose) : WalkScene(pose_at) {
    head = Track(Landmark::kHeadTop, Landmark::kNeck, 0.4);
    limbs = {Track(Landmark::kLWrist, Landmark::kLHandTip, 0.5),
             Track(Landmark::kRWrist, Landmark::kRHandTip, 0.5),
             Track(Landmark::kLAnkle, Landmark::kLToe, 0.3),
             Track(Landmark::kRAnkle, Landmark::kRToe, 0.3)};
  }
  // The exact track of a point between two landmarks.
  TrackedTarget Track(Landmark from, Landmark to, double fraction) const {
    TrackedTarget t{from, to, fraction, 0, {}, {}};
    for (const BodyPose& pose : truth) {
      BodyKinematics k;
      ForwardKinematics(model, pose, &k);
      const Landmarks3d l = LandmarkPositions(model, k);
      t.pixel.push_back(camera.Project((1 - fraction) * l[Index(from)] + fraction * l[Index(to)]));
    }
    return t;
  }
  // Adds the exact image angle of each limb track's segment (from -> to) in every frame.
  void MeasureAngles() {
    for (TrackedTarget& t : limbs) {
      t.angle_rad.clear();
      for (const BodyPose& pose : truth) {
        BodyKinematics k;
        ForwardKinematics(model, pose, &k);
        const Landmarks3d l = LandmarkPositions(model, k);
        const Eigen::Vector2d d = camera.Project(l[Index(t.to)]) - camera.Project(l[Index(t.from)]);
        t.angle_rad.push_back(std::atan2(d.y(), d.x()));
      }
    }
  }
  // Mean 2D error of `trajectory`'s landmarks `which` (all when empty) against the truth, pixels.
  double MeanError(const Trajectory& trajectory, std::vector<Landmark> which = {}) const {
    if (which.empty()) {
      for (int l = 0; l < kNumLandmarks; ++l) which.push_back(LandmarkAt(l));
    }
    double sum = 0;
    int n = 0;
    for (int f = 0; f < num_frames; ++f) {
      BodyKinematics kt, kr;
      ForwardKinematics(model, truth[f], &kt);
      ForwardKinematics(model, trajectory.at(f), &kr);
      const Landmarks3d lt = LandmarkPositions(model, kt), lr = LandmarkPositions(model, kr);
      for (Landmark l : which) {
        sum += (camera.Project(lt[Index(l)]) - camera.Project(lr[Index(l)])).norm();
        ++n;
      }
    }
    return sum / n;
  }
  // The template-ik trajectory from this scene's tracks.
  Trajectory TemplateIk(const std::vector<Part>& exclude = {},
                        const TemplateIkOptions& options = {}) const {
    return TemplateIkTrajectory(
        model, camera, keyframes, num_frames - 1, head, limbs, exclude, options);
  }
};

TEST(InterpolateKeyframes, SplitsTheRotationEvenlyAndHoldsAfterTheLastKeyframe) {
  FittedKeyframe a, b;
  a.frame = 10;
  b.frame = 14;
  b.pose.root_position = Eigen::Vector3d(1, 0, 3);
  b.pose.rotation[Index(Part::kLShin)] = Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitX());
  const Trajectory t = InterpolateKeyframes({a, b}, 16);
  ASSERT_EQ(t.first_frame, 10);
  ASSERT_EQ(t.last_frame(), 16);
  EXPECT_NEAR(t.at(11).root_position.x(), 0.25, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(t.at(13).rotation[Index(Part::kLShin)]).angle(), 0.6, 1e-12);
  EXPECT_TRUE(t.at(16).root_position.isApprox(b.pose.root_position));
  const Trajectory held = InterpolateKeyframes({a}, 12);
  EXPECT_EQ(held.poses.size(), 3u);
}

TEST(FillTrackGaps, InterpolatesInsideAndHoldsAtTheEnds) {
  using P = std::optional<Eigen::Vector2d>;
  const std::vector<P> in = {std::nullopt,
                             Eigen::Vector2d(0, 0),
                             std::nullopt,
                             std::nullopt,
                             Eigen::Vector2d(3, 6),
                             std::nullopt};
  const std::vector<P> out = FillTrackGaps(in);
  EXPECT_TRUE(out[0]->isApprox(Eigen::Vector2d(0, 0)));
  EXPECT_TRUE(out[2]->isApprox(Eigen::Vector2d(1, 2)));
  EXPECT_TRUE(out[3]->isApprox(Eigen::Vector2d(2, 4)));
  EXPECT_TRUE(out[5]->isApprox(Eigen::Vector2d(3, 6)));
  EXPECT_FALSE(FillTrackGaps({std::nullopt})[0].has_value());
}

TEST(FillAngleGaps, TurnsTheShorterWayAcrossPi) {
  using A = std::optional<double>;
  const std::vector<A> out = FillAngleGaps({A(3.0), A(), A(-3.0), A()});
  // 3.0 -> -3.0 is 0.283 rad through pi, not 6 rad through 0.
  EXPECT_NEAR(std::remainder(*out[1] - std::numbers::pi, 2 * std::numbers::pi), 0.0, 1e-12);
  EXPECT_NEAR(*out[3], -3.0, 1e-12);
  EXPECT_FALSE(FillAngleGaps({A()})[0].has_value());
}

TEST(LimbBendSign, FollowsAnatomyInASideView) {
  const Scene scene;
  for (Part distal : {Part::kLFoot, Part::kRFoot, Part::kLHand, Part::kRHand}) {
    const double sign = LimbBendSign(scene.model, scene.keyframes, distal);
    // Every truth frame bends the same way as the chosen branch.
    for (const BodyPose& pose : scene.truth) {
      EXPECT_GT(sign * LimbBend(scene.model, pose, LimbEndingIn(distal, Eigen::Vector3d::Zero())),
                0)
          << PartName(distal);
    }
  }
}

TEST(TemplateIkTrajectory, ExactTracksRecoverThePlanarWalk) {
  const Scene scene;
  const Trajectory linear = InterpolateKeyframes(scene.keyframes, scene.num_frames - 1);
  const Trajectory tracked = scene.TemplateIk();
  const double linear_error = scene.MeanError(linear), tracked_error = scene.MeanError(tracked);
  EXPECT_GT(linear_error, 5.0);
  EXPECT_LT(tracked_error, 1e-6) << "linear " << linear_error;
  for (const BodyPose& p : tracked.poses) EXPECT_TRUE(p.root_position.allFinite());
}

const std::vector<Landmark> kFeet = {
    Landmark::kLAnkle, Landmark::kLToe, Landmark::kRAnkle, Landmark::kRToe};

TEST(TemplateIkTrajectory, MeasuredAnglesPutTheFlexingFeetRight) {
  Scene scene(AnkleWalkPose);
  // Positions alone: each foot point is on its track, but the foot keeps its interpolated angle to
  // the shin, so ankle and toe are off.
  const double without = scene.MeanError(scene.TemplateIk(), kFeet);
  EXPECT_GT(without, 1.0);
  scene.MeasureAngles();
  EXPECT_LT(scene.MeanError(scene.TemplateIk()), 1e-6) << "without angles " << without << " px";
}

TEST(TemplateIkTrajectory, AcrossAnAngleGapTheFootKeepsTurningWithTheShin) {
  Scene scene(AnkleWalkPose);
  scene.MeasureAngles();
  TrackedTarget& foot = scene.limbs[2];  // left foot
  for (int f = 10; f <= 20; ++f) foot.angle_rad[f].reset();
  const Trajectory tracked = scene.TemplateIk();
  const LimbChain chain = LimbEndingIn(Part::kLFoot, Eigen::Vector3d::Zero());
  // The foot's image angle relative to the shin's, in frame f of `trajectory`.
  const auto relative_angle = [&](const Trajectory& trajectory, int f) {
    BodyKinematics k;
    ForwardKinematics(scene.model, trajectory.at(f), &k);
    const Landmarks3d l = LandmarkPositions(scene.model, k);
    const auto angle = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      const Eigen::Vector2d d = scene.camera.Project(b) - scene.camera.Project(a);
      return std::atan2(d.y(), d.x());
    };
    return std::remainder(
        angle(l[Index(Landmark::kLAnkle)], l[Index(Landmark::kLToe)]) -
            angle(k.joint_position[Index(chain.middle)], k.joint_position[Index(chain.distal)]),
        2 * std::numbers::pi);
  };
  const double before = relative_angle(tracked, 9), after = relative_angle(tracked, 21);
  for (int f = 10; f <= 20; ++f) {
    const double t = (f - 9) / 12.0;
    EXPECT_NEAR(relative_angle(tracked, f),
                before + t * std::remainder(after - before, 2 * std::numbers::pi),
                1e-6)
        << "frame " << f;
  }
  // Outside the gap the measured angles hold exactly.
  EXPECT_LT(scene.MeanError(tracked, kFeet),
            scene.MeanError(Scene(AnkleWalkPose).TemplateIk(), kFeet));
}

TEST(TemplateIkTrajectory, LostTrackInTheMiddleIsInterpolated) {
  Scene scene;
  TrackedTarget& hand = scene.limbs[0];
  const std::vector<std::optional<Eigen::Vector2d>> exact = hand.pixel;
  for (int f = 12; f <= 18; ++f) hand.pixel[f].reset();
  const Trajectory tracked = scene.TemplateIk();
  const LimbChain chain = LimbEndingIn(Part::kLHand, 0.5 * scene.model.end_in_part(Part::kLHand));
  for (int f = 11; f <= 19; ++f) {
    BodyKinematics k;
    ForwardKinematics(scene.model, tracked.at(f), &k);
    const Eigen::Vector2d hand_px =
        scene.camera.Project(k.ToCamera(Part::kLHand, chain.point_in_distal));
    const double t = (f - 11) / 8.0;
    const Eigen::Vector2d expected = (1 - t) * *exact[11] + t * *exact[19];
    EXPECT_LT((hand_px - expected).norm(), 1e-6) << "frame " << f;
  }
}

TEST(TemplateIkTrajectory, AcrossALongGapTheLimbsJointAnglesAreInterpolated) {
  Scene scene;
  TrackedTarget& hand = scene.limbs[0];
  const std::vector<std::optional<Eigen::Vector2d>> exact = hand.pixel;
  for (int f = 5; f <= 25; ++f) hand.pixel[f].reset();  // 21 frames lost
  const Trajectory tracked = scene.TemplateIk();
  const LimbChain chain = LimbEndingIn(Part::kLHand, 0.5 * scene.model.end_in_part(Part::kLHand));
  for (int f = 5; f <= 25; ++f) {
    const double w = (f - 4) / 22.0;
    for (Part part : {chain.upper, chain.middle, chain.distal}) {
      const Eigen::Quaterniond expected =
          tracked.at(4).rotation[Index(part)].slerp(w, tracked.at(26).rotation[Index(part)]);
      EXPECT_LT(tracked.at(f).rotation[Index(part)].angularDistance(expected), 1e-9)
          << "frame " << f << ", " << PartName(part);
    }
  }
  // Off, the limb reaches for the straight line between the gap's ends instead.
  TemplateIkOptions off;
  off.joint_interpolation_min_gap_frames = 0;
  const Trajectory reaching = scene.TemplateIk({}, off);
  BodyKinematics k;
  ForwardKinematics(scene.model, reaching.at(15), &k);
  const Eigen::Vector2d hand_px =
      scene.camera.Project(k.ToCamera(Part::kLHand, chain.point_in_distal));
  EXPECT_LT((hand_px - 0.5 * (*exact[4] + *exact[26])).norm(), 1e-6);
  // The walk's arm swings through the gap, so its angles follow it better than that line.
  EXPECT_LT(scene.MeanError(tracked, {Landmark::kLElbow, Landmark::kLWrist}),
            scene.MeanError(reaching, {Landmark::kLElbow, Landmark::kLWrist}));
}

TEST(TemplateIkTrajectory, ExcludedLimbKeepsTheInterpolatedPose) {
  const Scene scene;
  const std::vector<Part> exclude = {Part::kRUpperArm, Part::kRForearm, Part::kRHand};
  const Trajectory linear = InterpolateKeyframes(scene.keyframes, scene.num_frames - 1);
  const Trajectory tracked = scene.TemplateIk(exclude);
  for (int f = 0; f < scene.num_frames; ++f) {
    EXPECT_TRUE(tracked.at(f).rotation[Index(Part::kRForearm)].isApprox(
        linear.at(f).rotation[Index(Part::kRForearm)]));
  }
}

TEST(TemplateIkTrajectory, OneKeyframeTracksForward) {
  Scene scene;
  scene.keyframes.pop_back();
  const Trajectory tracked = scene.TemplateIk();
  ASSERT_EQ(tracked.poses.size(), static_cast<size_t>(scene.num_frames));
  EXPECT_LT(scene.MeanError(tracked), 1e-6);
}

TEST(TemplateIkTrajectory, ThreeDModeReachesTheTracksToo) {
  const Scene scene;
  TemplateIkOptions options;
  options.mode = MotionMode::k3d;
  const Trajectory tracked = scene.TemplateIk({}, options);
  const Trajectory linear = InterpolateKeyframes(scene.keyframes, scene.num_frames - 1);
  EXPECT_LT(scene.MeanError(tracked), 0.5 * scene.MeanError(linear));
}

const std::vector<Landmark> kRightLeg = {Landmark::kRKnee, Landmark::kRAnkle, Landmark::kRToe};

TEST(TemplateIkTrajectory, AnUntrackedLegFollowsItsTwinsSquat) {
  Scene scene(SquatPose);
  scene.limbs.pop_back();  // no track of the right foot
  const Trajectory tracked = scene.TemplateIk();
  const Trajectory linear = InterpolateKeyframes(scene.keyframes, scene.num_frames - 1);
  // Both keyframes stand, so the interpolated right leg stays up through the squat (~16 px off).
  EXPECT_GT(scene.MeanError(linear, kRightLeg), 10.0);
  EXPECT_LT(scene.MeanError(tracked, kRightLeg), 1e-6);
  EXPECT_LT(scene.MeanError(tracked), 1e-6);
  const std::vector<std::vector<Part>> followers = TwinFollowers(
      scene.model, scene.camera, scene.keyframes, scene.num_frames - 1, scene.limbs, {});
  ASSERT_EQ(followers.size(), 2u);
  EXPECT_EQ(followers[0], std::vector<Part>{Part::kRThigh});
  EXPECT_TRUE(followers[1].empty());  // nothing after the last keyframe
  TemplateIkOptions three_d;
  three_d.mode = MotionMode::k3d;  // planar mode only
  EXPECT_TRUE(TwinFollowers(scene.model,
                            scene.camera,
                            scene.keyframes,
                            scene.num_frames - 1,
                            scene.limbs,
                            {},
                            three_d)
                  .front()
                  .empty());

  // A track lost in every frame between the keyframes is no track there either.
  Scene lost(SquatPose);
  for (int f = 1; f + 1 < lost.num_frames; ++f) lost.limbs.back().pixel[f].reset();
  EXPECT_LT(lost.MeanError(lost.TemplateIk(), kRightLeg), 1e-6);
}

TEST(TemplateIkTrajectory, AnUntrackedLegInAntiPhaseDoesNotFollowItsTwin) {
  // The walk's keyframes show the legs apart: the right leg keeps its interpolated angles.
  Scene scene;
  scene.limbs.pop_back();
  EXPECT_TRUE(TwinFollowers(
                  scene.model, scene.camera, scene.keyframes, scene.num_frames - 1, scene.limbs, {})
                  .front()
                  .empty());
  // Only the keyframes' disagreement keeps it from following: with no limit it would.
  TemplateIkOptions unlimited;
  unlimited.twin_follow_max_miss_m = 10;
  EXPECT_EQ(TwinFollowers(scene.model,
                          scene.camera,
                          scene.keyframes,
                          scene.num_frames - 1,
                          scene.limbs,
                          {},
                          unlimited)
                .front(),
            std::vector<Part>{Part::kRThigh});
  const Trajectory tracked = scene.TemplateIk();
  const Trajectory linear = InterpolateKeyframes(scene.keyframes, scene.num_frames - 1);
  for (int f = 0; f < scene.num_frames; ++f) {
    for (Part part : {Part::kRShin, Part::kRFoot}) {
      EXPECT_TRUE(tracked.at(f).rotation[Index(part)].isApprox(linear.at(f).rotation[Index(part)]))
          << "frame " << f << " " << PartName(part);
    }
  }
}

TEST(TemplateIkTrajectory, ATwinWithAnExcludedPartIsNotFollowed) {
  Scene scene(SquatPose);
  scene.limbs.pop_back();
  const std::vector<Part> exclude = {Part::kRFoot};
  EXPECT_TRUE(
      TwinFollowers(
          scene.model, scene.camera, scene.keyframes, scene.num_frames - 1, scene.limbs, exclude)
          .front()
          .empty());
  const Trajectory tracked = scene.TemplateIk(exclude);
  const Trajectory linear = InterpolateKeyframes(scene.keyframes, scene.num_frames - 1);
  for (int f = 0; f < scene.num_frames; ++f) {
    EXPECT_TRUE(tracked.at(f).rotation[Index(Part::kRShin)].isApprox(
        linear.at(f).rotation[Index(Part::kRShin)]));
  }
}

TEST(TemplateIkOptions, CheckNamesTheFieldOutOfRange) {
  TemplateIkOptions options;
  EXPECT_NO_THROW(options.Check());
  options.joint_interpolation_min_gap_frames = -1;
  EXPECT_THAT([&] { options.Check(); },
              ::testing::ThrowsMessage<std::logic_error>(
                  ::testing::HasSubstr("joint_interpolation_min_gap_frames = -1")));
  options = {};
  options.twin_follow_max_miss_m = -0.1;
  EXPECT_THROW(options.Check(), std::logic_error);
}

TEST(FollowTwinsAfterRefinement, TheFollowerTakesUpItsTwinsRefinement) {
  Scene scene(SquatPose);
  scene.limbs.pop_back();
  const Trajectory initial = scene.TemplateIk();
  // A "refinement" that turns the left shin by 0.1 rad about the body's x in one frame and moves
  // the right leg arbitrarily (its own refined pose is not used).
  Trajectory refined = initial;
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()));
  BodyPose& pose = refined.at(10);
  pose.rotation[Index(Part::kLShin)] = pose.rotation[Index(Part::kLShin)] * turn;
  pose.rotation[Index(Part::kRThigh)] = Eigen::Quaterniond::Identity();
  const std::vector<std::vector<Part>> followers = TwinFollowers(
      scene.model, scene.camera, scene.keyframes, scene.num_frames - 1, scene.limbs, {});
  FollowTwinsAfterRefinement(scene.keyframes, followers, initial, &refined);
  EXPECT_TRUE(refined.at(10).rotation[Index(Part::kRThigh)].isApprox(
      initial.at(10).rotation[Index(Part::kRThigh)]));
  EXPECT_TRUE(refined.at(10).rotation[Index(Part::kRShin)].isApprox(
      initial.at(10).rotation[Index(Part::kRShin)] *
      turn));  // a rotation about x mirrors to itself
  for (int f : {9, 11}) {
    EXPECT_TRUE(refined.at(f).rotation[Index(Part::kRShin)].isApprox(
        initial.at(f).rotation[Index(Part::kRShin)]));
  }
}

}  // namespace
}  // namespace vmocap
