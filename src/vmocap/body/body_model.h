// The 16-part articulated body model (METHOD.md "Body model"): a constant description (BodyModel)
// built from per-person dimensions, poses (BodyPose), forward kinematics into a per-call workspace
// (BodyKinematics), and the pose parameterisation with analytic Jacobians used by IK, keyframe
// fitting and the gradient method.
//
// Frames. Every part has a frame whose origin is its joint with its parent (the Waist's origin is
// the pelvis). At rest every part frame is parallel to the body frame: x = the subject's left, y =
// down (feet), z = the subject's back (so the subject faces -z). A rest pose with the identity
// Waist rotation therefore faces the camera. Positions are in metres; "camera" quantities are in
// the camera frame (x right, y down, z forward).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "vmocap/core/camera.h"
#include "vmocap/core/landmarks.h"
#include "vmocap/core/motion_files.h"

namespace vmocap {

// Per-person dimensions, metres. Lengths run joint to joint along the rest pose.
struct BodyDimensions {
  double waist = 0, chest = 0, neck = 0,
         head = 0;                 // pelvis->chest, chest->neck base, neck, neck->crown
  double shoulder_half_width = 0;  // spine axis to the shoulder joint (x)
  double shoulder_drop = 0;        // shoulder joint below the neck base (y; < 0: above it)
  double shoulder_back = 0;        // shoulder joint behind the neck base (z; < 0: in front)
  double hip_half_width = 0;       // pelvis to a hip joint (x)
  // Where the pelvis landmark sits relative to the hip joints' midpoint (the Waist's origin): above
  // it (-y) and behind it (+z). 0 in the contract's definition; a rig or a user may mark it higher.
  double pelvis_rise = 0, pelvis_back = 0;
  double upper_arm = 0, forearm = 0, hand = 0;  // shoulder->elbow, elbow->wrist, wrist->hand tip
  double thigh = 0, shin = 0;                   // hip->knee, knee->ankle
  double foot_length = 0;                       // ankle to toe, forward (-z)
  double foot_drop = 0;                         // toe below the ankle (y)
  // Half-widths of each part's shape at its joint and at its end: x (left-right) and z
  // (front-back).
  std::array<Eigen::Vector2d, kNumParts> radius_start, radius_end;

  // Returns average adult proportions (Drillis and Contini) scaled to a standing height in metres.
  static BodyDimensions ForHeight(double height_m);
  // Returns the standing height (floor to crown) in metres.
  double Height() const;
  // Returns every length above by its field name ("waist", ..., "pelvis_back"), metres, and
  // "height" (Height()): result.json's `dimensions`.
  std::vector<std::pair<std::string, double>> Named() const;
};

// Where a landmark sits on the model: a point fixed in a part's frame.
struct LandmarkAnchor {
  Part part = Part::kWaist;
  Eigen::Vector3d point_in_part = Eigen::Vector3d::Zero();  // metres
};

// The constant model description of one person (Pinocchio's "Model"): tree, rest offsets, shapes.
class BodyModel {
 public:
  // Builds the model from `dimensions` (all lengths > 0, checked).
  explicit BodyModel(const BodyDimensions& dimensions);

  const BodyDimensions& dimensions() const { return dimensions_; }
  // Returns the rest offset of `part`'s joint in its parent's frame (zero for the Waist), metres.
  const Eigen::Vector3d& joint_in_parent(Part part) const { return joint_in_parent_[Index(part)]; }
  // Returns the segment's end point (the child joint or the tip) in the part's own frame, metres.
  const Eigen::Vector3d& end_in_part(Part part) const { return end_in_part_[Index(part)]; }
  // Returns the parts from the root down to and including `part` (its kinematic chain).
  const std::vector<Part>& chain(Part part) const { return chains_[Index(part)]; }
  // Returns where `landmark` sits on the model.
  const LandmarkAnchor& anchor(Landmark landmark) const { return anchors_[Index(landmark)]; }
  // Returns the standing height, metres.
  double height() const { return dimensions_.Height(); }

 private:
  BodyDimensions dimensions_;
  std::array<Eigen::Vector3d, kNumParts> joint_in_parent_, end_in_part_;
  std::array<std::vector<Part>, kNumParts> chains_;
  std::array<LandmarkAnchor, kNumLandmarks> anchors_;
};

// A pose: root position and each part's rotation relative to its parent.
struct BodyPose {
  Eigen::Vector3d root_position = Eigen::Vector3d(0, 0, 3);  // pelvis in the camera frame, metres
  // parent_from_part rotation of each part; for the Waist it is camera_from_waist.
  std::array<Eigen::Quaterniond, kNumParts> rotation = IdentityRotations();

