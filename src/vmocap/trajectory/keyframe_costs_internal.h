// Internal to keyframe fitting: the fitted parameters and the Ceres problem built over them.
//
// Parameters: one block of kNumLengthFactors log scale factors of the nominal segment lengths,
// shared by all keyframes; per keyframe a root position (3, metres, camera frame) and one rotation
// vector per part (kNumRotationParameters, radians; see PoseFromParameters). Residuals are pixels:
// the reprojection of the measured landmarks plus small priors (weights in keyframe_costs.cc).
// The Problem stores pointers to the caller's parameter arrays, which must outlive it.
#pragma once

#include <ceres/ceres.h>

#include <array>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap::keyframe_internal {

// Segment-length groups that are fitted (as log scale factors of the nominal proportions). Left and
// right share each factor.
enum LengthFactor : int {
  kWaistLength = 0,
  kChestLength,
  kNeckLength,
  kHeadLength,
  kShoulderWidth,
  kHipWidth,
  kUpperArmLength,
  kForearmLength,
  kHandLength,
  kThighLength,
  kShinLength,
  kFootLength,
  kNumLengthFactors,
};
constexpr int kNumRotationParameters = 3 * kNumParts;

// Parameters of one keyframe being fitted.
struct KeyframeState {
  Facing facing = Facing::kCamera;
  std::array<double, 3> root{0, 0, 3};
  std::array<double, kNumRotationParameters> rotation{};
};

// Returns `nominal` with each length group scaled by exp(log_factor[group]).
BodyDimensions DimensionsFromFactors(const BodyDimensions& nominal, const double* log_factor);

// The pose of one keyframe from its parameters: camera_from_waist = Exp(v_0) F and, for the other
// parts, parent_from_part = F^T Exp(v_i) F, where F is the facing rotation and v_i the part's
// rotation vector. A planar pose has v_i = (0, 0, phi_i): every part frame is then R_z(alpha) F,
// rotated about the optical axis only.
BodyPose PoseFromParameters(const double* root,
                            const double* rotation,
                            const Eigen::Matrix3d& facing);
// PoseFromParameters' rotation of part index `part` alone.
Eigen::Quaterniond PartRotationFromParameters(int part,
                                              const double* rotation,
                                              const Eigen::Matrix3d& facing);

// Adds to `problem` the reprojection residuals of `keyframe`'s `measured` landmarks, the pose prior
// and, where the landmarks leave a limb's angles free, the mirrored-twin prior (limbs with a part
// in `exclude` get none); over `log_factors` (kNumLengthFactors values) and `state`'s root and
// rotations. `planar`: only the z component of each rotation vector moves. `nominal` and `camera`
// are referenced, not copied.
void AddKeyframe(ceres::Problem* problem,
                 const BodyDimensions* nominal,
                 const PinholeCamera* camera,
                 const Keyframe& keyframe,
                 const std::array<bool, kNumLandmarks>& measured,
                 const std::vector<Part>& exclude,
                 double* log_factors,
                 KeyframeState* state,
                 bool planar);

// Adds the prior holding `log_factors` (kNumLengthFactors values) near 0 (the nominal proportions).
void AddLengthPrior(ceres::Problem* problem, double* log_factors);

// Returns the left upper parts (kLUpperArm, kLThigh) of the twin limbs the mirrored-twin prior
// holds: one of the six ends (elbow, wrist, hand tip of both arms; knee, ankle, toe of both legs)
// not `measured`, and no part of either limb in `exclude`.
std::vector<Part> TwinnedLimbs(const std::array<bool, kNumLandmarks>& measured,
                               const std::vector<Part>& exclude);

// Returns the cost weight * (x - x0) over one parameter block of x0.size() values (priors).
ceres::CostFunction* NewWeightedDifference(std::vector<double> x0, double weight);

// The solver settings of every keyframe solve: dense QR, tight tolerances, one thread
// (deterministic), silent.
ceres::Solver::Options SolverOptions(int max_iterations);

}  // namespace vmocap::keyframe_internal
