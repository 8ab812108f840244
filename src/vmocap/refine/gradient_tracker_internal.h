// Helpers shared by GradientTracker's .cc files (gradient_tracker.h): the parameter twists of a
// part and the robust residual scale. Not for use outside vmocap/refine.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "vmocap/body/body_model.h"

namespace vmocap::refine_internal {

inline constexpr int kMaxChainColumns = 18;  // 3 translations + 3 rotations at <= 5 chain joints
using Twists = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxChainColumns>;

// Writes the twists (v, w) of every parameter column acting on `part` (its chain's active DOFs)
// to `twists` and their parameter columns to `columns`; returns their number.
inline int PartTwists(const BodyModel& model,
                      const PoseParameterization& param,
                      const BodyKinematics& kinematics,
                      Part part,
                      Twists* twists,
                      std::array<int, kMaxChainColumns>* columns) {
  twists->resize(6, kMaxChainColumns);
  int n = 0;
  for (int a = 0; a < 3; ++a) {
    if (const int c = param.translation_column(a); c >= 0) {
      twists->col(n).setZero();
      (*twists)(a, n) = 1.0;
      (*columns)[n++] = c;
    }
  }
  for (Part j : model.chain(part)) {
    const Eigen::Vector3d& o = kinematics.joint_position[Index(j)];
    for (int a = 0; a < 3; ++a) {
      if (const int c = param.rotation_column(j, a); c >= 0) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(a);
        twists->col(n) << o.cross(e), e;
        (*columns)[n++] = c;
      }
    }
  }
  twists->conservativeResize(6, n);
  return n;
}

// The residual scale sigma of `pixels` (gray levels): 1.4826 times their median absolute residual
// (sigma for Gaussian noise), at least `floor`. Uses `scratch` for the median; writes the sum of
// the absolute residuals to `sum_abs` when given.
template <typename Pixels>
double ResidualScale(const Pixels& pixels,
                     double floor,
                     std::vector<float>* scratch,
                     double* sum_abs = nullptr) {
  const int n = static_cast<int>(pixels.size());
  scratch->resize(n);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    (*scratch)[i] = std::abs(pixels[i].residual);
    sum += (*scratch)[i];
  }
  if (sum_abs) *sum_abs = sum;
  if (n == 0) return floor;
  std::nth_element(scratch->begin(), scratch->begin() + n / 2, scratch->end());
  return std::max(floor, 1.4826 * (*scratch)[n / 2]);
}

}  // namespace vmocap::refine_internal
