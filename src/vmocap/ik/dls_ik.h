// Damped least squares IK in 3D: moves chosen points of the body onto target pixels.
//
// General inverse kinematics of the body model by damped least squares (Levenberg-Marquardt on the
// pose parameters of a DofMask): moves chosen points of the body so that they project onto target
// pixels. This is the 3D-mode counterpart of the analytic image-plane IK in two_link_ik.h.
//
// Units and frames: pixels (x right, y down), metres and radians; poses and points in the camera
// frame (core/camera.h).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <functional>
#include <utility>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"

namespace vmocap {

// A point rigidly attached to a part and the pixel it should project onto.
struct PixelTarget {
  Part part = Part::kWaist;
  Eigen::Vector3d point_in_part = Eigen::Vector3d::Zero();  // metres, in the part's frame
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double weight = 1;  // multiplies the pixel residual
};

// How far point b lies behind point a along the optical axis (camera z), and the weight of its
// residual: weight * (dz - (z_b - z_a)), in pixel units when weight is pixels per metre.
struct DepthTarget {
  Part part_a = Part::kWaist, part_b = Part::kWaist;
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero(), point_b = Eigen::Vector3d::Zero();  // metres
  double dz = 0;                                                                         // metres
  double weight = 1;  // pixels per metre
};

// Residuals of a pose alone (joint limits, say), in the units of a pixel residual, continuous in
// the pose. The solver differentiates them numerically: `evaluate` runs once per trial step, and
// once per parameter in every iteration unless the residuals come in per-part blocks.
struct PoseResiduals {
  int count = 0;
  std::function<void(const BodyPose& pose, double* residuals)> evaluate;  // writes `count` values
  // Optional, where each residual depends on one part's rotation relative to its parent alone (as
  // joint limits do): `blocks[part]` its rows {first, count} ({0, 0}: none), and `evaluate_part`
  // writes that block for a rotation. The Jacobian is then taken one part's block per rotation
  // parameter, the root's translation moving none.
  std::array<std::pair<int, int>, kNumParts> blocks{};
  std::function<void(Part part, const Eigen::Quaterniond& parent_from_part, double* block)>
      evaluate_part;
};

// Options of SolveDampedLeastSquaresIk.
struct DlsIkOptions {
  int max_iterations = 100;  // Levenberg-Marquardt iterations at most (>= 0)
  // Initial damping lambda^2 of (J^T J + lambda^2 I) dx = J^T r, in px^2 per squared parameter unit
  // (radians, metres; > 0); raised when a step fails, lowered when it succeeds.
  double damping = 1.0;
  // Stop when the RMS error is below this (px, >= 0), or when no step improves it; the RMS is
  // of all residuals (targets, depths, prior) over the number of targets.
  double tolerance_px = 1e-9;

  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// Outcome of SolveDampedLeastSquaresIk (an algorithm outcome, not an error).
struct DlsIkSummary {
  int iterations = 0;
  double initial_rms_px = 0, final_rms_px = 0;
};

// Returns `pose` with the DOFs active in `mask` changed to minimise the weighted pixel error of
// `targets` seen by `camera`, plus that of `depths` (relative depths, e.g. a learned detector's)
// and the squares of `prior`'s residuals when given (referenced during the call only).
// Parameters the targets do not constrain stay near `pose` (the damping
// penalises every step). Converges locally: from 2D targets a link lying in the image plane is a
// stationary point (the fold of its projection), so start from a nearby pose that is not folded
// (e.g. interpolated between keyframes). Fills `summary` when not null. Calls options.Check().
BodyPose SolveDampedLeastSquaresIk(const BodyModel& model,
                                   const PinholeCamera& camera,
                                   const BodyPose& pose,
                                   const DofMask& mask,
                                   const std::vector<PixelTarget>& targets,
                                   const DlsIkOptions& options = {},
                                   DlsIkSummary* summary = nullptr,
                                   const std::vector<DepthTarget>& depths = {},
                                   const PoseResiduals* prior = nullptr);

// Returns how far (metres) the body posed as `kinematics` misses `depth`'s relative depth, before
// its weight: what SolveDampedLeastSquaresIk minimises the weighted squares of.
double DepthMiss(const BodyKinematics& kinematics, const DepthTarget& depth);

}  // namespace vmocap
