// MakeWorldMotion end to end on a walk seen by a tilted camera: a level floor, feet on it,
// keyframes kept, result.json's world fields and trimming.
#include "vmocap/world/world_motion.h"

#include <gtest/gtest.h>

#include <numbers>

#include "vmocap/world/testing/world_clips.h"

namespace vmocap {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

struct Tracked {
  testing::SeenClip seen;
  BodyModel model;
  Trajectory trajectory;
};

// The walk seen from 1.3 m with a 10 degree pitch, lifted 5 cm (feet that seem to float).
Tracked FloatingWalk() {
  Tracked t{
      testing::WalkSeenFrom({10 * kDeg, 0}, 1.3), BodyModel(BodyDimensions::ForHeight(1.7)), {}};
  t.model = BodyModel(t.seen.clip.dimensions);
  t.trajectory.first_frame = 20;
  const Eigen::Vector3d up = UpFromTilt({10 * kDeg, 0});
  for (BodyPose pose : t.seen.camera_poses) {
    pose.root_position += 0.05 * up;
    t.trajectory.poses.push_back(pose);
  }
  return t;
}

// The result.json frames of `trajectory` (joints3d only: what AddWorldFields reads the frames of).
MotionFile FramesOf(const Trajectory& trajectory) {
  MotionFile file;
  for (size_t i = 0; i < trajectory.poses.size(); ++i) {
    MotionFrame frame;
    frame.frame = trajectory.first_frame + static_cast<int>(i);
    file.frames.push_back(frame);
  }
  return file;
}

TEST(WorldMotionTest, PutsTheFeetOnALevelFloor) {
  const Tracked t = FloatingWalk();
  WorldOptions options;
  options.foot_lock = true;
  const WorldMotion world = MakeWorldMotion(t.model, t.trajectory, {20, 169}, 30, options);
  EXPECT_NEAR(world.ground.tilt.pitch_rad, 10 * kDeg, 0.3 * kDeg);
  EXPECT_NEAR(world.ground.camera_height_m, 1.25, 0.01);
  MotionFile file = FramesOf(t.trajectory);
  AddWorldFields(t.model, world, &file);
  ASSERT_EQ(file.world_up, "z");
  ASSERT_TRUE(file.floor);
  EXPECT_NEAR(file.floor->pitch_deg, 10, 0.3);
  EXPECT_NEAR(file.floor->camera_height_m, 1.25, 0.01);
  EXPECT_GT(file.floor->pitch_sd_deg, 0);
  EXPECT_LT(file.floor->pitch_sd_deg, 1);  // the walk changes depth: the pitch is sure
  EXPECT_FALSE(file.floor->from_keys);
  int contact_frames = 0;
  for (size_t i = 0; i < file.frames.size(); ++i) {
    const MotionFrame& f = file.frames[i];
    ASSERT_TRUE(f.joints3d_world && f.contacts);
    if (!((*f.contacts)[0] || (*f.contacts)[1] || (*f.contacts)[2] || (*f.contacts)[3])) continue;
    ++contact_frames;
    // The lowest landmark of the feet (the toe, or the ankle a foot drop above the sole).
    const double drop = t.model.dimensions().foot_drop;
    double lowest = 1e9;
    for (Landmark l : {Landmark::kLToe, Landmark::kRToe})
      lowest = std::min(lowest, (*f.joints3d_world)[Index(l)].z());
    for (Landmark l : {Landmark::kLAnkle, Landmark::kRAnkle})
      lowest = std::min(lowest, (*f.joints3d_world)[Index(l)].z() - drop);
    EXPECT_NEAR(lowest, 0, 0.02) << "frame " << f.frame;
  }
  EXPECT_GT(contact_frames, 140);
  // The first pose's pelvis is above the origin.
  const Eigen::Vector3d pelvis = (*file.frames[0].joints3d_world)[Index(Landmark::kPelvis)];
  EXPECT_NEAR(pelvis.x(), 0, 0.05);
  EXPECT_NEAR(pelvis.y(), 0, 0.05);
}

TEST(WorldMotionTest, KeyframesMoveOnlyWithTheSceneAndTheirGrounding) {
  const Tracked t = FloatingWalk();
  WorldOptions options;
  options.foot_lock = true;
  const std::vector<int> keys = {20, 95, 169};
  const WorldMotion world = MakeWorldMotion(t.model, t.trajectory, keys, 30, options);
  for (int frame : keys) {
    const int i = frame - 20;
    BodyPose expected = TransformPose(world.scene_from_camera, t.trajectory.poses[i]);
    expected.root_position.y() += world.shifts[i];
    EXPECT_NEAR((world.poses[i].root_position - expected.root_position).norm(), 0, 1e-12);
    for (int p = 0; p < kNumParts; ++p) {
      EXPECT_NEAR(world.poses[i].rotation[p].angularDistance(expected.rotation[p]), 0, 1e-12);
    }
  }
}

TEST(WorldMotionTest, CameraFromWorldMapsTheWorldBackIntoTheCamera) {
  const Tracked t = FloatingWalk();
  const WorldMotion world = MakeWorldMotion(t.model, t.trajectory, {20, 169}, 30);
  const CameraFromWorld camera = CameraFromWorldOf(world);
  EXPECT_NEAR((camera.rotation * camera.rotation.transpose() - Eigen::Matrix3d::Identity()).norm(),
              0,
              1e-12);
  // Up (world z) in the camera is the estimated ground's up.
  EXPECT_NEAR(
      (camera.rotation * Eigen::Vector3d::UnitZ() - world.ground.up_camera).norm(), 0, 1e-12);
  // Without grounding (no shift) a world point maps back to its camera point.
  MotionFile file = FramesOf(t.trajectory);
  AddWorldFields(t.model, world, &file);
  BodyKinematics k;
  for (size_t i = 0; i < file.frames.size(); i += 30) {
    ForwardKinematics(t.model, t.trajectory.poses[i], &k);
    const Landmarks3d cam = LandmarkPositions(t.model, k);
    const Eigen::Vector3d shift = world.shifts[i] * world.ground.up_camera;  // grounding moved down
    const Eigen::Vector3d p = (*file.frames[i].joints3d_world)[Index(Landmark::kHeadTop)];
    EXPECT_NEAR(
        (camera.rotation * p + camera.translation + shift - cam[Index(Landmark::kHeadTop)]).norm(),
        0,
        1e-9);
  }
}

TEST(WorldMotionTest, TrimmingKeepsTheFramesAndMovesTheOrigin) {
  const Tracked t = FloatingWalk();
  const WorldMotion world = MakeWorldMotion(t.model, t.trajectory, {20, 169}, 30);
  const WorldMotion trimmed = TrimWorldMotion(world, 60, 99);
  EXPECT_EQ(trimmed.first_frame, 60);
  ASSERT_EQ(trimmed.poses.size(), 40u);
  EXPECT_EQ(trimmed.contacts[0], world.contacts[40]);
  EXPECT_NEAR(trimmed.poses[0].root_position.x(), 0, 1e-12);
  EXPECT_NEAR(trimmed.poses[0].root_position.z(), 0, 1e-12);
  EXPECT_EQ(trimmed.poses[0].root_position.y(), world.poses[40].root_position.y());
  MotionFile file = FramesOf(t.trajectory);
  file.frames.erase(file.frames.begin(), file.frames.begin() + 40);
  file.frames.resize(40);
  AddWorldFields(t.model, trimmed, &file);
  EXPECT_TRUE(file.frames.back().joints3d_world.has_value());
}

}  // namespace
}  // namespace vmocap
