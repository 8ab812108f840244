// MakeWorldMotion: ground -> scene poses -> contacts -> grounding -> foot lock; the world fields of
// result.json.
#include "vmocap/world/world_motion.h"

#include <cmath>
#include <numbers>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// Returns `pose` with `scene_from_camera` applied (TransformPose takes camera_from_scene).
BodyPose ToScene(const Eigen::Isometry3d& scene_from_camera, const BodyPose& pose) {
  return TransformPose(scene_from_camera, pose);
}

}  // namespace

void WorldOptions::Check() const {
  ground.Check();
  contacts.Check();
  lock.Check();
  VMOCAP_CHECK(!tilt || (std::isfinite(tilt->pitch_rad) && std::isfinite(tilt->roll_rad) &&
                         std::abs(tilt->pitch_rad) < std::numbers::pi / 2))
      << "tilt " << tilt->pitch_rad << ", " << tilt->roll_rad;
}

WorldMotion MakeWorldMotion(const BodyModel& model,
                            const Trajectory& trajectory,
                            const std::vector<int>& keyframes,
                            double fps,
                            const WorldOptions& options) {
  options.Check();
  VMOCAP_CHECK(!trajectory.poses.empty() && fps > 0)
      << trajectory.poses.size() << " poses at " << fps << " fps";
  WorldMotion motion;
  motion.first_frame = trajectory.first_frame;
  motion.ground = EstimateGround(model, trajectory.poses, fps, options.tilt, options.ground);
  motion.scene_from_camera = SceneFromCamera(motion.ground, trajectory.poses.front().root_position);
  for (const BodyPose& pose : trajectory.poses)
    motion.poses.push_back(ToScene(motion.scene_from_camera, pose));

  motion.contacts = DetectContacts(model, motion.poses, fps, options.contacts);
  motion.shifts = GroundingShifts(MeasureFeet(model, motion.poses, fps), motion.contacts);
  for (size_t i = 0; i < motion.poses.size(); ++i)
    motion.poses[i].root_position.y() += motion.shifts[i];
  if (options.foot_lock) {
    std::vector<int> pinned;
    for (int frame : keyframes) pinned.push_back(frame - trajectory.first_frame);
    motion.poses = LockFeet(model, motion.poses, motion.contacts, pinned, fps, options.lock);
  }
  return motion;
}

WorldMotion TrimWorldMotion(const WorldMotion& motion, int first, int last) {
  const int n = static_cast<int>(motion.poses.size());
  VMOCAP_CHECK(first >= motion.first_frame && first <= last && last < motion.first_frame + n)
      << "frames " << first << ".." << last << " of " << motion.first_frame << ".."
      << motion.first_frame + n - 1;
  const int begin = first - motion.first_frame, end = last - motion.first_frame + 1;
  WorldMotion out;
  out.first_frame = first;
  out.ground = motion.ground;
  out.poses.assign(motion.poses.begin() + begin, motion.poses.begin() + end);
  out.shifts.assign(motion.shifts.begin() + begin, motion.shifts.begin() + end);
  out.contacts.assign(motion.contacts.begin() + begin, motion.contacts.begin() + end);
  const Eigen::Vector3d pelvis = out.poses.front().root_position;
  const Eigen::Vector3d move(-pelvis.x(), 0, -pelvis.z());
  for (BodyPose& pose : out.poses) pose.root_position += move;
  out.scene_from_camera = Eigen::Translation3d(move) * motion.scene_from_camera;
  return out;
}

CameraFromWorld CameraFromWorldOf(const WorldMotion& motion) {
  // world = W scene, scene = S camera: camera = S^-1 W^T world.
  const Eigen::Matrix3d w = WorldFromSceneRotation();
  const Eigen::Isometry3d camera_from_scene = motion.scene_from_camera.inverse();
  CameraFromWorld pose;
  pose.rotation = camera_from_scene.linear() * w.transpose();
  pose.translation = camera_from_scene.translation();
  return pose;
}

void AddWorldFields(const BodyModel& model, const WorldMotion& motion, MotionFile* file) {
  file->world_up.emplace(1, 'z');  // (not = "z": GCC 12 warns -Wrestrict on that)
  file->camera_from_world = CameraFromWorldOf(motion);
  constexpr double kDeg = 180 / std::numbers::pi;
  const Ground& g = motion.ground;
  file->floor = FloorEstimate{g.tilt.pitch_rad * kDeg,
                              g.tilt.roll_rad * kDeg,
                              g.pitch_sd_rad * kDeg,
                              g.roll_sd_rad * kDeg,
                              g.camera_height_m,
                              g.tilt_given};
  BodyKinematics k;
  for (MotionFrame& frame : file->frames) {
    const int i = frame.frame - motion.first_frame;
    VMOCAP_CHECK(i >= 0 && i < static_cast<int>(motion.poses.size()))
        << "frame " << frame.frame << " not in the world motion";
    ForwardKinematics(model, motion.poses[i], &k);
    Landmarks3d world = LandmarkPositions(model, k);
    for (Eigen::Vector3d& p : world) p = WorldFromScene(p);
    frame.joints3d_world = world;
    frame.contacts = motion.contacts[i];
    std::array<Eigen::Vector3d, kNumFootPoints> feet = FootPoints(model, k);
    for (Eigen::Vector3d& p : feet) p = WorldFromScene(p);
    frame.feet_world = feet;
  }
}

}  // namespace vmocap
