// GradientTracker's Gauss-Newton level solver: Huber-weighted normal equations from the pixels'
// s-vectors, the prior toward the given pose, coarse to fine; and PoseOffset.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "vmocap/refine/gradient_tracker.h"
#include "vmocap/refine/gradient_tracker_internal.h"

namespace vmocap {

using refine_internal::kMaxChainColumns;
using refine_internal::PartTwists;
using refine_internal::ResidualScale;
using refine_internal::Twists;

namespace {

// Approximate image motion (full-resolution pixels) per unit of each parameter: f / z for a
// translation, f * lever / z for a rotation, lever = the part's segment length (at least 0.1 m).
// Scales the prior and the convergence test so both are in pixels.
Eigen::VectorXd PixelsPerUnit(const BodyModel& model,
                              const PoseParameterization& param,
                              const PinholeCamera& camera,
                              const BodyPose& pose) {
  const double f_over_z = 0.5 * (camera.fx + camera.fy) / std::max(pose.root_position.z(), 0.1);
  Eigen::VectorXd scale(param.num_parameters());
  for (int a = 0; a < 3; ++a) {
    if (const int c = param.translation_column(a); c >= 0) scale[c] = f_over_z;
  }
  for (int i = 0; i < kNumParts; ++i) {
    const double lever = std::max(model.end_in_part(PartAt(i)).norm(), 0.1);
    for (int a = 0; a < 3; ++a) {
      if (const int c = param.rotation_column(PartAt(i), a); c >= 0) scale[c] = f_over_z * lever;
    }
  }
  return scale;
}

Eigen::Vector3d LogRotation(const Eigen::Matrix3d& rotation) {
  const Eigen::AngleAxisd aa(rotation);
  return aa.angle() * aa.axis();
}

// The Huber weight of a residual `r_over_sigma` scale units off: quadratic within 1.345 sigma,
// linear beyond (R1).
double HuberWeight(double r_over_sigma) {
  const double a = std::abs(r_over_sigma);
  constexpr double k = 1.345;
  return a <= k ? 1.0 : k / a;
}

}  // namespace

Eigen::VectorXd PoseOffset(const PoseParameterization& param,
                           const BodyModel& model,
                           const BodyPose& from,
                           const BodyPose& to) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(param.num_parameters());
  for (int a = 0; a < 3; ++a) {
    if (const int c = param.translation_column(a); c >= 0) {
      x[c] = to.root_position[a] - from.root_position[a];
    }
  }
  // Apply rotates part i by exp(w) in camera axes after its ancestors reached `to`:
  // camera_from_part_to = exp(w) * camera_from_parent_to * from.rotation[i].
  BodyKinematics k_to;
  ForwardKinematics(model, to, &k_to);
  for (int i = 0; i < kNumParts; ++i) {
    const std::optional<Part> parent = ParentOf(PartAt(i));
    const Eigen::Matrix3d parent_to =
        parent ? k_to.camera_from_part[Index(*parent)] : Eigen::Matrix3d::Identity();
    const Eigen::Vector3d w = LogRotation(
        k_to.camera_from_part[i] * (parent_to * from.rotation[i].toRotationMatrix()).transpose());
    for (int a = 0; a < 3; ++a) {
      if (const int c = param.rotation_column(PartAt(i), a); c >= 0) x[c] = w[a];
    }
  }
  return x;
}

void GradientTracker::AddObservations(const std::vector<PixelTarget>& observations,
                                      const BodyKinematics& kinematics,
                                      double level_scale,
                                      std::array<Eigen::Matrix<double, 6, 6>, kNumParts>* S,
                                      std::array<Eigen::Matrix<double, 6, 1>, kNumParts>* bs,
                                      std::array<bool, kNumParts>* has_terms) const {
  // Each observation is two equations like a pixel's (file comment of gradient_tracker.h): the
  // projection's x and y, in level pixels, with g the projection's gradient along that axis. Its
  // weight in gray levels squared per level pixel squared matches the pixels' sum, which also
  // shrinks 4x a level.
  const double huber_level_px = options_.solve.observation_huber_px * level_scale;
  const double fx = camera_.fx * level_scale, fy = camera_.fy * level_scale;
  for (const PixelTarget& o : observations) {
    if (o.weight <= 0) continue;
    const Eigen::Vector3d p = kinematics.ToCamera(o.part, o.point_in_part);
    if (p.z() <= 1e-6) continue;
    const double inv_z = 1.0 / p.z();
    const Eigen::Vector2d error =
        level_scale * (camera_.Project(p) - o.pixel);  // level pixels, current minus observed
    const double distance = error.norm();
    const double robust = distance <= huber_level_px ? 1.0 : huber_level_px / distance;
    const double w = options_.solve.observation_weight * o.weight * robust;
    const int part = Index(o.part);
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector3d g = Eigen::Vector3d::Zero();  // d(projection[axis]) / d(point)
      g[axis] = (axis == 0 ? fx : fy) * inv_z;
      g.z() = -(axis == 0 ? fx * p.x() : fy * p.y()) * inv_z * inv_z;
      Eigen::Matrix<double, 6, 1> sv;
      sv << g, p.cross(g);
      (*S)[part].selfadjointView<Eigen::Lower>().rankUpdate(sv, w);
      (*bs)[part] += (w * error[axis]) * sv;
    }
    (*has_terms)[part] = true;
  }
}

