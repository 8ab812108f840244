// Internal to the 3D keyframe fit: its Ceres problem (keyframe_costs3d.cc) and pose helpers.
//
// Parameters: the shape (body_prior_internal.h), shared by all keyframes; per keyframe the root and
// one rotation vector per part as in the planar fit (KeyframeState, PoseFromParameters), every
// component free. Residuals are pixels: reprojection of the measured landmarks, joint limits and
// plausibility (joint_limits_internal.h), the depth hints, and small pose priors; the shape's
// belief (body_prior_internal.h) is added once.
#pragma once

#include <ceres/ceres.h>

#include <vector>

#include "vmocap/trajectory/body_prior_internal.h"
#include "vmocap/trajectory/keyframe_fit_internal.h"

namespace vmocap::keyframe_internal {

// Returns the parameters of `pose` for a keyframe facing `facing` (the inverse of
// PoseFromParameters; rotation vectors of angle at most pi).
KeyframeState StateFromPose(const BodyPose& pose, Facing facing);

// Returns the sine of the angle `part`'s segment makes with the image plane at the segment's
// middle: > 0 where its end is farther from the camera than its start (keys.json's depth hints).
// The segment: the part's joint to its end point (the child joint or the tip); for the waist and
// the chest their right-to-left line (hip joints, shoulder joints), so > 0 where the left side is
// farther.
double DepthSine(const BodyModel& model, const BodyKinematics& kinematics, Part part);

// Returns the cost (half the sum of squares) of `pose`'s joint limits, plausibility, naturalness
// and penetration residuals as AddKeyframe3d weighs them: what tells two depth sides apart.
double PoseCost(const BodyModel& model, const BodyPose& pose);

// Returns `pose` with `part`'s camera-frame rotation set to `camera_from_part` and every other
// part's camera-frame rotation kept (its children's rotations relative to it change).
BodyPose WithCameraRotation(const BodyPose& pose,
                            Part part,
                            const Eigen::Matrix3d& camera_from_part);
// Returns the camera-frame rotation of every part of `pose`.
std::array<Eigen::Matrix3d, kNumParts> CameraRotations(const BodyPose& pose);

// Adds to `problem` one keyframe's residuals in 3D, over `shape` (a person of prior height
// `height_m`) and `state`: the reprojection of `measured` landmarks, the joint limits and
// plausibility, the keyframe's depth hints (not on parts in `exclude`), the pose prior and, where
// the landmarks leave a limb's angles free, the mirrored-twin prior. `camera` is referenced, not
// copied.
void AddKeyframe3d(ceres::Problem* problem,
                   double height_m,
                   const PinholeCamera* camera,
                   const Keyframe& keyframe,
                   const Measured& measured,
                   const std::vector<Part>& exclude,
                   double* shape,
                   KeyframeState* state);

// Weight of the shape prior, pixels per sd (AddShapePrior).
inline constexpr double kShapePriorPxPerSd = 0.5;

}  // namespace vmocap::keyframe_internal
