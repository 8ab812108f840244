// GradientTracker's limb angle search: each limb part turned about the optical axis at its joint to
// the angle where its subtree's pixels fit the reference appearance best
// (RefineOptions::LimbSearch).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "vmocap/refine/gradient_tracker.h"
#include "vmocap/refine/gradient_tracker_internal.h"

namespace vmocap {

using refine_internal::ResidualScale;

bool GradientTracker::SearchLimbAngles(const ImagePyramid& target, int level, BodyPose* pose) {
  BodyKinematics kinematics;
  ForwardKinematics(model_, *pose, &kinematics);
  CollectPixels(target, level, kinematics);
  const int n = static_cast<int>(pixels_.size());
  if (n == 0) return false;
  // Tukey's cost, normalised to 0..1 per pixel, at the whole model's residual scale (most of the
  // body fits at the solved pose), but at least limb_search.min_scale: the solve's own scale on
  // synthetic clips is the 2 gray-level floor, and at that scale every pixel of a limb a pixel off
  // is an outlier, so the cost has a one-step-wide dip and the search lands on stripe aliases.
  const double sigma =
      ResidualScale(pixels_,
                    std::max(options_.solve.min_robust_scale, options_.limb_search.min_scale),
                    &scratch_);
  const double inv_c = 1.0 / (4.685 * sigma);
  const PinholeCamera cam = LevelCamera(camera_, level);
  const cv::Mat& image = target.image(level);
  const double max_u = image.cols - 1, max_v = image.rows - 1;
  std::vector<const Pixel*> subtree;
  // Sum of the cost over `subtree` with the model at `k`; a point that leaves the image costs 1.
  const auto cost = [&](const BodyKinematics& k) {
    double sum = 0;
    for (const Pixel* px : subtree) {
      const Eigen::Vector3d p =
          k.ToCamera(PartAt(px->part), Eigen::Vector3d(px->local[0], px->local[1], px->local[2]));
      const Eigen::Vector2d uv = p.z() > 0 ? cam.Project(p) : Eigen::Vector2d(-1, -1);
      if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() <= max_u && uv.y() <= max_v)) {
        sum += 1;
        continue;
      }
      const double r =
          SampleBilinear(image, static_cast<float>(uv.x()), static_cast<float>(uv.y())) -
          px->appearance;
      const double a = std::min(std::abs(r) * inv_c, 1.0), t = 1.0 - a * a;
      sum += 1.0 - t * t * t;
    }
    return sum;
  };
  const double search_start = ThreadCpuSeconds();
  const int steps =
      static_cast<int>(options_.limb_search.range_deg / options_.limb_search.step_deg);
  const double step_rad = options_.limb_search.step_deg * std::numbers::pi / 180.0;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(param_.num_parameters());
  bool moved = false;
  // Upper part first (its subtree turns rigidly), then the lower part from there, from the solved
  // pose (R23).
  for (Part upper : {Part::kLUpperArm, Part::kRUpperArm, Part::kLThigh, Part::kRThigh}) {
    for (const Part joint : {upper, PartAt(Index(upper) + 1)}) {
      const int column = param_.rotation_column(joint, 2);  // about the optical axis
      if (column < 0) continue;
      std::array<bool, kNumParts> below{};  // the parts `joint` turns
      for (int p = 0; p < kNumParts; ++p) {
        const std::vector<Part>& chain = model_.chain(PartAt(p));
        below[p] = std::find(chain.begin(), chain.end(), joint) != chain.end();
      }
      subtree.clear();
      for (const Pixel& px : pixels_) {
        if (below[px.part]) subtree.push_back(&px);
      }
      if (static_cast<int>(subtree.size()) < options_.solve.min_part_pixels) continue;
      ForwardKinematics(model_, *pose, &kinematics);
      const double start = cost(kinematics);
      double best = start;
      BodyPose best_pose = *pose;
      for (int s = -steps; s <= steps; ++s) {
        if (s == 0) continue;
        x[column] = s * step_rad;
        const BodyPose candidate = param_.Apply(*pose, x);
        ForwardKinematics(model_, candidate, &kinematics);
        if (const double value = cost(kinematics); value < best) {
          best = value;
          best_pose = candidate;
        }
      }
      x[column] = 0;
      if (best < (1.0 - options_.limb_search.min_gain) * start) {
        *pose = best_pose;
        moved = true;
      }
    }
  }
  times_.limb_search_s += ThreadCpuSeconds() - search_start;
  return moved;
}

}  // namespace vmocap
