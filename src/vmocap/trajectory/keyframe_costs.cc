// The Ceres costs of keyframe fitting: reprojection residuals, the pose, length and twin priors.
#include <algorithm>
#include <cmath>
#include <memory>

#include "vmocap/trajectory/keyframe_costs_internal.h"
#include "vmocap/trajectory/limb_symmetry.h"

// Why Ceres with numeric differentiation: the joint problem (shared segment lengths + one pose per
// keyframe) needs derivatives with respect to the lengths, which the body module does not provide
// analytically; central differences of ForwardKinematics are accurate to ~1e-9 relative, far below
// the sub-pixel tolerance, the problem is small (tens of parameters per keyframe), and Ceres gives
// a robust Levenberg-Marquardt with manifolds (the planar constraint) and a solver summary.

namespace vmocap::keyframe_internal {
namespace {

// Weights of the priors, in pixels of residual per unit (log factor, radian). Small enough not to
// bias consistent landmarks measurably, large enough to fix what the landmarks leave free (the
// overall scale, unmeasured parts, lengths of segments never seen).
constexpr double kLengthPriorPxPerLog = 0.5;
constexpr double kPosePriorPxPerRad = 1e-3;
// Weight of the prior that a limb's part turns like its twin's, mirrored: ten times the pose prior,
// so that where the landmarks leave a limb's angles free (a side view's far leg keyed by its toe
// alone: three angles, one point) the twin's pose, not the rest pose, fills them
// (docs/experiments/keyframes.md#K2).
constexpr double kTwinPriorPxPerRad = 1e-2;

// Returns the rotation by rotation vector `v` (radians).
Eigen::Matrix3d Exp(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

// Reprojection residuals (pixels) of one keyframe's measured landmarks.
struct KeyframeResidual {
  const BodyDimensions* nominal;
  const PinholeCamera* camera;
  Eigen::Matrix3d facing;
  std::vector<std::pair<Landmark, Eigen::Vector2d>> observed;

  bool operator()(const double* log_factor,
                  const double* root,
                  const double* rotation,
                  double* residual) const {
    if (!(root[2] > 1e-3)) return false;  // behind the camera: reject the step
    const BodyModel model(DimensionsFromFactors(*nominal, log_factor));
    BodyKinematics k;
    ForwardKinematics(model, PoseFromParameters(root, rotation, facing), &k);
    for (size_t i = 0; i < observed.size(); ++i) {
      const LandmarkAnchor& a = model.anchor(observed[i].first);
      const Eigen::Vector3d p = k.ToCamera(a.part, a.point_in_part);
      if (!(p.z() > 1e-3)) return false;
      const Eigen::Vector2d r = camera->Project(p) - observed[i].second;
      residual[2 * i] = r.x();
      residual[2 * i + 1] = r.y();
    }
    return true;
  }
};

// weight * (x - x0), for priors.
class WeightedDifference : public ceres::CostFunction {
 public:
  WeightedDifference(std::vector<double> x0, double weight) : x0_(std::move(x0)), weight_(weight) {
    set_num_residuals(static_cast<int>(x0_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(x0_.size()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(x0_.size());
    for (int i = 0; i < n; ++i) residuals[i] = weight_ * (x[0][i] - x0_[i]);
    if (jacobians && jacobians[0]) {
      for (int i = 0; i < n * n; ++i) jacobians[0][i] = 0;
      for (int i = 0; i < n; ++i) jacobians[0][i * n + i] = weight_;
    }
    return true;
  }

 private:
  std::vector<double> x0_;
  double weight_;
};

// weight * (v_z(part) - mirror_sign * v_z(twin part)) for the three parts of each pair of twin
// limbs in `uppers` (left upper parts): the in-plane rotation parameters of a limb and of its twin,
// mirrored (mirror_sign: the mirror's effect on a rotation about the optical axis, +1 in side
// views, -1 in front views).
class MirroredLimbsPrior : public ceres::CostFunction {
 public:
  MirroredLimbsPrior(std::vector<Part> uppers, double mirror_sign, double weight)
      : uppers_(std::move(uppers)), mirror_sign_(mirror_sign), weight_(weight) {
    set_num_residuals(3 * static_cast<int>(uppers_.size()));
    mutable_parameter_block_sizes()->push_back(kNumRotationParameters);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    double* jacobian = jacobians ? jacobians[0] : nullptr;
    if (jacobian) std::fill(jacobian, jacobian + num_residuals() * kNumRotationParameters, 0.0);
    int r = 0;
    for (Part upper : uppers_) {
      for (int k = 0; k < 3; ++k, ++r) {
        const int limb = 3 * (Index(upper) + k) + 2, twin = 3 * (Index(TwinLimb(upper)) + k) + 2;
        residuals[r] = weight_ * (x[0][limb] - mirror_sign_ * x[0][twin]);
        if (jacobian) {
          jacobian[r * kNumRotationParameters + limb] = weight_;
          jacobian[r * kNumRotationParameters + twin] = -weight_ * mirror_sign_;
        }
      }
    }
    return true;
  }

 private:
  std::vector<Part> uppers_;
  double mirror_sign_, weight_;
};

}  // namespace

std::vector<Part> TwinnedLimbs(const std::array<bool, kNumLandmarks>& measured,
                               const std::vector<Part>& exclude) {
  std::vector<Part> twinned;
  for (Part upper : {Part::kLUpperArm, Part::kLThigh}) {
    bool all_measured = true;
    for (Part limb : {upper, TwinLimb(upper)}) {
      for (int k = 0; k < 3; ++k)
        all_measured = all_measured && measured[Index(*LandmarkAtPartEnd(PartAt(Index(limb) + k)))];
    }
    if (!LimbExcluded(upper, exclude) && !LimbExcluded(TwinLimb(upper), exclude) && !all_measured)
      twinned.push_back(upper);
  }
  return twinned;
}

ceres::CostFunction* NewWeightedDifference(std::vector<double> x0, double weight) {
  return new WeightedDifference(std::move(x0), weight);
}

BodyDimensions DimensionsFromFactors(const BodyDimensions& nominal, const double* log_factor) {
  BodyDimensions d = nominal;
  auto f = [&](int i) { return std::exp(log_factor[i]); };
  d.waist *= f(kWaistLength);
  d.chest *= f(kChestLength);
  d.neck *= f(kNeckLength);
  d.head *= f(kHeadLength);
  d.shoulder_half_width *= f(kShoulderWidth);
  d.shoulder_drop *= f(kShoulderWidth);
  d.hip_half_width *= f(kHipWidth);
  d.upper_arm *= f(kUpperArmLength);
  d.forearm *= f(kForearmLength);
  d.hand *= f(kHandLength);
  d.thigh *= f(kThighLength);
  d.shin *= f(kShinLength);
  d.foot_length *= f(kFootLength);
  d.foot_drop *= f(kFootLength);
  return d;
}

BodyPose PoseFromParameters(const double* root,
                            const double* rotation,
                            const Eigen::Matrix3d& facing) {
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(root[0], root[1], root[2]);
  for (int i = 0; i < kNumParts; ++i)
    pose.rotation[i] = PartRotationFromParameters(i, rotation, facing);
  return pose;
}

Eigen::Quaterniond PartRotationFromParameters(int part,
                                              const double* rotation,
                                              const Eigen::Matrix3d& facing) {
  const double* v = rotation + 3 * part;
  const Eigen::Matrix3d r = Exp(Eigen::Vector3d(v[0], v[1], v[2]));
  return Eigen::Quaterniond(part == 0 ? Eigen::Matrix3d(r * facing)
                                      : Eigen::Matrix3d(facing.transpose() * r * facing));
}

ceres::Solver::Options SolverOptions(int max_iterations) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.num_threads = 1;  // deterministic
  return o;
}

void AddLengthPrior(ceres::Problem* problem, double* log_factors) {
  problem->AddResidualBlock(
      new WeightedDifference(std::vector<double>(kNumLengthFactors, 0.0), kLengthPriorPxPerLog),
      nullptr,
      log_factors);
}

void AddKeyframe(ceres::Problem* problem,
                 const BodyDimensions* nominal,
                 const PinholeCamera* camera,
                 const Keyframe& keyframe,
                 const std::array<bool, kNumLandmarks>& measured,
                 const std::vector<Part>& exclude,
                 double* log_factors,
                 KeyframeState* state,
                 bool planar) {
  auto functor = std::make_unique<KeyframeResidual>();
  functor->nominal = nominal;
  functor->camera = camera;
  functor->facing = FacingRotation(state->facing);
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (measured[l]) functor->observed.emplace_back(LandmarkAt(l), *keyframe.joints[l]);
  }
  const int num_residuals = 2 * static_cast<int>(functor->observed.size());
  problem->AddResidualBlock(new ceres::NumericDiffCostFunction<KeyframeResidual,
                                                               ceres::CENTRAL,
                                                               ceres::DYNAMIC,
                                                               kNumLengthFactors,
                                                               3,
                                                               kNumRotationParameters>(
                                functor.release(), ceres::TAKE_OWNERSHIP, num_residuals),
                            nullptr,
                            log_factors,
                            state->root.data(),
                            state->rotation.data());
  problem->AddResidualBlock(
      new WeightedDifference(std::vector<double>(kNumRotationParameters, 0.0), kPosePriorPxPerRad),
      nullptr,
      state->rotation.data());
  // Twin limbs where the landmarks leave an angle free: one of the six ends (elbow, wrist, hand
  // tip of both arms; knee, ankle, toe of both legs) is not measured. Fully measured limbs get no
  // prior at all (it could only bias them), nor do limbs with an excluded part (not guessed).
  std::vector<Part> twinned = TwinnedLimbs(measured, exclude);
  if (!twinned.empty()) {
    // The mirror maps a rotation vector (x, y, z) in the body frame to (x, -y, -z); in the camera
    // frame about the optical axis that is the z-z entry of F diag(1, -1, -1) F^T.
    const Eigen::Matrix3d F = FacingRotation(state->facing);
    const double mirror_sign = (F * Eigen::Vector3d(1, -1, -1).asDiagonal() * F.transpose())(2, 2);
    problem->AddResidualBlock(
        new MirroredLimbsPrior(std::move(twinned), mirror_sign, kTwinPriorPxPerRad),
        nullptr,
        state->rotation.data());
  }
  if (!planar) return;
  // The planar configuration: only the z component of each rotation vector moves.
  std::vector<int> constant;
  for (int i = 0; i < kNumParts; ++i) {
    constant.push_back(3 * i);
    constant.push_back(3 * i + 1);
  }
  problem->SetManifold(state->rotation.data(),
                       new ceres::SubsetManifold(kNumRotationParameters, constant));
}

}  // namespace vmocap::keyframe_internal
