// Damped least squares IK: Levenberg-Marquardt steps on a DofMask's pose parameters.
#include "vmocap/ik/dls_ik.h"

#include <Eigen/Cholesky>
#include <cmath>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// Step of the prior's numeric derivatives (radians, metres).
constexpr double kPriorStep = 1e-6;

// Returns the sum of squared weighted pixel residuals of `targets`, `depths` and `prior` (its
// residuals written to `prior_residual`) for `pose`; fills `kinematics`.
double SquaredError(const BodyModel& model,
                    const PinholeCamera& camera,
                    const BodyPose& pose,
                    const std::vector<PixelTarget>& targets,
                    const std::vector<DepthTarget>& depths,
                    const PoseResiduals* prior,
                    Eigen::VectorXd* prior_residual,
                    BodyKinematics* kinematics) {
  ForwardKinematics(model, pose, kinematics);
  double sum = 0;
  for (const PixelTarget& t : targets) {
    const Eigen::Vector2d r =
        t.pixel - camera.Project(kinematics->ToCamera(t.part, t.point_in_part));
    sum += t.weight * t.weight * r.squaredNorm();
  }
  for (const DepthTarget& d : depths) {
    const double r = DepthMiss(*kinematics, d);
    sum += d.weight * d.weight * r * r;
  }
  if (prior && prior->count > 0) {
    prior_residual->resize(prior->count);
    prior->evaluate(pose, prior_residual->data());
    sum += prior_residual->squaredNorm();
  }
  return sum;
}

// Writes the forward-difference Jacobian of `prior` at `pose` (residuals `at_pose`) to `jacobian`:
// one evaluation per parameter, enough for dead-zone limits; with per-part blocks one part's block
// per rotation parameter (Apply changes that part's rotation alone, so the other rows are exactly
// 0). `step` (zeros) and `stepped` are scratch.
void PriorJacobian(const PoseParameterization& parameterization,
                   const PoseResiduals& prior,
                   const BodyPose& pose,
                   const Eigen::VectorXd& at_pose,
                   Eigen::VectorXd* step,
                   Eigen::VectorXd* stepped,
                   Eigen::Ref<Eigen::MatrixXd> jacobian) {
  if (!prior.evaluate_part) {
    for (int c = 0; c < jacobian.cols(); ++c) {
      (*step)(c) = kPriorStep;
      prior.evaluate(parameterization.Apply(pose, *step), stepped->data());
      (*step)(c) = 0;
      jacobian.col(c) = (*stepped - at_pose) / kPriorStep;
    }
    return;
  }
  jacobian.setZero();
  for (int i = 0; i < kNumParts; ++i) {
    const auto [first, rows] = prior.blocks[i];
    for (int a = 0; a < 3 && rows > 0; ++a) {
      const int c = parameterization.rotation_column(PartAt(i), a);
      if (c < 0) continue;
      (*step)(c) = kPriorStep;
      prior.evaluate_part(
          PartAt(i), parameterization.Apply(pose, *step).rotation[i], stepped->data());
      (*step)(c) = 0;
      jacobian.block(first, c, rows, 1) =
          (stepped->head(rows) - at_pose.segment(first, rows)) / kPriorStep;
    }
  }
}

}  // namespace

void DlsIkOptions::Check() const {
  VMOCAP_CHECK(max_iterations >= 0) << "DlsIkOptions::max_iterations = " << max_iterations;
  VMOCAP_CHECK(damping > 0) << "DlsIkOptions::damping = " << damping;
  VMOCAP_CHECK(tolerance_px >= 0) << "DlsIkOptions::tolerance_px = " << tolerance_px;
}

