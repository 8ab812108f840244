// SmoothTrajectory: one sparse factorisation (I + lambda D'D over the free frames) solved for every
// pose channel at once.
#include "vmocap/world/smoothing.h"

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "vmocap/core/error.h"

namespace vmocap {

void SmoothingOptions::Check() const {
  VMOCAP_CHECK(cutoff_hz > 0 && std::isfinite(cutoff_hz)) << "cutoff_hz " << cutoff_hz;
}

double SmoothingWeight(double cutoff_hz, double fps) {
  VMOCAP_CHECK(cutoff_hz > 0 && fps > 0) << cutoff_hz << " Hz at " << fps << " fps";
  const double w = std::min(std::numbers::pi, 2 * std::numbers::pi * cutoff_hz / fps);
  const double g = 2 - 2 * std::cos(w);
  return 1 / (g * g);
}

Trajectory SmoothTrajectory(const Trajectory& trajectory,
                            const std::vector<int>& pinned_frames,
                            double fps,
                            const SmoothingOptions& options) {
  options.Check();
  const int n = static_cast<int>(trajectory.poses.size());
  if (n < 3) return trajectory;
  const double lambda = SmoothingWeight(options.cutoff_hz, fps);

  // Channels: root x, y, z, then 4 quaternion components per part, on one hemisphere.
  constexpr int kChannels = 3 + 4 * kNumParts;
  Eigen::MatrixXd measured(n, kChannels);
  for (int i = 0; i < n; ++i) {
    const BodyPose& pose = trajectory.poses[i];
    measured.block<1, 3>(i, 0) = pose.root_position.transpose();
    for (int p = 0; p < kNumParts; ++p) {
      Eigen::Vector4d q = pose.rotation[p].coeffs();
      if (i > 0 && q.dot(measured.block<1, 4>(i - 1, 3 + 4 * p).transpose()) < 0) q = -q;
      measured.block<1, 4>(i, 3 + 4 * p) = q.transpose();
    }
  }

  std::vector<bool> pinned(n, false);
  for (int frame : pinned_frames) {
    const int i = frame - trajectory.first_frame;
    if (i >= 0 && i < n) pinned[i] = true;
  }
  std::vector<int> free_index(n, -1);
  int num_free = 0;
  for (int i = 0; i < n; ++i) {
    if (!pinned[i]) free_index[i] = num_free++;
  }
  if (num_free == 0) return trajectory;

  // (I + lambda D'D) restricted to the free frames; pinned frames move to the right-hand side.
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs(num_free, kChannels);
  for (int i = 0; i < n; ++i) {
    if (free_index[i] >= 0) {
      triplets.emplace_back(free_index[i], free_index[i], 1.0);
      rhs.row(free_index[i]) = measured.row(i);
    }
  }
  for (int c = 1; c + 1 < n; ++c) {  // second difference centred at c: x[c-1] - 2 x[c] + x[c+1]
    const int rows[3] = {c - 1, c, c + 1};
    const double coef[3] = {1, -2, 1};
    for (int a = 0; a < 3; ++a) {
      const int fa = free_index[rows[a]];
      if (fa < 0) continue;
      for (int b = 0; b < 3; ++b) {
        const double v = lambda * coef[a] * coef[b];
        const int fb = free_index[rows[b]];
        if (fb >= 0) {
          triplets.emplace_back(fa, fb, v);
        } else {
          rhs.row(fa) -= v * measured.row(rows[b]);
        }
      }
    }
  }
  Eigen::SparseMatrix<double> system(num_free, num_free);
  system.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(system);
  VMOCAP_CHECK(solver.info() == Eigen::Success) << "smoothing system of " << num_free << " frames";
  const Eigen::MatrixXd smoothed = solver.solve(rhs);

  Trajectory out = trajectory;
  for (int i = 0; i < n; ++i) {
    if (free_index[i] < 0) continue;
    const Eigen::RowVectorXd x = smoothed.row(free_index[i]);
    BodyPose& pose = out.poses[i];
    pose.root_position = x.segment<3>(0).transpose();
    for (int p = 0; p < kNumParts; ++p) {
      const Eigen::Vector4d q = x.segment<4>(3 + 4 * p).transpose();
      pose.rotation[p].coeffs() = q.normalized();
    }
  }
  return out;
}

}  // namespace vmocap