Eigen::Vector3d GradientTracker::Segment(const BodyKinematics& kinematics, int part) const {
  return kinematics.ToCamera(PartAt(part), model_.end_in_part(PartAt(part))) -
         kinematics.joint_position[part];
}

std::array<double, kNumParts> GradientTracker::SegmentDepths(
    const BodyKinematics& kinematics) const {
  std::array<double, kNumParts> depth{};
  for (int i = 0; i < kNumParts; ++i) depth[i] = Segment(kinematics, i).z();
  return depth;
}

void GradientTracker::AddDepthHold(const BodyKinematics& kinematics,
                                   const std::array<double, kNumParts>& prior_depth,
                                   double level_scale,
                                   std::array<Eigen::Matrix<double, 6, 6>, kNumParts>* S,
                                   std::array<Eigen::Matrix<double, 6, 1>, kNumParts>* bs,
                                   std::array<bool, kNumParts>* has_terms) const {
  // Each part's segment keeps the depth its end has behind its start in the prior pose: the one
  // thing the image gradients hardly see. The waist (the root) is left out: its lean moves the
  // whole body and the pixels see it. Residual: the depth difference in level pixels (times
  // f / z); a rotation w of the part changes it by w . (d x e_z), d the segment.
  const double weight = options_.solve.depth_hold_weight;
  const double f = 0.5 * (camera_.fx + camera_.fy) * level_scale;
  for (int i = 1; i < kNumParts; ++i) {
    if (!(part_mask_ & (1u << i))) continue;
    const Eigen::Vector3d d = Segment(kinematics, i);
    const double z = kinematics.joint_position[i].z();
    if (d.squaredNorm() < 1e-8 || z <= 1e-6) continue;
    const double px_per_m = f / z;
    const double error = px_per_m * (d.z() - prior_depth[i]);
    Eigen::Matrix<double, 6, 1> sv;
    sv << Eigen::Vector3d::Zero(), px_per_m * d.cross(Eigen::Vector3d::UnitZ());
    (*S)[i].selfadjointView<Eigen::Lower>().rankUpdate(sv, weight);
    (*bs)[i] += (weight * error) * sv;
    (*has_terms)[i] = true;
  }
}

