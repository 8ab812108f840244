// Sequences of poses: a motion clip of one person (from BVH or authored in the repo) and a
// trajectory of poses over a range of video frames.
#pragma once

#include <vector>

#include "vmocap/body/body_model.h"

namespace vmocap {

// A person's motion in a "scene" frame: y down (gravity), the floor at y = 0, x and z horizontal,
// right-handed like the camera frame; metres. Synthesis places a camera in this frame.
struct MotionClip {
  BodyDimensions dimensions;    // the person, metres
  double fps = 30.0;            // frames per second
  std::vector<BodyPose> poses;  // one per frame, in the scene frame
};

// Poses in the camera frame over consecutive video frames: poses[i] is the pose at frame
// first_frame + i.
struct Trajectory {
  int first_frame = 0;
  std::vector<BodyPose> poses;

  int last_frame() const { return first_frame + static_cast<int>(poses.size()) - 1; }
  const BodyPose& at(int frame) const { return poses.at(frame - first_frame); }
  BodyPose& at(int frame) { return poses.at(frame - first_frame); }
};

}  // namespace vmocap