BodyPose SolveDampedLeastSquaresIk(const BodyModel& model,
                                   const PinholeCamera& camera,
                                   const BodyPose& pose,
                                   const DofMask& mask,
                                   const std::vector<PixelTarget>& targets,
                                   const DlsIkOptions& options,
                                   DlsIkSummary* summary,
                                   const std::vector<DepthTarget>& depths,
                                   const PoseResiduals* prior) {
  options.Check();
  const PoseParameterization parameterization(mask);
  const int n = parameterization.num_parameters();
  const int num_targets = static_cast<int>(targets.size());
  BodyPose current = pose;
  BodyKinematics k;
  VMOCAP_CHECK(!prior || (prior->count >= 0 && (prior->count == 0 || prior->evaluate)))
      << "SolveDampedLeastSquaresIk: a prior of " << prior->count << " residuals to evaluate";
  const int num_prior = prior ? prior->count : 0;
  Eigen::VectorXd prior_residual, trial_prior, stepped_prior(num_prior);
  Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
  double error = SquaredError(model, camera, current, targets, depths, prior, &prior_residual, &k);
  const double initial_error = error;
  double lambda2 = options.damping;
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_point_x(3, n);
  const int num_depths = static_cast<int>(depths.size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> J_other_x(3, n);
  const int num_rows = 2 * num_targets + num_depths + num_prior;
  Eigen::MatrixXd J(num_rows, n);
  Eigen::VectorXd residual(num_rows);
  int iteration = 0;
  for (; iteration < options.max_iterations && n > 0 && num_targets > 0; ++iteration) {
    for (int i = 0; i < num_targets; ++i) {
      const PixelTarget& t = targets[i];
      const Eigen::Vector3d p = k.ToCamera(t.part, t.point_in_part);
      parameterization.PointJacobian(model, k, t.part, p, J_point_x);
      J.middleRows<2>(2 * i) = t.weight * camera.ProjectJacobian(p) * J_point_x;
      residual.segment<2>(2 * i) = t.weight * (t.pixel - camera.Project(p));
    }
    for (int i = 0; i < num_depths; ++i) {
      const DepthTarget& d = depths[i];
      const Eigen::Vector3d a = k.ToCamera(d.part_a, d.point_a);
      const Eigen::Vector3d b = k.ToCamera(d.part_b, d.point_b);
      parameterization.PointJacobian(model, k, d.part_a, a, J_point_x);
      parameterization.PointJacobian(model, k, d.part_b, b, J_other_x);
      J.row(2 * num_targets + i) = d.weight * (J_other_x.row(2) - J_point_x.row(2));
      residual(2 * num_targets + i) = d.weight * (d.dz - (b.z() - a.z()));
    }
    if (num_prior > 0) {
      const int row = 2 * num_targets + num_depths;
      residual.segment(row, num_prior) = -prior_residual;
      PriorJacobian(parameterization,
                    *prior,
                    current,
                    prior_residual,
                    &step,
                    &stepped_prior,
                    J.middleRows(row, num_prior));
    }
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::VectorXd Jtr = J.transpose() * residual;
    bool improved = false;
    for (int attempt = 0; attempt < 30 && !improved; ++attempt) {
      Eigen::MatrixXd A = JtJ;
      A.diagonal().array() += lambda2;
      const Eigen::VectorXd dx = A.ldlt().solve(Jtr);
      const BodyPose trial = parameterization.Apply(current, dx);
      BodyKinematics trial_k;
      const double trial_error =
          SquaredError(model, camera, trial, targets, depths, prior, &trial_prior, &trial_k);
      if (std::isfinite(trial_error) && trial_error < error) {
        current = trial;
        k = trial_k;
        prior_residual.swap(trial_prior);
        error = trial_error;
        lambda2 = std::max(lambda2 * 0.3, 1e-6);
        improved = true;
      } else {
        lambda2 *= 10;
      }
    }
    if (!improved || std::sqrt(error / num_targets) < options.tolerance_px) break;
  }
  if (summary) {
    summary->iterations = iteration;
    summary->initial_rms_px = num_targets ? std::sqrt(initial_error / num_targets) : 0;
    summary->final_rms_px = num_targets ? std::sqrt(error / num_targets) : 0;
  }
  return current;
}

double DepthMiss(const BodyKinematics& kinematics, const DepthTarget& depth) {
  return depth.dz - (kinematics.ToCamera(depth.part_b, depth.point_b).z() -
                     kinematics.ToCamera(depth.part_a, depth.point_a).z());
}

}  // namespace vmocap
