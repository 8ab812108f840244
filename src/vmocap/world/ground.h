// The ground under a tracked person: the camera's pitch and roll relative to a level floor and the
// camera's height above it, estimated from where the feet rest, and the level "scene" frame they
// define.
//
// Frames. Camera frame: core/camera.h (x right, y down, z forward), metres. Scene frame:
// body/motion.h's (y down, the floor at y = 0, x and z horizontal); here its x is the camera's x
// turned level, its z the optical axis projected onto the floor, and its origin on the floor
// below a chosen point (world_motion.h: the first frame's pelvis). result.json's world frame
// (z up) is the scene frame with axes renamed: WorldFromScene.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "vmocap/body/body_model.h"

namespace vmocap {

// The camera's orientation relative to a level floor.
struct CameraTilt {
  // The optical axis below the horizontal, radians (positive: looking down).
  double pitch_rad = 0;
  // The camera turned about its optical axis, radians, positive clockwise as seen from behind the
  // camera (a level horizon then runs up to the right in the image).
  double roll_rad = 0;
};

// Returns the world's up direction in the camera frame for `tilt`:
// (-sin(roll) cos(pitch), -cos(roll) cos(pitch), -sin(pitch)).
Eigen::Vector3d UpFromTilt(const CameraTilt& tilt);
// Returns the tilt whose up direction is `up_camera` (any non-zero length).
CameraTilt TiltFromUp(const Eigen::Vector3d& up_camera);

// The floor as the camera sees it: the plane {p : up_camera . p + camera_height_m = 0}.
struct Ground {
  Eigen::Vector3d up_camera = -Eigen::Vector3d::UnitY();  // unit
  double camera_height_m = 0;  // the camera centre above the floor, metres
  CameraTilt tilt;             // TiltFromUp(up_camera)
  bool tilt_given = false;     // the tilt came from the caller (keys.json), not the feet
  int supports = 0;            // resting foot points the estimate used (over all frames)
  // How sure the estimate is of the tilt: standard deviations, radians, from the fit's
  // Gauss-Newton information, a sample per quarter second of resting feet (0 for a given tilt).
  // Near the priors' (0.1, 0.035) the feet say little, e.g. a person who stays at one depth leaves
  // the pitch to the prior of a level camera.
  double pitch_sd_rad = 0, roll_sd_rad = 0;

  // Returns the height of camera-frame point `p` above the floor, metres.
  double Height(const Eigen::Vector3d& p) const { return up_camera.dot(p) + camera_height_m; }
};

// Options of EstimateGround. The estimate is the tilt of least robust (Cauchy) cost of the resting
// foot points' distances from the floor (slow points within scatter_m of their frame's lowest),
// each over the point's own variance along the floor's normal (scatter_m across its ray,
// depth_scatter_m along it), plus priors on the tilt where the feet leave it open (a person who
// never changes depth shows no pitch); searched on grids of pitch and roll.
struct GroundOptions {
  // A frame's lowest foot point counts as resting when it moves at most this fast along the floor,
  // metres per second.
  double rest_speed_mps = 0.5;
  // The scatter of resting feet about the floor across their rays, metres: which of a frame's foot
  // points rest (those within it of the lowest) and part of each point's weight.
  double scatter_m = 0.03;
  // The scatter of a resting foot point along its ray, metres: a pose fitted from one view errs in
  // depth far more than across it, and a fit that ignores it tilts the floor toward the rays
  // (docs/experiments/world.md#W6); exact 3D feet would take about 0.01.
  double depth_scatter_m = 0.2;
  // Prior on the pitch: 0 with this standard deviation, radians (about 6 degrees): a pitch needs
  // resting feet over a range of depths to move away from level.
  double pitch_prior_rad = 0.1;
  // Prior on the roll: 0 (a camera held upright) with this standard deviation, radians (2
  // degrees): the trunk is no guide (people lean), resting feet across the image are.
  double roll_prior_rad = 0.035;
  // At most this many rounds of choosing the resting points and searching the tilt (>= 1).
  int iterations = 8;

  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// The points of a foot that can rest on the floor, in result.json's "contacts" order (l_heel,
// l_toe, r_heel, r_toe): the heel is on the sole below and behind the ankle, the toe is the toe
// landmark. Returns their positions for computed kinematics (the frame of the kinematics).
std::array<Eigen::Vector3d, 4> FootPoints(const BodyModel& model, const BodyKinematics& kinematics);
// Returns the part and the point in its frame of foot point `index` (0..3, the order above).
LandmarkAnchor FootPointAnchor(const BodyModel& model, int index);

// Returns the ground under `poses` (camera frame, consecutive frames at `fps`) of `model`: with
// `given` the tilt is used as given and only the camera height is fitted. Calls options.Check();
// poses non-empty, fps > 0 (VMOCAP_CHECK).
Ground EstimateGround(const BodyModel& model,
                      const std::vector<BodyPose>& poses,
                      double fps,
                      const std::optional<CameraTilt>& given,
                      const GroundOptions& options = {});

// Returns scene_from_camera for `ground`: the scene frame above, its origin on the floor below
// camera-frame point `origin_camera`.
Eigen::Isometry3d SceneFromCamera(const Ground& ground, const Eigen::Vector3d& origin_camera);

// Returns the world point (x right, y forward, z up: result.json's world frame) of scene point
// `scene` (y down): (x, z, -y).
inline Eigen::Vector3d WorldFromScene(const Eigen::Vector3d& scene) {
  return {scene.x(), scene.z(), -scene.y()};
}
// The rotation of WorldFromScene.
Eigen::Matrix3d WorldFromSceneRotation();

}  // namespace vmocap