  static std::array<Eigen::Quaterniond, kNumParts> IdentityRotations();
};

// Per-evaluation workspace (Pinocchio's "Data"): world placement of every part for one pose.
struct BodyKinematics {
  std::array<Eigen::Matrix3d, kNumParts> camera_from_part;  // rotation of each part frame
  std::array<Eigen::Vector3d, kNumParts> joint_position;  // part-frame origin, camera frame, metres

  // Returns the camera-frame position of `point_in_part` (metres, in `part`'s frame).
  Eigen::Vector3d ToCamera(Part part, const Eigen::Vector3d& point_in_part) const {
    return joint_position[Index(part)] + camera_from_part[Index(part)] * point_in_part;
  }
};

// Fills `kinematics` with the placement of every part of `model` in `pose`. Allocates nothing.
void ForwardKinematics(const BodyModel& model, const BodyPose& pose, BodyKinematics* kinematics);
// Returns the camera-frame positions of the 20 landmarks for computed kinematics.
Landmarks3d LandmarkPositions(const BodyModel& model, const BodyKinematics& kinematics);
// Returns the 20 landmarks of `model` in `pose` projected by `camera` (pixels).
std::array<Eigen::Vector2d, kNumLandmarks> LandmarkPixels(const BodyModel& model,
                                                          const PinholeCamera& camera,
                                                          const BodyPose& pose);
// Returns each landmark's image distance (pixels) between poses `a` and `b`.
std::array<double, kNumLandmarks> LandmarkDistancesPx(const BodyModel& model,
                                                      const PinholeCamera& camera,
                                                      const BodyPose& a,
                                                      const BodyPose& b);

// Which pose parameters move. Rotation increments are about the camera frame's axes (x, y, z) at
// each part's joint; translation increments move the root along the camera axes.
struct DofMask {
  std::array<bool, 3> root_translation = {true, true, true};
  std::array<std::array<bool, 3>, kNumParts> rotation;

  // All 3 rotation axes for every part and 3D root translation.
  static DofMask Full3d();
  // The paper's configuration: rotations about the optical axis (z) only, root translation in x and
  // y.
  static DofMask Planar();
  // Returns this mask with `part`'s rotation fixed (a part that is not measured).
  DofMask& Freeze(Part part);
};

// Maps the active DOFs of a DofMask to parameter columns and applies increments to poses.
//
// Parameter vector x: for each active translation axis a, x moves the root by x metres along camera
// axis a; for each active rotation (part j, axis a), x rotates j's subtree about j's joint by x
// radians about camera axis a. The first-order displacement of a camera-frame point P on part k is
//   dP = sum_translation x_t e_t + sum_{j in chain(k)} x_ja e_a x (P - o_j),      (METHOD.md eq. 1)
// which PointJacobian returns.
class PoseParameterization {
 public:
  explicit PoseParameterization(const DofMask& mask);

  int num_parameters() const { return num_parameters_; }
  // Returns the column of translation along camera axis `axis`, or -1 when inactive.
  int translation_column(int axis) const { return translation_column_[axis]; }
  // Returns the column of `part`'s rotation about camera axis `axis`, or -1 when inactive.
  int rotation_column(Part part, int axis) const { return rotation_column_[Index(part)][axis]; }
  const DofMask& mask() const { return mask_; }

  // Returns `pose` moved by increment `x` (size num_parameters()). Rotations are applied root
  // first, each about its joint's current position, so the result agrees with PointJacobian to
  // first order.
  BodyPose Apply(const BodyPose& pose, const Eigen::VectorXd& x) const;

  // Writes J_point_x (3 x num_parameters()), the Jacobian of camera-frame point `point` rigidly
  // attached to `part`, into `jacobian`; inactive and unrelated columns are zero. Allocates
  // nothing.
  void PointJacobian(const BodyModel& model,
                     const BodyKinematics& kinematics,
                     Part part,
                     const Eigen::Vector3d& point,
                     Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> jacobian) const;

 private:
  DofMask mask_;
  int num_parameters_ = 0;
  std::array<int, 3> translation_column_;
  std::array<std::array<int, 3>, kNumParts> rotation_column_;
};

// Returns `pose` (given in some frame S) expressed in the camera frame, where `camera_from_scene`
// maps S to the camera frame: the root position and the Waist rotation change, the joint rotations
// do not.
BodyPose TransformPose(const Eigen::Isometry3d& camera_from_scene, const BodyPose& pose);

// Returns the pose that rotates each part by the fraction `t` (0..1) of the way from `a` to `b`:
// each part's relative rotation as a rotation about one axis with its angle scaled by t (slerp),
// and the root position interpolated linearly (METHOD.md, linear interpolation of poses).
BodyPose InterpolatePoses(const BodyPose& a, const BodyPose& b, double t);
// The same with a fraction per part (by Part index); the root position takes the root part's.
BodyPose InterpolatePoses(const BodyPose& a,
                          const BodyPose& b,
                          const std::array<double, kNumParts>& t_per_part);

}  // namespace vmocap
