// EstimateGround: a camera's pitch, roll and height recovered from a walk's resting feet; the tilt
// conventions and the scene frame.
#include "vmocap/world/ground.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "vmocap/world/testing/world_clips.h"

namespace vmocap {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

TEST(GroundTest, TiltAndUpRoundTrip) {
  for (double pitch : {-30.0, 0.0, 8.7, 45.0}) {
    for (double roll : {-10.0, 0.0, 3.0, 170.0}) {
      const CameraTilt tilt{pitch * kDeg, roll * kDeg};
      const Eigen::Vector3d up = UpFromTilt(tilt);
      EXPECT_NEAR(up.norm(), 1, 1e-12);
      const CameraTilt back = TiltFromUp(3 * up);
      EXPECT_NEAR(back.pitch_rad, tilt.pitch_rad, 1e-12);
      EXPECT_NEAR(back.roll_rad, tilt.roll_rad, 1e-12);
    }
  }
  // Looking down, the world's up leans towards the camera (-z); rolled clockwise, towards -x.
  EXPECT_LT(UpFromTilt({10 * kDeg, 0}).z(), 0);
  EXPECT_LT(UpFromTilt({0, 10 * kDeg}).x(), 0);
}

TEST(GroundTest, RecoversTheTiltAndHeightOfACameraWatchingAWalk) {
  // A diagonal walk: its resting feet change depth (pitch) and cross the image (roll).
  const CameraTilt truth{15 * kDeg, 4 * kDeg};
  const testing::SeenClip seen = testing::WalkSeenFrom(truth, 1.4, 40 * kDeg);
  const BodyModel model(seen.clip.dimensions);
  GroundOptions exact;  // the feet are exact: those on the floor are on it to the millimetre
  exact.depth_scatter_m = 0.01;
  exact.scatter_m = 0.005;
  const Ground ground =
      EstimateGround(model, seen.camera_poses, seen.clip.fps, std::nullopt, exact);
  EXPECT_NEAR(ground.tilt.pitch_rad, truth.pitch_rad, 0.3 * kDeg);
  EXPECT_NEAR(ground.tilt.roll_rad, truth.roll_rad, 0.3 * kDeg);
  EXPECT_NEAR(ground.camera_height_m, 1.4, 0.025);
  EXPECT_FALSE(ground.tilt_given);
  EXPECT_GT(ground.supports, 100);
  // Sure of it: far surer than the priors (docs/experiments/world.md#W6).
  EXPECT_LT(ground.pitch_sd_rad, 1 * kDeg);
  EXPECT_LT(ground.roll_sd_rad, 1 * kDeg);
}

TEST(GroundTest, NoisyFeetStillGiveTheTiltWithinADegree) {
  const CameraTilt truth{25 * kDeg, -2 * kDeg};
  testing::SeenClip seen = testing::WalkSeenFrom(truth, 1.6, -40 * kDeg);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  for (BodyPose& pose : seen.camera_poses)
    pose.root_position += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  const BodyModel model(seen.clip.dimensions);
  GroundOptions options;  // the feet err as much across the rays as along them
  options.depth_scatter_m = 0.01;
  options.scatter_m = 0.01;
  const Ground ground =
      EstimateGround(model, seen.camera_poses, seen.clip.fps, std::nullopt, options);
  EXPECT_NEAR(ground.tilt.pitch_rad, truth.pitch_rad, 1 * kDeg);
  EXPECT_NEAR(ground.tilt.roll_rad, truth.roll_rad, 1 * kDeg);
  EXPECT_NEAR(ground.camera_height_m, 1.6, 0.05);  // 6 m away, the height follows the pitch's error
}

TEST(GroundTest, FeetWhoseDepthErrsAlongTheRaysStillGiveThePitch) {
  // One view fixes where a foot is in the image far better than how far: each frame's pose is off
  // along the ray through its root by 0.15 m (RMS). Weighed by their scatter along the floor's
  // normal the points give the floor; a plain plane fit through them tilts toward the rays.
  const CameraTilt truth{8 * kDeg, 0};
  testing::SeenClip seen = testing::WalkSeenFrom(truth, 1.3, 40 * kDeg);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.15);
  for (BodyPose& pose : seen.camera_poses)
    pose.root_position += noise(rng) * pose.root_position.normalized();
  const BodyModel model(seen.clip.dimensions);
  const Ground ground = EstimateGround(model, seen.camera_poses, seen.clip.fps, std::nullopt);
  EXPECT_NEAR(ground.tilt.pitch_rad, truth.pitch_rad, 1.5 * kDeg);
  EXPECT_NEAR(ground.tilt.roll_rad, truth.roll_rad, 1.5 * kDeg);
  EXPECT_NEAR(ground.camera_height_m, 1.3, 0.12);  // the figures: docs/experiments/world.md#W6
}

