// Test fixtures of the trajectory module: a planar side-view walk, keyframes fitted exactly, and
// WalkScene, the clip the trajectory tests' scenes start from.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap::testing {

// A planar side-view walk: the body faces image left and swings its legs and arms about the body's
// x axis (flexion), knees and elbows bending anatomically, moving right to left with a small bob.
// Knees stay bent by at least ~0.15 rad: with the tracked foot point ahead of the shin's line, a
// nearly straight knee has two anatomical IK solutions (SolveLimbInImagePlane picks the one nearer
// the interpolated bend).
inline BodyPose WalkPose(int frame, int num_frames) {
  const double phase = 2 * std::numbers::pi * 1.5 * frame / (num_frames - 1);
  BodyPose pose;
  pose.root_position =
      Eigen::Vector3d(0.6 - 1.2 * frame / (num_frames - 1), 0.1 + 0.02 * std::cos(2 * phase), 4.0);
  pose.rotation[0] = Eigen::Quaterniond(FacingRotation(Facing::kImageLeft));
  auto flex = [&](Part p, double angle) {
    pose.rotation[Index(p)] = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX());
  };
  flex(Part::kChest, -0.05);
  flex(Part::kLThigh, -0.45 * std::sin(phase));
  flex(Part::kRThigh, 0.45 * std::sin(phase));
  flex(Part::kLShin, 0.45 + 0.3 * std::sin(phase + 1));
  flex(Part::kRShin, 0.45 - 0.3 * std::sin(phase + 1));
  flex(Part::kLUpperArm, 0.4 * std::sin(phase));
  flex(Part::kRUpperArm, -0.4 * std::sin(phase));
  flex(Part::kLForearm, -0.8 - 0.2 * std::sin(phase));
  flex(Part::kRForearm, -0.8 + 0.2 * std::sin(phase));
  return pose;
}

// Returns the keyframe of `pose` at `frame` fitted exactly: every landmark measured where the model
// projects it.
inline FittedKeyframe ExactKeyframe(const BodyModel& model,
                                    const PinholeCamera& camera,
                                    int frame,
                                    const BodyPose& pose) {
  FittedKeyframe kf;
  kf.frame = frame;
  kf.pose = pose;
  BodyKinematics k;
  ForwardKinematics(model, kf.pose, &k);
  const Landmarks3d l = LandmarkPositions(model, k);
  for (int i = 0; i < kNumLandmarks; ++i) {
    kf.pixel[i] = camera.Project(l[i]);
    kf.measured[i] = true;
  }
  return kf;
}

// A clip of `num_frames` poses (WalkPose by default) of a 1.7 m body seen by a 320x240 camera, with
// exact keyframes at its first and last frame: what the trajectory tests' scenes share.
struct WalkScene {
  BodyModel model{BodyDimensions::ForHeight(1.7)};
  PinholeCamera camera = PinholeCamera::Default(320, 240);
  int num_frames = 31;
  std::vector<BodyPose> truth;
  std::vector<FittedKeyframe> keyframes;

  explicit WalkScene(BodyPose (*pose_at)(int frame, int num_frames) = WalkPose) {
    for (int f = 0; f < num_frames; ++f) truth.push_back(pose_at(f, num_frames));
    KeyTheEnds();
  }
  // The keyframes made again from `truth` (after a test changed it): its first and last frame.
  void KeyTheEnds() {
    keyframes.clear();
    for (int f : {0, num_frames - 1})
      keyframes.push_back(ExactKeyframe(model, camera, f, truth[f]));
  }
};

}  // namespace vmocap::testing
