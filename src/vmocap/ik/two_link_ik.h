// The paper's analytic 2-DOF inverse kinematics, and its use on a body limb in the image plane.
//
// METHOD.md section "inverse kinematics", equations 5-9.
//
//  - SolveTwoLink: the paper's analytic 2-DOF solution of a planar two-link chain.
//  - SolveLimbInImagePlane: that solution applied to a limb of the body model (upper arm +
//    forearm or thigh + shin) so that a point fixed on its distal part (hand or foot) projects
//    onto a target pixel, by rotating the two proximal parts about the camera's optical axis
//    through their joints. The distal part keeps its rotation relative to the middle part, so the
//    elbow-to-point (knee-to-point) vector is a rigid second link: the hand/foot is not solved for
//    separately (its angle comes from the caller, e.g. interpolated from keyframes).
//
// Units and frames: metres and radians; poses and points in the camera frame (core/camera.h),
// pixels x right, y down.
#pragma once

#include <Eigen/Core>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"

namespace vmocap {

// Angles of a planar two-link chain, radians; angles are measured like atan2(y, x) in the chain's
// plane.
struct TwoLinkSolution {
  double theta1 = 0;      // direction of link 1 (shoulder -> elbow) from the x axis
  double theta2 = 0;      // direction of link 2 relative to link 1 (the elbow's bend)
  bool reachable = true;  // false when the target was out of reach (the chain then points at it)
};

// Returns the angles putting the end of links `l1_m`, `l2_m` (> 0) at `target` (relative to the
// chain's base, same units as the lengths). `bend_sign` > 0 picks theta2 >= 0 (the paper's
// default), < 0 the other branch. Unreachable targets (farther than l1 + l2 or nearer than |l1 -
// l2|) give the chain stretched or folded towards the target, with reachable = false. Never NaN for
// finite input.
TwoLinkSolution SolveTwoLink(double l1_m,
                             double l2_m,
                             const Eigen::Vector2d& target,
                             double bend_sign = 1);

// Returns the end point of the two-link chain with angles `solution` (forward kinematics of the
// above).
Eigen::Vector2d TwoLinkEnd(double l1_m, double l2_m, const TwoLinkSolution& solution);

// One limb of the body model for IK: its proximal, middle and distal parts and the point on the
// distal part that is tracked.
struct LimbChain {
  Part upper = Part::kLUpperArm;  // rotates about its joint (shoulder / hip)
  Part middle = Part::kLForearm;  // rotates about its joint (elbow / knee)
  Part distal = Part::kLHand;     // carries the tracked point, rigid with `middle`
  Eigen::Vector3d point_in_distal = Eigen::Vector3d::Zero();  // metres, in the distal part's frame
};

// Returns the limb chain of the arm or leg that ends in `distal` (kLHand, kRHand, kLFoot or
// kRFoot), with the tracked point at `point_in_distal`.
LimbChain LimbEndingIn(Part distal, const Eigen::Vector3d& point_in_distal);

// The bend of a limb in a pose: theta2 of the limb's chain as SolveTwoLink measures it, projected
// on the image plane (camera x-y), radians in (-pi, pi]. Its sign is the branch the limb is in.
double LimbBend(const BodyModel& model, const BodyPose& pose, const LimbChain& limb);

// Result of SolveLimbInImagePlane.
struct LimbIkResult {
  BodyPose pose;          // the input pose with the limb's upper and middle rotations changed
  bool reachable = true;  // false when the target was out of reach
};

// Rotates `limb`'s upper and middle parts in `pose` about the camera z axis through their joints so
// that the tracked point projects onto `target_pixel` (equations 5-9 on the camera x-y components;
// rotations about z keep every depth offset, so the target is unprojected at the tracked point's
// depth). Link lengths are the x-y extents of shoulder->elbow and elbow->point in `pose` (the
// segment lengths for a limb in the image plane). `bend_sign` picks the branch as in SolveTwoLink.
LimbIkResult SolveLimbInImagePlane(const BodyModel& model,
                                   const PinholeCamera& camera,
                                   const BodyPose& pose,
                                   const LimbChain& limb,
                                   const Eigen::Vector2d& target_pixel,
                                   double bend_sign);

}  // namespace vmocap