TEST(GroundTest, ALongClipSearchedOnSomeOfItsFramesKeepsBothFeet) {
  // 20 s of standing still at three places, metres apart across and in depth: thousands of resting
  // points, of which the search takes every second frame's, both feet of each.
  const CameraTilt truth{4 * kDeg, 3 * kDeg};
  const testing::SeenClip walk = testing::WalkSeenFrom(truth, 1.5);
  const BodyModel model(walk.clip.dimensions);
  BodyPose standing = testing::StandingPose(model);
  testing::FlattenFeet(model, &standing);  // heels and toes on the floor
  std::vector<BodyPose> poses;
  for (int i = 0; i < 1200; ++i) {
    Eigen::Isometry3d place = Eigen::Isometry3d::Identity();
    const Eigen::Vector3d places[] = {{-1.5, 0, -1.5}, {1.5, 0, -1.5}, {0, 0, 1.5}};
    place.translation() = places[i / 400];
    poses.push_back(TransformPose(walk.camera_from_scene * place, standing));
  }
  GroundOptions exact;
  exact.depth_scatter_m = 0.01;
  const Ground ground = EstimateGround(model, poses, 60, std::nullopt, exact);
  EXPECT_GT(ground.supports, 2000);  // more than the search takes
  EXPECT_NEAR(ground.tilt.pitch_rad, truth.pitch_rad, 0.2 * kDeg);
  EXPECT_NEAR(ground.tilt.roll_rad, truth.roll_rad, 0.2 * kDeg);
  EXPECT_NEAR(ground.camera_height_m, 1.5, 0.01);
}

TEST(GroundTest, WithoutDepthOrSidewaysTravelTheTiltFallsBackToLevel) {
  // A walk straight at the camera shows the pitch; the roll, unseen, stays near level (prior 0).
  const CameraTilt truth{15 * kDeg, 4 * kDeg};
  const testing::SeenClip seen = testing::WalkSeenFrom(truth, 1.4);
  const BodyModel model(seen.clip.dimensions);
  const Ground ground = EstimateGround(model, seen.camera_poses, seen.clip.fps, std::nullopt);
  EXPECT_NEAR(ground.tilt.pitch_rad, truth.pitch_rad, 0.3 * kDeg);
  EXPECT_LT(std::abs(ground.tilt.roll_rad), truth.roll_rad);
  // And says so: the roll as unsure as its prior, the pitch far surer.
  EXPECT_GT(ground.roll_sd_rad, 0.8 * GroundOptions{}.roll_prior_rad);
  EXPECT_LT(ground.pitch_sd_rad, 0.1 * GroundOptions{}.pitch_prior_rad);
}

TEST(GroundTest, AGivenTiltIsKeptAndOnlyTheHeightFitted) {
  const CameraTilt truth{12 * kDeg, 1 * kDeg};
  const testing::SeenClip seen = testing::WalkSeenFrom(truth, 1.25);
  const BodyModel model(seen.clip.dimensions);
  const Ground ground = EstimateGround(model, seen.camera_poses, seen.clip.fps, truth);
  EXPECT_EQ(ground.tilt.pitch_rad, truth.pitch_rad);
  EXPECT_EQ(ground.tilt.roll_rad, truth.roll_rad);
  EXPECT_TRUE(ground.tilt_given);
  EXPECT_EQ(ground.pitch_sd_rad, 0);
  EXPECT_EQ(ground.roll_sd_rad, 0);
  EXPECT_NEAR(ground.camera_height_m, 1.25, 0.005);
}

TEST(GroundTest, SceneFromCameraLevelsTheFloorBelowTheOrigin) {
  const CameraTilt truth{20 * kDeg, 5 * kDeg};
  const testing::SeenClip seen = testing::WalkSeenFrom(truth, 1.5);
  Ground ground;
  ground.up_camera = UpFromTilt(truth);
  ground.camera_height_m = 1.5;
  const Eigen::Vector3d origin = seen.camera_poses[0].root_position;
  const Eigen::Isometry3d scene_from_camera = SceneFromCamera(ground, origin);
  // The clip's own scene frame and this one differ by a turn about the vertical and a shift.
  const Eigen::Isometry3d scene_from_clip = scene_from_camera * seen.camera_from_scene;
  EXPECT_NEAR(
      (scene_from_clip.linear() * Eigen::Vector3d::UnitY() - Eigen::Vector3d::UnitY()).norm(),
      0,
      1e-12);
  EXPECT_NEAR((scene_from_clip * Eigen::Vector3d(2, 0, -3)).y(), 0, 1e-12);  // floor stays floor
  const Eigen::Vector3d o = scene_from_camera * origin;
  EXPECT_NEAR(o.x(), 0, 1e-12);
  EXPECT_NEAR(o.z(), 0, 1e-12);
  // World (z up) from scene (y down).
  EXPECT_EQ(WorldFromScene(Eigen::Vector3d(1, -2, 3)), Eigen::Vector3d(1, 3, 2));
  EXPECT_EQ(WorldFromSceneRotation() * Eigen::Vector3d(1, -2, 3), Eigen::Vector3d(1, 3, 2));
}

TEST(GroundTest, BadOptionsAreProgrammingErrors) {
  GroundOptions options;
  options.iterations = 0;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = {};
  options.scatter_m = 0;
  EXPECT_THROW(options.Check(), std::logic_error);
  options = {};
  options.depth_scatter_m = -1;
  EXPECT_THROW(options.Check(), std::logic_error);
}

}  // namespace
}  // namespace vmocap
