// Test fixtures of the world module: the built-in walk (its feet do not slide) with feet that stand
// flat as ground.h's FootPoints take them, seen by a camera with a chosen tilt and height, and a
// standing pose on the floor.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/synth/builtin_motions.h"
#include "vmocap/world/ground.h"

namespace vmocap::testing {

// A scene-frame clip seen by a camera.
struct SeenClip {
  MotionClip clip;                      // scene frame, floor y = 0
  Eigen::Isometry3d camera_from_scene;  // the camera
  std::vector<BodyPose> camera_poses;   // clip.poses in the camera frame
};

// Turns each foot of `pose` (of `model`) back down by the synthetic figure's flat-foot pitch (synth
// stands its feet on the bottoms of the foot shapes, toes up; a tracked person's flat foot is the
// model's rest foot, sole points level) and lowers the pose so that its lowest FootPoints point is
// on the floor.
inline void FlattenFeet(const BodyModel& model, BodyPose* pose) {
  const BodyDimensions& d = model.dimensions();
  const int foot = Index(Part::kLFoot);
  const double flat =
      std::atan2(d.foot_drop + d.radius_end[foot].y() - d.radius_start[foot].y(), d.foot_length);
  const Eigen::Quaterniond down(Eigen::AngleAxisd(flat, Eigen::Vector3d::UnitX()));
  for (Part p : {Part::kLFoot, Part::kRFoot})
    pose->rotation[Index(p)] = pose->rotation[Index(p)] * down;
  BodyKinematics k;
  ForwardKinematics(model, *pose, &k);
  double lowest = -1e9;
  for (const Eigen::Vector3d& q : FootPoints(model, k)) lowest = std::max(lowest, q.y());
  pose->root_position.y() -= lowest;
}

// Returns the built-in walk with its feet flattened (FlattenFeet) frame by frame.
inline MotionClip FlatFootWalk() {
  MotionClip clip = BuiltinMotion("walk");
  const BodyModel model(clip.dimensions);
  for (BodyPose& pose : clip.poses) FlattenFeet(model, &pose);
  return clip;
}

// Returns camera_from_scene of a camera with `tilt` whose centre is at scene point `centre`,
// looking along the scene's +z turned down by the pitch.
inline Eigen::Isometry3d CameraAt(const CameraTilt& tilt, const Eigen::Vector3d& centre) {
  Eigen::Isometry3d camera_from_scene = Eigen::Isometry3d::Identity();
  camera_from_scene.linear() = (Eigen::AngleAxisd(-tilt.roll_rad, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(tilt.pitch_rad, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  camera_from_scene.translation() = -(camera_from_scene.linear() * centre);
  return camera_from_scene;
}

// FlatFootWalk turned by `heading_rad` about the vertical (0: along the scene's -z, towards the
// camera) seen from `height_m` above the floor, 6 m ahead of the walk's middle.
inline SeenClip WalkSeenFrom(const CameraTilt& tilt, double height_m, double heading_rad = 0) {
  SeenClip seen;
  seen.clip = FlatFootWalk();
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(heading_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (BodyPose& pose : seen.clip.poses) pose = TransformPose(turn, pose);
  seen.camera_from_scene = CameraAt(tilt, Eigen::Vector3d(0.3, -height_m, -6));
  for (const BodyPose& pose : seen.clip.poses)
    seen.camera_poses.push_back(TransformPose(seen.camera_from_scene, pose));
  return seen;
}

// Returns a standing pose of `model` (every rotation identity, facing -z) with its soles on the
// floor y = 0 and its pelvis above x = z = 0.
inline BodyPose StandingPose(const BodyModel& model) {
  BodyPose pose;
  pose.root_position.setZero();
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  double lowest = -1e9;
  for (const Eigen::Vector3d& p : FootPoints(model, k)) lowest = std::max(lowest, p.y());
  pose.root_position.y() = -lowest;
  return pose;
}

}  // namespace vmocap::testing
