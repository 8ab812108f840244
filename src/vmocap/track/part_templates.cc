// Part templates: cutting a point's rotated, outline-masked templates and locating them in a frame.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "vmocap/core/angles.h"
#include "vmocap/track/template_tracker_internal.h"

namespace vmocap::track_internal {
namespace {

// Samples the part at `anchor` (pixels) seen at image angle `angle` in `gray`, rotated by
// `rotation` radians: pixel d of the (2 half + 1)^2 result shows the image at anchor +
// R(-rotation) (d - (half, half)). Writes the outline's spans (pixels whose source lies inside the
// image) to `spans`. `gray` may be a piece of the image: its pixel (0, 0) is the image's `origin`,
// `anchor` is in its coordinates, and `image` is the whole image's size.
cv::Mat CutRotated(const cv::Mat& gray,
                   const Eigen::Vector2d& anchor,
                   double angle,
                   double rotation,
                   const Outline& outline,
                   int half,
                   TemplateSpans* spans,
                   const cv::Point& origin = {0, 0},
                   cv::Size image = {}) {
  if (image.empty()) image = gray.size();
  const double c = std::cos(rotation), s = std::sin(rotation);
  // Inverse map: source = anchor + R(-rotation) (d - half).
  const cv::Mat map = (cv::Mat_<double>(2, 3) << c,
                       s,
                       anchor.x() - c * half - s * half,
                       -s,
                       c,
                       anchor.y() + s * half - c * half);
  const int side = 2 * half + 1;
  cv::Mat out;
  cv::warpAffine(gray,
                 out,
                 map,
                 cv::Size(side, side),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REPLICATE);
  // A pixel belongs to the outline when its point in the part frame (image offset turned back by
  // the part's angle at the match, angle + rotation) lies in the outline; it counts only when its
  // source is inside the image (clipping a convex outline by the image keeps one span per row).
  const double pc = std::cos(angle + rotation), ps = std::sin(angle + rotation);
  spans->begin.assign(side, 0);
  spans->end.assign(side, 0);
  for (int y = 0; y < side; ++y) {
    int first = -1, last = -1;
    for (int x = 0; x < side; ++x) {
      const Eigen::Vector2d d(x - half, y - half);
      const Eigen::Vector2d part(pc * d.x() + ps * d.y(), -ps * d.x() + pc * d.y());
      const Eigen::Vector2d source(
          map.at<double>(0, 0) * x + map.at<double>(0, 1) * y + map.at<double>(0, 2),
          map.at<double>(1, 0) * x + map.at<double>(1, 1) * y + map.at<double>(1, 2));
      const double sx = source.x() + origin.x, sy = source.y() + origin.y;
      const bool inside = sx >= 0 && sy >= 0 && sx <= image.width - 1 && sy <= image.height - 1;
      if (!inside || !outline.Contains(part)) continue;
      if (first < 0) first = x;
      last = x;
    }
    if (first >= 0) {
      spans->begin[y] = first;
      spans->end[y] = last + 1;
    }
  }
  return out;
}

}  // namespace

TemplateSet::TemplateSet(const cv::Mat& gray,
                         const Eigen::Vector2d& anchor,
                         double angle,
                         const Outline& outline,
                         const TemplateTrackerOptions& options)
    : base_angle(WrapAngle(angle)), half(TemplateHalf(outline)), outline_(outline) {
  const int count =
      std::max(4, static_cast<int>(std::lround(360.0 / options.templates.angle_step_deg)));
  step = 2 * std::numbers::pi / count;
  rotations_.resize(count);
  // Every source pixel a rotation samples (bilinearly) lies within this of the anchor.
  const int reach = static_cast<int>(std::ceil(half * std::sqrt(2.0))) + 2;
  const cv::Rect around = cv::Rect(static_cast<int>(std::floor(anchor.x())) - reach,
                                   static_cast<int>(std::floor(anchor.y())) - reach,
                                   2 * reach + 2,
                                   2 * reach + 2) &
                          cv::Rect(0, 0, gray.cols, gray.rows);
  if (around.empty()) {
    source_ = gray.clone();  // the anchor is far outside the image: keep all of it (never hit in
                             // practice: seeds and matches lie inside)
  } else {
    source_ = gray(around).clone();
    origin_ = around.tl();
  }
  anchor_in_source_ = anchor - Eigen::Vector2d(origin_.x, origin_.y);
  image_ = gray.size();
}

int TemplateSet::Index(double angle) const {
  const int k = static_cast<int>(std::lround(WrapAngle(angle - base_angle) / step));
  return ((k % count()) + count()) % count();
}

const TemplateSet::Rotation& TemplateSet::At(int k) const {
  std::optional<Rotation>& r = rotations_[k];
  if (!r) {
    r.emplace();
    r->pixels = CutRotated(source_,
                           anchor_in_source_,
                           base_angle,
                           k * step,
                           outline_,
                           half,
                           &r->spans,
                           origin_,
                           image_);
    r->pixel_count = r->spans.Pixels();
  }
  return *r;
}

TemplateSet CutTemplates(const cv::Mat& gray,
                         const Eigen::Vector2d& anchor,
                         double angle,
                         const Outline& outline,
                         const TemplateTrackerOptions& options) {
  TemplateSet set(gray, anchor, angle, outline, options);
  const TemplateSet::Rotation& unrotated = set.At(0);
  // Texture: the unrotated template against the image displaced by +-shift along x and y.
  const int shift = std::max(
      1, static_cast<int>(std::lround(options.residual.texture_shift_fraction * outline.radius)));
  double sum = 0;
  for (const Eigen::Vector2d& d : {Eigen::Vector2d(shift, 0),
                                   Eigen::Vector2d(-shift, 0),
                                   Eigen::Vector2d(0, shift),
                                   Eigen::Vector2d(0, -shift)}) {
    TemplateSpans unused;
    const cv::Mat moved =
        CutRotated(gray, anchor + d, set.base_angle, 0, outline, set.half, &unused);
    sum += SadAt(moved, unrotated.pixels, unrotated.spans, 0, 0);
  }
  // A flat template cannot be localised; the floor (2 grey levels per pixel, above coding noise)
  // keeps the ratio finite, and such a template is then lost at the first real change.
  set.texture = std::max(sum / (4.0 * std::max(1, unrotated.pixel_count)), 2.0);
  return set;
}

namespace {

// Returns the window of `gray` with top-left (x0, y0) and the given size, the image's border
// pixels replicated where it reaches outside (so a part near the border can still be matched).
cv::Mat PaddedWindow(const cv::Mat& gray, int x0, int y0, int width, int height) {
  const cv::Rect wanted(x0, y0, width, height);
  const cv::Rect inside = wanted & cv::Rect(0, 0, gray.cols, gray.rows);
  if (inside == wanted) return gray(wanted);
  cv::Mat out;
  if (inside.empty()) {
    // Nothing of the window is in the image: the caller reports the point lost before matching.
    out = cv::Mat(height, width, CV_8UC1, cv::Scalar(0));
    return out;
  }
  cv::copyMakeBorder(gray(inside),
                     out,
                     inside.y - y0,
                     y0 + height - inside.y - inside.height,
                     inside.x - x0,
                     x0 + width - inside.x - inside.width,
                     cv::BORDER_REPLICATE);
  return out;
}

bool InImage(const Eigen::Vector2d& p, const cv::Mat& gray) {
  return p.x() >= 0 && p.y() >= 0 && p.x() <= gray.cols - 1 && p.y() <= gray.rows - 1;
}

}  // namespace

Located Locate(const cv::Mat& gray,
               const TemplateSet& set,
               const Eigen::Vector2d& predicted_point,
               double predicted_angle,
               int radius,
               int angle_steps,
               double motion_prior) {
  Located located;
  if (!InImage(predicted_point, gray)) return located;  // gone beyond the border: lost
  const int side = 2 * set.half + 1;
  // The window's candidate (radius, radius) puts the anchor at the predicted pixel.
  const int cx = static_cast<int>(std::lround(predicted_point.x())) - set.half;
  const int cy = static_cast<int>(std::lround(predicted_point.y())) - set.half;
  const cv::Mat window =
      PaddedWindow(gray, cx - radius, cy - radius, side + 2 * radius, side + 2 * radius);
  const int centre_k = set.Index(predicted_angle);
  const int steps = std::min(angle_steps, set.count() / 2 - 1);
  // Scores (SAD plus motion penalty) and SADs per angle, in units of the template's texture.
  std::vector<double> ratio(2 * steps + 1, kInfiniteResidual), sad_ratio = ratio;
  std::vector<Eigen::Vector2d> refined(2 * steps + 1);
  int best = -1;
  for (int i = 0; i <= 2 * steps; ++i) {
    const int k = ((centre_k + i - steps) % set.count() + set.count()) % set.count();
    const TemplateSet::Rotation& rotation = set.At(k);
    if (rotation.pixel_count == 0) continue;
    const double unit = double(rotation.pixel_count) * set.texture;
    // A candidate at the search radius pays motion_prior times a misplacement's SAD.
    const double penalty = motion_prior * unit / std::max(1.0, double(radius) * radius);
    const SadMatch match =
        SsdaMatch(window, rotation.pixels, rotation.spans, {radius, radius}, penalty);
    ratio[i] = match.score / unit;
    sad_ratio[i] = match.sad / unit;
    refined[i] = match.refined;
    if (best < 0 || ratio[i] < ratio[best]) best = i;
  }
  if (best < 0) return located;
  // Sub-step angle: the vertex of the parabola through the neighbouring angles' best ratios.
  double offset = 0;
  if (best > 0 && best < 2 * steps && std::isfinite(ratio[best - 1]) &&
      std::isfinite(ratio[best + 1])) {
    const double curvature = ratio[best - 1] - 2 * ratio[best] + ratio[best + 1];
    if (curvature > 0)
      offset = std::clamp(0.5 * (ratio[best - 1] - ratio[best + 1]) / curvature, -0.5, 0.5);
  }
  const int k = ((centre_k + best - steps) % set.count() + set.count()) % set.count();
  located.point = Eigen::Vector2d(cx - radius, cy - radius) + refined[best] +
                  Eigen::Vector2d(set.half, set.half);
  located.angle = WrapAngle(set.base_angle + (k + offset) * set.step);
  located.residual_ratio = sad_ratio[best];
  located.inside = InImage(located.point, gray);
  return located;
}

}  // namespace vmocap::track_internal
