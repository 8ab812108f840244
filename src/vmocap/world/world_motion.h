// The tracked motion on a level floor: the ground under the person (ground.h), the motion in the
// scene frame with the resting feet on the floor (foot_lock.h), its foot contacts (contacts.h), and
// result.json's world fields from it.
//
// Frames: the trajectory is in the camera frame (core/camera.h); WorldMotion::poses are in the
// scene frame (ground.h: y down, the floor at y = 0, z the optical axis along the floor, origin on
// the floor below the first pose's pelvis); result.json's world frame is the scene frame with z up
// (WorldFromScene: x right, y forward, z up). Metres.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/world/contacts.h"
#include "vmocap/world/foot_lock.h"
#include "vmocap/world/ground.h"

namespace vmocap {

// Options of MakeWorldMotion.
struct WorldOptions {
  GroundOptions ground;
  ContactOptions contacts;
  // The camera's tilt when known (keys.json's camera_tilt); unset: estimated from the feet.
  std::optional<CameraTilt> tilt;
  // Hold planted feet still (LockFeet) after grounding.
  bool foot_lock = false;
  FootLockOptions lock;

  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// A motion on a level floor.
struct WorldMotion {
  int first_frame = 0;  // video frame of poses[0]
  Ground ground;        // the floor as the camera sees it
  // The level scene frame of `poses`: the camera's view of the floor (SceneFromCamera) with its
  // origin on the floor below the first pose's pelvis, before grounding.
  Eigen::Isometry3d scene_from_camera = Eigen::Isometry3d::Identity();
  // Scene-frame poses: the trajectory in the scene frame, shifted down per frame by `shifts`
  // (resting feet on the floor), with WorldOptions::foot_lock the planted feet held.
  std::vector<BodyPose> poses;
  std::vector<double> shifts;          // per frame, metres, downwards (GroundingShifts)
  std::vector<FootContacts> contacts;  // per frame (DetectContacts on the ungrounded poses)
};

// Returns `trajectory` (camera frame, frames at `fps`) of `model` on a level floor: the ground
// estimated (or the given tilt), contacts detected, resting feet grounded, and with foot_lock the
// planted feet held, never changing the poses of `keyframes` (video frames) beyond the rigid
// scene transform and their frame's grounding shift. Calls options.Check(); VMOCAP_CHECK: a
// non-empty trajectory, fps > 0.
WorldMotion MakeWorldMotion(const BodyModel& model,
                            const Trajectory& trajectory,
                            const std::vector<int>& keyframes,
                            double fps,
                            const WorldOptions& options = {});

// Returns `motion` restricted to video frames first..last (within its frames, VMOCAP_CHECK), its
// origin moved horizontally to the floor below the pelvis of the new first pose.
WorldMotion TrimWorldMotion(const WorldMotion& motion, int first, int last);

// Returns camera_from_world (result.json's world frame, z up) of `motion`'s scene frame.
CameraFromWorld CameraFromWorldOf(const WorldMotion& motion);

// Sets result.json's world fields of `file` from `motion` of `model`: "world_up" "z",
// "camera_from_world", "floor" (motion.ground's tilt, its uncertainty and height), and per frame
// (matched by video frame; every frame of `file` must be in `motion`, VMOCAP_CHECK)
// "joints3d_world" (WorldFromScene of the scene poses' landmarks), "contacts" and "feet_world"
// (their FootPoints).
void AddWorldFields(const BodyModel& model, const WorldMotion& motion, MotionFile* file);

}  // namespace vmocap