void GradientTracker::SolveLevels(const ImagePyramid& target,
                                  const BodyPose& prior,
                                  const std::vector<PixelTarget>* observations,
                                  int top_level,
                                  int bottom_level,
                                  BodyPose* pose,
                                  StepSummary* out) {
  StepSummary& summary = *out;
  const int n_params = param_.num_parameters();
  const Eigen::VectorXd pixels_per_unit = PixelsPerUnit(model_, param_, camera_, prior);
  const Eigen::VectorXd prior_diagonal =
      options_.solve.prior_weight * pixels_per_unit.array().square();

  BodyKinematics kinematics;
  const bool depth_hold = options_.solve.depth_hold_weight > 0;
  std::array<double, kNumParts> prior_depth{};
  if (depth_hold) {
    ForwardKinematics(model_, prior, &kinematics);
    prior_depth = SegmentDepths(kinematics);
  }
  Eigen::MatrixXd H(n_params, n_params);
  Eigen::VectorXd gradient(n_params);
  std::array<Eigen::Matrix<double, 6, 6>, kNumParts> S;
  std::array<Eigen::Matrix<double, 6, 1>, kNumParts> bs;
  std::array<int, kNumParts> counts;
  Twists twists;
  std::array<int, kMaxChainColumns> columns;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(n_params);

  for (int level = top_level; level >= bottom_level; --level) {
    const double level_scale = std::ldexp(1.0, -level);  // level pixels per full-resolution pixel
    bool level_converged = false;
    for (int iteration = 0; iteration < options_.solve.max_iterations; ++iteration) {
      ForwardKinematics(model_, *pose, &kinematics);
      // Rasterised once per level; later iterations move that level's surface points with the
      // pose (occlusion changes are picked up on the next level; R3).
      if (iteration == 0) {
        CollectPixels(target, level, kinematics);
      } else {
        UpdatePixels(target, level, kinematics);
      }
      const double start = ThreadCpuSeconds();
      const int n = static_cast<int>(pixels_.size());
      double sum_abs = 0;
      const double sigma =
          ResidualScale(pixels_, options_.solve.min_robust_scale, &scratch_, &sum_abs);
      for (int p = 0; p < kNumParts; ++p) {
        S[p].setZero();
        bs[p].setZero();
        counts[p] = 0;
      }
      int inliers = 0;
      const double inv_sigma = 1.0 / sigma;
      for (const Pixel& px : pixels_) {
        const double w = HuberWeight(px.residual * inv_sigma);
        if (w >= 0.5) ++inliers;
        if (w <= 0) continue;
        const Eigen::Map<const Eigen::Matrix<float, 6, 1>> s(px.s);
        const Eigen::Matrix<double, 6, 1> sd = s.cast<double>();
        S[px.part].selfadjointView<Eigen::Lower>().rankUpdate(sd, w);
        bs[px.part] += (w * px.residual) * sd;
        ++counts[px.part];
      }
      std::array<bool, kNumParts> has_terms{};
      if (observations)
        AddObservations(*observations, kinematics, level_scale, &S, &bs, &has_terms);
      if (depth_hold) AddDepthHold(kinematics, prior_depth, level_scale, &S, &bs, &has_terms);
      const double accumulated = ThreadCpuSeconds();
      times_.accumulate_s += (accumulated - start);

      // Normal equations: the data term sums over pixels (gray levels squared); the prior is
      // prior_weight per squared full-resolution pixel of departure, scaled with the pixel count of
      // the level (4x fewer pixels per level) so its balance with the data is the same on every
      // level.
      H.setZero();
      gradient.setZero();
      for (int p = 0; p < kNumParts; ++p) {
        if (counts[p] == 0 && !has_terms[p]) continue;
        const int k = PartTwists(model_, param_, kinematics, PartAt(p), &twists, &columns);
        const Eigen::Matrix<double, 6, 6> Sp = S[p].selfadjointView<Eigen::Lower>();
        const Eigen::
            Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxChainColumns, kMaxChainColumns>
                Hp = twists.transpose() * Sp * twists;
        const Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxChainColumns, 1> gp =
            twists.transpose() * bs[p];
        for (int r = 0; r < k; ++r) {
          gradient[columns[r]] += gp[r];
          for (int c = 0; c < k; ++c) H(columns[r], columns[c]) += Hp(r, c);
        }
      }
      // A part's rotation is seen by the pixels of its subtree. Where they are too few on this
      // level (small parts on coarse levels), hold the rotation (heavy damping: it keeps its
      // current value and is solved on a finer level), so a few blurred pixels cannot throw it off.
      std::array<int, kNumParts> subtree_pixels = counts;
      SumOverSubtrees(&subtree_pixels);
      const Eigen::VectorXd offset = PoseOffset(param_, model_, prior, *pose);
      const Eigen::VectorXd level_prior = prior_diagonal * (level_scale * level_scale);
      H.diagonal() += level_prior;
      gradient += level_prior.cwiseProduct(offset);
      for (int i = 0; i < kNumParts; ++i) {
        if (subtree_pixels[i] >= options_.solve.min_part_pixels) continue;
        for (int a = 0; a < 3; ++a) {
          if (const int c = param_.rotation_column(PartAt(i), a); c >= 0)
            H(c, c) += 1e6 * (1.0 + H(c, c));
        }
      }
      ldlt.compute(H);
      const Eigen::VectorXd x = -ldlt.solve(gradient);
      times_.solve_s += (ThreadCpuSeconds() - accumulated);
      if (!x.allFinite()) break;
      *pose = param_.Apply(*pose, x);

      ++summary.iterations;
      summary.num_pixels = n;
      summary.residual = n > 0 ? sum_abs / n : 0.0;
      summary.inlier_fraction = n > 0 ? static_cast<double>(inliers) / n : 0.0;
      const double max_motion_px =
          (x.array().abs() * pixels_per_unit.array()).maxCoeff() * level_scale;
      if (max_motion_px < options_.solve.convergence_px) {
        level_converged = true;
        break;
      }
    }
    if (level == bottom_level) summary.converged = level_converged;
  }
}

}  // namespace vmocap
