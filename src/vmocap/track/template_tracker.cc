#include "vmocap/track/template_tracker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "vmocap/core/error.h"
#include "vmocap/core/parallel.h"
#include "vmocap/core/progress.h"
#include "vmocap/image/gray.h"

namespace vmocap {
namespace {

const std::array<std::string, kNumTrackedPoints> kPointNames = {
    "head", "l_hand", "r_hand", "l_foot", "r_foot"};
const std::array<std::string, 3> kStateNames = {"tracked", "lost", "keyframe"};

constexpr double kInfiniteResidual = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// Wraps an angle to (-pi, pi].
double WrapAngle(double angle) {
  angle = std::remainder(angle, 2 * kPi);
  return angle <= -kPi ? angle + 2 * kPi : angle;
}

// A part's outline in its own frame (x along the anchor segment from -> to, anchor at the origin,
// pixels): the points within `radius` of the segment q0..q1 on the x axis.
struct Outline {
  double x0 = 0, x1 = 0;  // segment ends along the axis
  double radius = 0;
  // The largest distance of an outline point from the anchor.
  double Extent() const { return std::max(std::abs(x0), std::abs(x1)) + radius; }
  bool Contains(const Eigen::Vector2d& q) const {
    const double x = std::clamp(q.x(), x0, x1);
    return (q - Eigen::Vector2d(x, 0)).squaredNorm() <= radius * radius;
  }
};

// The outline of `point` for an anchor segment of `length` pixels, in the body model's proportions
// (BodyDimensions::ForHeight): the hand with the end of the forearm (its most textured, least
// deforming part), the foot with the heel, the head as a disc around the face.
Outline OutlineOf(TrackedPoint point, double length, const TemplateTrackerOptions& options) {
  const double fraction = AnchorOf(point).fraction;
  // Along the segment, in units of its length: [begin, end] and the radius.
  double begin = fraction, end = fraction, radius = 0.38;  // head: a disc
  if (point == TrackedPoint::kLHand || point == TrackedPoint::kRHand) {
    begin = -0.4, end = 0.9, radius = 0.17;
  } else if (point == TrackedPoint::kLFoot || point == TrackedPoint::kRFoot) {
    begin = -0.25, end = 1.0, radius = 0.15;
  }
  Outline outline;
  outline.x0 = (begin - fraction) * length;
  outline.x1 = (end - fraction) * length;
  outline.radius = radius * length + options.edge_margin_px;
  return outline;
}

// Half the side of the square window that holds `outline` at any rotation, pixels.
int TemplateHalf(const Outline& outline) {
  return static_cast<int>(std::ceil(outline.Extent())) + 1;
}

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

// A point's templates, cut around its anchor in one image: the part seen at the cut's angle and
// rotated about the anchor in steps of the option's angle step through the full turn. Template k
// shows the part at image angle base_angle + k * step; its pixel (half, half) is the anchor. A
// frame searches a few angles of the turn, so each rotation is cut when first asked for, from a
// copy of the image around the anchor (re-cutting all of them after every good match was 85% of
// the model-guided matching's time).
class TemplateSet {
 public:
  // One rotation's template.
  struct Rotation {
    cv::Mat pixels;       // CV_8UC1
    TemplateSpans spans;  // the outline's pixels inside the cut image
    int pixel_count = 0;  // spans.Pixels()
  };

  // The templates of the part at `anchor` with image angle `angle` in `gray`.
  TemplateSet(const cv::Mat& gray,
              const Eigen::Vector2d& anchor,
              double angle,
              const Outline& outline,
              const TemplateTrackerOptions& options)
      : base_angle(WrapAngle(angle)), half(TemplateHalf(outline)), outline_(outline) {
    const int count = std::max(4, static_cast<int>(std::lround(360.0 / options.angle_step_deg)));
    step = 2 * kPi / count;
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

  double base_angle = 0;  // radians
  double step = 0;        // radians
  int half = 0;           // templates are (2 half + 1) pixels square
  double texture = 1;     // mean absolute difference per pixel of a misplacement (gray levels)

  int count() const { return static_cast<int>(rotations_.size()); }
  int Index(double angle) const {
    const int k = static_cast<int>(std::lround(WrapAngle(angle - base_angle) / step));
    return ((k % count()) + count()) % count();
  }
  // Returns rotation k (0 <= k < count()), cutting it on first use.
  const Rotation& At(int k) const {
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

 private:
  Outline outline_;
  cv::Mat source_;  // the image around the anchor
  cv::Point origin_{0, 0};
  Eigen::Vector2d anchor_in_source_{0, 0};
  cv::Size image_;
  mutable std::vector<std::optional<Rotation>> rotations_;
};

// Cuts the templates of a part at `anchor` with image angle `angle` in `gray`.
TemplateSet CutTemplates(const cv::Mat& gray,
                         const Eigen::Vector2d& anchor,
                         double angle,
                         const Outline& outline,
                         const TemplateTrackerOptions& options) {
  TemplateSet set(gray, anchor, angle, outline, options);
  const TemplateSet::Rotation& unrotated = set.At(0);
  // Texture: the unrotated template against the image displaced by +-shift along x and y.
  const int shift =
      std::max(1, static_cast<int>(std::lround(options.texture_shift_fraction * outline.radius)));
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

// The outcome of matching a point's templates near a predicted position and angle.
struct Located {
  bool inside = false;                        // the predicted and matched anchors are in the image
  Eigen::Vector2d point{0, 0};                // matched anchor (pixels)
  double angle = 0;                           // matched image angle of the part (radians)
  double residual_ratio = kInfiniteResidual;  // mean abs difference per pixel / texture
};

bool InImage(const Eigen::Vector2d& p, const cv::Mat& gray) {
  return p.x() >= 0 && p.y() >= 0 && p.x() <= gray.cols - 1 && p.y() <= gray.rows - 1;
}

Located Locate(const cv::Mat& gray,
               const TemplateSet& set,
               const Eigen::Vector2d& predicted_point,
               double predicted_angle,
               int radius,
               int angle_steps,
               double motion_prior,
               SubpixelFit fit) {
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
        SsdaMatch(window, rotation.pixels, rotation.spans, {radius, radius}, penalty, fit);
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

// One direction of frame-to-frame tracking from a keyframe, a frame at a time (so a pass can run
// over frames held in memory or streamed from the video).
class PointPass {
 public:
  // The match in one frame. Where not tracked, point, angle and residual_ratio are those of the
  // best match of a re-detection, rejected by the pass alone but usable when the opposite pass
  // found the same place (residual infinite when there was no match inside the image).
  struct Observation {
    bool tracked = false;
    Eigen::Vector2d point{0, 0};
    double angle = 0;
    double residual_ratio = kInfiniteResidual;
  };

  PointPass(TrackedPoint point,
            TemplateSet keyframe_templates,
            const Outline& outline,
            const Eigen::Vector2d& start_point,
            double start_angle,
            double segment_length,
            const TemplateTrackerOptions& options)
      : current_(keyframe_templates),
        keyframe_(std::move(keyframe_templates)),
        outline_(outline),
        options_(options),
        point_(start_point),
        angle_(start_angle),
        length_(segment_length),
        motion_prior_(options.MotionPriorOf(point)) {}

  // Tracks the point into the next frame of the pass. `body_shift` is how far the body moved
  // since the previous frame of the pass (pixels; the head's track, zero when unknown): a lost
  // point is carried along with it.
  Observation Step(const cv::Mat& gray, const Eigen::Vector2d& body_shift) {
    // velocity_ is the point's own motion while tracked and its motion relative to the body
    // (decaying) while lost.
    const Eigen::Vector2d predicted =
        point_ + velocity_ + (lost_ ? body_shift : Eigen::Vector2d::Zero());
    const double predicted_angle = angle_ + angular_velocity_;
    int radius = static_cast<int>(std::ceil(options_.search_radius_fraction * length_ +
                                            options_.velocity_allowance * velocity_.norm()));
    radius = std::max(radius, options_.min_search_radius_px);
    if (lost_) {
      // Re-detection: the point has moved relative to the body since it was lost by an unknown
      // amount that grows with the time lost, and may have turned any way.
      radius = std::max(
          2 * radius,
          static_cast<int>(std::ceil(std::min(options_.lost_search_max_fraction,
                                              options_.lost_search_growth_fraction * frames_lost_) *
                                     length_)));
    }
    Located found = Locate(gray,
                           current_,
                           predicted,
                           predicted_angle,
                           radius,
                           options_.angle_search_steps * (lost_ ? 2 : 1),
                           lost_ ? 0.0 : motion_prior_,
                           options_.fit);
    const double threshold = lost_ ? options_.recover_residual_ratio : options_.lost_residual_ratio;
    const bool ok = found.inside && found.residual_ratio <= threshold;
    if (ok) Refresh(gray, &found);
    Observation out;
    if (ok) {
      velocity_ = lost_ ? body_shift : Eigen::Vector2d(found.point - point_);
      angular_velocity_ = lost_ ? 0.0 : WrapAngle(found.angle - angle_);
      point_ = found.point;
      angle_ = found.angle;
      lost_ = false;
      frames_lost_ = 0;
      out.tracked = true;
    } else {
      if (lost_ && found.inside) out.residual_ratio = found.residual_ratio;
      // Coast with the body on a decaying relative velocity: the point is hidden or outside, not
      // measured.
      if (!lost_) velocity_ -= body_shift;
      lost_ = true;
      ++frames_lost_;
      point_ = predicted;
      angle_ = predicted_angle;
      velocity_ *= 0.5;
      angular_velocity_ *= 0.5;
    }
    if (out.tracked) out.residual_ratio = found.residual_ratio;
    out.point = found.point;
    out.angle = found.angle;
    return out;
  }

 private:
  void Refresh(const cv::Mat& gray, Located* found) {
    if (options_.refresh == TemplateRefresh::kUpdateWithDriftCheck) {
      // Drift control (Matthews, Ishikawa and Baker's template update with correction): the
      // keyframe templates, matched within 2 pixels of the new position, must agree within a pixel
      // before the templates are re-cut there; otherwise the old ones are kept.
      const Located anchor =
          Locate(gray, keyframe_, found->point, found->angle, 2, 1, 0.0, options_.fit);
      if (anchor.inside && anchor.residual_ratio <= options_.lost_residual_ratio &&
          (anchor.point - found->point).norm() <= 1.0) {
        found->point = anchor.point;
        found->angle = anchor.angle;
        const double texture = current_.texture;
        current_ = CutTemplates(gray, found->point, found->angle, outline_, options_);
        current_.texture = texture;  // residuals stay relative to the keyframe's texture
      }
    } else if (options_.refresh == TemplateRefresh::kUpdateEveryFrame &&
               found->residual_ratio <= options_.update_residual_ratio) {
      current_ = CutTemplates(gray, found->point, found->angle, outline_, options_);
    }
  }

  TemplateSet current_;  // matched each frame (the keyframe's unless the refresh policy updates it)
  TemplateSet keyframe_;  // as cut at the pass's keyframe (the drift check's reference)
  Outline outline_;
  const TemplateTrackerOptions& options_;
  Eigen::Vector2d point_, velocity_{0, 0};
  double angle_, angular_velocity_ = 0;
  double length_;
  double motion_prior_;
  bool lost_ = false;
  int frames_lost_ = 0;
};

// One pass's observations, indexed by frame - first frame of the tracked range.
struct Pass {
  std::vector<Eigen::Vector2d> position;
  std::vector<double> angle;
  std::vector<double> residual_ratio;  // where not tracked: see PointPass::Observation
  std::vector<char> tracked;
  std::vector<int> origin_of;  // the keyframe frame the pass started from (-1: not covered)

  explicit Pass(int frames)
      : position(frames, Eigen::Vector2d::Zero()),
        angle(frames, 0.0),
        residual_ratio(frames, kInfiniteResidual),
        tracked(frames, 0),
        origin_of(frames, -1) {}

  void Record(int i, const PointPass::Observation& o, int from_keyframe) {
    position[i] = o.point;
    angle[i] = o.angle;
    residual_ratio[i] = o.residual_ratio;
    tracked[i] = o.tracked;
    origin_of[i] = from_keyframe;
  }
};

// Confidence of a match from its residual ratio: 1 for a perfect match, 0 at `lost_ratio`.
double ResidualConfidence(double ratio, double lost_ratio) {
  return std::clamp(1.0 - ratio / lost_ratio, 0.0, 1.0);
}

// Fills lost frames' positions and angles by linear interpolation between the nearest measured
// frames (held constant beyond the first and last).
void InterpolateLost(PointTrack* track) {
  const int count = static_cast<int>(track->state.size());
  int previous = -1;
  for (int i = 0; i <= count; ++i) {
    if (i < count && track->state[i] == TrackState::kLost) continue;
    for (int j = previous + 1; j < i; ++j) {  // lost frames (previous, i)
      if (previous < 0 && i < count) {
        track->position[j] = track->position[i];
        track->angle_rad[j] = track->angle_rad[i];
      } else if (i >= count && previous >= 0) {
        track->position[j] = track->position[previous];
        track->angle_rad[j] = track->angle_rad[previous];
      } else if (previous >= 0) {
        const double w = double(j - previous) / (i - previous);
        track->position[j] = (1 - w) * track->position[previous] + w * track->position[i];
        track->angle_rad[j] =
            WrapAngle(track->angle_rad[previous] +
                      w * WrapAngle(track->angle_rad[i] - track->angle_rad[previous]));
      }
    }
    previous = i;
  }
}

}  // namespace

PointAnchor AnchorOf(TrackedPoint point) {
  switch (point) {
    case TrackedPoint::kHead:
      return {Landmark::kHeadTop, Landmark::kNeck, 0.45};
    case TrackedPoint::kLHand:
      return {Landmark::kLWrist, Landmark::kLHandTip, 0.5};
    case TrackedPoint::kRHand:
      return {Landmark::kRWrist, Landmark::kRHandTip, 0.5};
    case TrackedPoint::kLFoot:
      return {Landmark::kLAnkle, Landmark::kLToe, 0.5};
    case TrackedPoint::kRFoot:
      return {Landmark::kRAnkle, Landmark::kRToe, 0.5};
  }
  VMOCAP_CHECK(false) << "point " << static_cast<int>(point);
  return {};
}

Part PartOf(TrackedPoint point) {
  switch (point) {
    case TrackedPoint::kHead:
      return Part::kHead;
    case TrackedPoint::kLHand:
      return Part::kLHand;
    case TrackedPoint::kRHand:
      return Part::kRHand;
    case TrackedPoint::kLFoot:
      return Part::kLFoot;
    case TrackedPoint::kRFoot:
      return Part::kRFoot;
  }
  VMOCAP_CHECK(false) << "point " << static_cast<int>(point);
  return {};
}

const std::string& TrackedPointName(TrackedPoint point) {
  return kPointNames[static_cast<int>(point)];
}

std::optional<TrackedPoint> TrackedPointFromName(std::string_view name) {
  for (int i = 0; i < kNumTrackedPoints; ++i) {
    if (kPointNames[i] == name) return static_cast<TrackedPoint>(i);
  }
  return std::nullopt;
}

const std::string& TrackStateName(TrackState state) { return kStateNames[static_cast<int>(state)]; }

std::optional<TrackState> TrackStateFromName(std::string_view name) {
  for (int i = 0; i < 3; ++i) {
    if (kStateNames[i] == name) return static_cast<TrackState>(i);
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> AnchorPosition(TrackedPoint point, const Landmarks2d& joints) {
  const PointAnchor anchor = AnchorOf(point);
  const auto& from = joints[Index(anchor.from)];
  const auto& to = joints[Index(anchor.to)];
  if (!from || !to) return std::nullopt;
  return Eigen::Vector2d(*from + anchor.fraction * (*to - *from));
}

Eigen::Vector2d AnchorPosition(TrackedPoint point,
                               const std::array<Eigen::Vector2d, kNumLandmarks>& joints) {
  const PointAnchor anchor = AnchorOf(point);
  const Eigen::Vector2d& from = joints[Index(anchor.from)];
  return from + anchor.fraction * (joints[Index(anchor.to)] - from);
}

double AnchorAngle(TrackedPoint point, const std::array<Eigen::Vector2d, kNumLandmarks>& joints) {
  const PointAnchor anchor = AnchorOf(point);
  const Eigen::Vector2d axis = joints[Index(anchor.to)] - joints[Index(anchor.from)];
  return std::atan2(axis.y(), axis.x());
}

namespace {

// Returns `head`, `hand` or `foot`, whichever kind of point `point` is.
double ByKind(TrackedPoint point, double head, double hand, double foot) {
  switch (point) {
    case TrackedPoint::kHead:
      return head;
    case TrackedPoint::kLHand:
    case TrackedPoint::kRHand:
      return hand;
    case TrackedPoint::kLFoot:
    case TrackedPoint::kRFoot:
      return foot;
  }
  return 0;
}

}  // namespace

double TemplateTrackerOptions::MotionPriorOf(TrackedPoint point) const {
  return ByKind(point, head_motion_prior, hand_motion_prior, foot_motion_prior);
}

double TemplateTrackerOptions::WideSearchFractionOf(TrackedPoint point) const {
  return ByKind(
      point, head_wide_search_fraction, hand_wide_search_fraction, foot_wide_search_fraction);
}

void TemplateTrackerOptions::Check() const {
  VMOCAP_CHECK(match_segment_px > 0) << match_segment_px;
  VMOCAP_CHECK(lost_search_growth_fraction >= 0 && lost_search_max_fraction >= 0)
      << lost_search_growth_fraction << ", " << lost_search_max_fraction;
  VMOCAP_CHECK(guided_search_fraction >= 0 && guided_motion_prior >= 0 &&
               guided_min_visible_fraction >= 0 && guided_min_visible_fraction <= 1)
      << guided_search_fraction << ", " << guided_motion_prior << ", "
      << guided_min_visible_fraction;
  VMOCAP_CHECK(head_wide_search_fraction >= 0 && hand_wide_search_fraction >= 0 &&
               foot_wide_search_fraction >= 0 && guided_wide_lost_residual_ratio >= 0 &&
               guided_wide_lost_residual_ratio <= guided_lost_residual_ratio)
      << head_wide_search_fraction << ", " << hand_wide_search_fraction << ", "
      << foot_wide_search_fraction << ", " << guided_wide_lost_residual_ratio;
  VMOCAP_CHECK(guided_lost_residual_ratio > 0 &&
               guided_update_residual_ratio <= guided_lost_residual_ratio)
      << guided_lost_residual_ratio << ", " << guided_update_residual_ratio;
  VMOCAP_CHECK(edge_margin_px >= 0) << edge_margin_px;
  VMOCAP_CHECK(angle_step_deg > 0 && angle_step_deg <= 90) << angle_step_deg;
  VMOCAP_CHECK(angle_search_steps >= 0) << angle_search_steps;
  VMOCAP_CHECK(search_radius_fraction >= 0 && velocity_allowance >= 0 && min_search_radius_px >= 1)
      << search_radius_fraction << ", " << velocity_allowance << ", " << min_search_radius_px;
  VMOCAP_CHECK(texture_shift_fraction > 0) << texture_shift_fraction;
  VMOCAP_CHECK(head_motion_prior >= 0 && hand_motion_prior >= 0 && foot_motion_prior >= 0)
      << head_motion_prior << ", " << hand_motion_prior << ", " << foot_motion_prior;
  VMOCAP_CHECK(recover_residual_ratio > 0 && recover_residual_ratio <= lost_residual_ratio)
      << recover_residual_ratio << " vs " << lost_residual_ratio;
  VMOCAP_CHECK(agreement_fraction > 0) << agreement_fraction;
  VMOCAP_CHECK(clearly_better_fraction >= 0 && clearly_better_fraction <= 1)
      << clearly_better_fraction;
  VMOCAP_CHECK(clearly_better_margin >= 0) << clearly_better_margin;
  VMOCAP_CHECK(redetect_residual_ratio > 0 && redetect_residual_ratio <= lost_residual_ratio)
      << redetect_residual_ratio << " vs " << lost_residual_ratio;
  VMOCAP_CHECK(redetect_agreement_fraction >= 0 &&
               redetect_agreement_fraction <= agreement_fraction)
      << redetect_agreement_fraction << " vs " << agreement_fraction;
  VMOCAP_CHECK(update_residual_ratio > 0) << update_residual_ratio;
}

std::vector<TrackedPoint> DefaultPoints(const KeysFile& keys) {
  std::vector<TrackedPoint> points;
  for (int i = 0; i < kNumTrackedPoints; ++i) {
    const TrackedPoint point = static_cast<TrackedPoint>(i);
    const bool excluded =
        std::find(keys.exclude.begin(), keys.exclude.end(), PartOf(point)) != keys.exclude.end();
    const bool given =
        std::any_of(keys.keyframes.begin(), keys.keyframes.end(), [&](const Keyframe& k) {
          return AnchorPosition(point, k.joints).has_value();
        });
    if (!excluded && given) points.push_back(point);
  }
  return points;
}

namespace {

// A keyframe that gives a point: where the point starts its passes.
struct Seed {
  int frame;
  Eigen::Vector2d point;  // anchor, pixels
  double angle;           // image angle of the anchor segment, radians
  double length;          // anchor segment length, pixels
  Outline outline;
};

// The shortest anchor segment matched, pixels (at the match level): shorter outlines hold too few
// pixels to locate.
constexpr double kMinSegmentPx = 4.0;

// Matching runs on a level of a 2x2 box-average pyramid (level l+1's pixel i averages pixels 2i and
// 2i+1 of level l, as in image/pyramid.h), chosen per point so that its anchor segment stays at
// least match_segment_px long there: cost grows with the square of a part's size in pixels, while
// locating it needs only a dozen or so pixels of it.
int MatchLevel(double length_px, const TemplateTrackerOptions& options) {
  int level = 0;
  while (level < 4 && length_px / (1 << (level + 1)) >= options.match_segment_px) ++level;
  return level;
}
// Full-resolution pixel coordinates of level-`level` coordinates `p`, and back.
Eigen::Vector2d FromLevel(const Eigen::Vector2d& p, int level) {
  const double scale = 1 << level;
  return scale * p + Eigen::Vector2d::Constant(0.5 * (scale - 1));
}
Eigen::Vector2d ToLevel(const Eigen::Vector2d& p, int level) {
  const double scale = 1 << level;
  return (p - Eigen::Vector2d::Constant(0.5 * (scale - 1))) / scale;
}
// `seed` as seen at `level`: its position and length scaled, its outline rebuilt for that length.
Seed SeedAtLevel(const Seed& seed,
                 TrackedPoint point,
                 int level,
                 const TemplateTrackerOptions& options) {
  Seed out = seed;
  out.point = ToLevel(seed.point, level);
  out.length = std::max(seed.length / (1 << level), kMinSegmentPx);
  out.outline = OutlineOf(point, out.length, options);
  return out;
}
// Levels 0..levels-1 of the gray pyramid of video frame `bgr` (level 0 converted in place, no
// copy); an odd last row or column is dropped before each halving so that every level pixel
// averages exactly 2x2 pixels.
void DecodePyramid8(const cv::Mat& bgr, int levels, std::vector<cv::Mat>* pyramid) {
  pyramid->resize(levels);
  ToGray8(bgr, &(*pyramid)[0]);
  for (int l = 1; l < levels; ++l) {
    const cv::Mat& fine = (*pyramid)[l - 1];
    const cv::Mat even = fine(cv::Rect(0, 0, fine.cols & ~1, fine.rows & ~1));
    cv::resize(even, (*pyramid)[l], cv::Size(even.cols / 2, even.rows / 2), 0, 0, cv::INTER_AREA);
  }
}

// Below this share of its outline inside the image a keyframe's template cannot be matched.
constexpr double kMinInsideShare = 0.5;

// The seeds of `point`: one per keyframe that gives both anchor landmarks. Throws InputError when
// none does, or when a keyframe's outline is mostly outside the image.
std::vector<Seed> SeedsOf(TrackedPoint point,
                          const KeysFile& keys,
                          int width,
                          int height,
                          const TemplateTrackerOptions& options,
                          const std::string& keys_path) {
  const PointAnchor anchor = AnchorOf(point);
  std::vector<Seed> seeds;
  for (size_t k = 0; k < keys.keyframes.size(); ++k) {
    const Landmarks2d& joints = keys.keyframes[k].joints;
    const auto position = AnchorPosition(point, joints);
    if (!position) continue;
    const Eigen::Vector2d axis = *joints[Index(anchor.to)] - *joints[Index(anchor.from)];
    // A segment keyed shorter than 4 px (a slip of the mouse) still gets a matchable outline.
    const double length = std::max(axis.norm(), kMinSegmentPx);
    Seed seed{keys.keyframes[k].frame,
              *position,
              axis.norm() > 0 ? std::atan2(axis.y(), axis.x()) : 0.0,
              length,
              OutlineOf(point, length, options)};
    // Share of the outline inside the image (sampled on a pixel grid).
    const int extent = static_cast<int>(std::ceil(seed.outline.Extent()));
    const double c = std::cos(seed.angle), s = std::sin(seed.angle);
    int total = 0, inside = 0;
    for (int y = -extent; y <= extent; ++y) {
      for (int x = -extent; x <= extent; ++x) {
        const Eigen::Vector2d part(c * x + s * y, -s * x + c * y);
        if (!seed.outline.Contains(part)) continue;
        ++total;
        const Eigen::Vector2d p = *position + Eigen::Vector2d(x, y);
        inside += p.x() >= 0 && p.y() >= 0 && p.x() <= width - 1 && p.y() <= height - 1;
      }
    }
    if (inside < kMinInsideShare * total) {
      char where[96];
      std::snprintf(where, sizeof(where), "(%.1f, %.1f)", position->x(), position->y());
      throw InputError(keys_path,
                       "keyframes[" + std::to_string(k) + "].joints." + LandmarkName(anchor.from),
                       "the template of " + TrackedPointName(point) + " around " + where +
                           " falls mostly outside the " + std::to_string(width) + "x" +
                           std::to_string(height) + " image (expected at least half of it inside)");
    }
    seeds.push_back(seed);
  }
  if (seeds.empty()) {
    throw InputError(keys_path,
                     "keyframes[*].joints",
                     "no keyframe gives both " + LandmarkName(anchor.from) + " and " +
                         LandmarkName(anchor.to) + ", which tracking " + TrackedPointName(point) +
                         " needs (expected them in at least one keyframe, or drop the point / "
                         "exclude " +
                         PartName(PartOf(point)) + ")");
  }
  return seeds;
}

// Blends the forward and backward passes of one point over frames [begin, end] (indices into the
// range) into `track`: the backward pass's weight grows linearly from its far end to its keyframe,
// so the blend equals each keyframe position exactly. Frames tracked from agreeing re-detections
// alone are marked in `redetected`. `segment_px`: the point's anchor segment length (match level).
void Blend(const Pass& forward,
           const Pass& backward,
           int first_frame,
           int begin,
           int end,
           double segment_px,
           const TemplateTrackerOptions& options,
           PointTrack* track,
           std::vector<char>* redetected) {
  const double tolerance_px = options.agreement_fraction * segment_px;
  for (int i = begin; i <= end; ++i) {
    const int frame = first_frame + i;
    const bool has_f = forward.origin_of[i] >= 0 && forward.tracked[i];
    const bool has_b = backward.origin_of[i] >= 0 && backward.tracked[i];
    const Pass* alone = nullptr;  // the one pass the frame is taken from, when not blended
    if (has_f && has_b) {
      const double disagreement = (forward.position[i] - backward.position[i]).norm();
      if (disagreement <= tolerance_px) {
        const int f0 = forward.origin_of[i], b0 = backward.origin_of[i];
        const double w = b0 > f0 ? double(frame - f0) / (b0 - f0) : 0.5;
        track->position[i] = (1 - w) * forward.position[i] + w * backward.position[i];
        track->angle_rad[i] =
            WrapAngle(forward.angle[i] + w * WrapAngle(backward.angle[i] - forward.angle[i]));
        const double ratio = (1 - w) * forward.residual_ratio[i] + w * backward.residual_ratio[i];
        track->confidence[i] = ResidualConfidence(ratio, options.lost_residual_ratio) *
                               (1.0 - disagreement / tolerance_px);
        track->state[i] = TrackState::kTracked;
        continue;
      }
      // They cannot both be right. When one matches far better, the other has lost the point
      // while still matching what was behind it (see clearly_better_fraction): the better one is
      // kept. Otherwise which one is right cannot be told from here (the wrong one has usually
      // locked onto a look-alike: the other foot, the other hand): lost, so the positions are
      // interpolated from frames where the passes agree. (Explicitly: a keyframe that does not
      // give the point is blended by both chunks it ends and begins.)
      const bool forward_better = forward.residual_ratio[i] <= backward.residual_ratio[i];
      const double better = (forward_better ? forward : backward).residual_ratio[i];
      const double worse = (forward_better ? backward : forward).residual_ratio[i];
      if (!(better < options.clearly_better_fraction * worse &&
            worse - better >= options.clearly_better_margin)) {
        track->state[i] = TrackState::kLost;
        track->confidence[i] = 0;
        continue;
      }
      alone = forward_better ? &forward : &backward;
    } else if (has_f || has_b) {
      // One pass only (the other lost, or no keyframe on that side): no agreement check possible.
      alone = has_f ? &forward : &backward;
    } else if (forward.origin_of[i] >= 0 && backward.origin_of[i] >= 0 &&
               options.redetect_agreement_fraction > 0 &&
               forward.residual_ratio[i] <= options.redetect_residual_ratio &&
               backward.residual_ratio[i] <= options.redetect_residual_ratio &&
               (forward.position[i] - backward.position[i]).norm() <=
                   options.redetect_agreement_fraction * segment_px) {
      // Both passes lost, yet their re-detections (too poor for either pass alone to recover on)
      // found the same place: two searches from opposite keyframes, with different templates,
      // rarely agree on a wrong place by chance (see redetect_agreement_fraction).
      const double disagreement = (forward.position[i] - backward.position[i]).norm();
      const double ratio = 0.5 * (forward.residual_ratio[i] + backward.residual_ratio[i]);
      track->position[i] = 0.5 * (forward.position[i] + backward.position[i]);
      track->angle_rad[i] =
          WrapAngle(forward.angle[i] + 0.5 * WrapAngle(backward.angle[i] - forward.angle[i]));
      track->confidence[i] = 0.5 * ResidualConfidence(ratio, options.lost_residual_ratio) *
                             (1.0 - disagreement / tolerance_px);
      track->state[i] = TrackState::kTracked;
      (*redetected)[i] = 1;
    }
    if (alone) {
      track->position[i] = alone->position[i];
      track->angle_rad[i] = alone->angle[i];
      track->confidence[i] =
          0.5 * ResidualConfidence(alone->residual_ratio[i], options.lost_residual_ratio);
      track->state[i] = TrackState::kTracked;
    }
  }
}

// Steps every running pass of one direction into frame index `i` (coming from index `previous`),
// recording into `passes`: the head first, so that its motion carries the lost points along.
// Each point's pass runs on pyramid level levels[p], in that level's coordinates.
void StepPasses(const std::vector<cv::Mat>& pyramid,
                const std::vector<int>& levels,
                int i,
                int previous,
                int head,
                std::vector<std::optional<PointPass>>* running,
                std::vector<Pass>* passes) {
  Eigen::Vector2d body_shift = Eigen::Vector2d::Zero();  // full-resolution pixels
  const auto step = [&](size_t p) {
    Pass& pass = (*passes)[p];
    pass.Record(i,
                (*running)[p]->Step(pyramid[levels[p]], body_shift / (1 << levels[p])),
                pass.origin_of[previous]);
  };
  if (head >= 0 && (*running)[head]) {
    step(head);
    const Pass& pass = (*passes)[head];
    if (pass.tracked[i] && pass.tracked[previous])
      body_shift = (pass.position[i] - pass.position[previous]) * (1 << levels[head]);
  }
  for (size_t p = 0; p < running->size(); ++p) {
    if (static_cast<int>(p) != head && (*running)[p]) step(p);
  }
}

// The points of one tracking run: their keyframe seeds at full resolution and at each point's match
// level.
struct MatchSetup {
  std::vector<std::vector<Seed>> full_seeds;  // per point, image pixels (the keyframe positions)
  std::vector<std::vector<Seed>> seeds;       // the same at the point's match level
  std::vector<int> levels;                    // per point
  int num_levels = 1;                         // pyramid levels to build per frame
};

// Returns the other hand for a hand, the other foot for a foot (the point whose anchor is the
// mirror image of this one's), std::nullopt for the head.
std::optional<TrackedPoint> TwinPoint(TrackedPoint point) {
  const Landmark mirrored = MirrorLandmark(AnchorOf(point).from);
  for (int q = 0; q < kNumTrackedPoints; ++q) {
    const TrackedPoint other = static_cast<TrackedPoint>(q);
    if (other != point && AnchorOf(other).from == mirrored) return other;
  }
  return std::nullopt;
}

// Reports lost the re-detected frames (Blend's `redetected`) of frames begin..end where the point
// sits on its twin's track: both passes finding the other foot (identical shoes, the same place
// in both searches) is how agreeing re-detections went wrong on the walk (other look-alikes are
// kept out by redetect_residual_ratio). Positions are compared at full resolution, within
// agreement_fraction of the point's anchor segment.
void DropRedetectionsOnTwins(const MatchSetup& setup,
                             const std::vector<std::vector<char>>& redetected,
                             int begin,
                             int end,
                             const TemplateTrackerOptions& options,
                             PointTracks* result) {
  std::vector<std::pair<size_t, int>> dropped;  // (point, frame index), applied after all checks
  for (size_t p = 0; p < result->tracks.size(); ++p) {
    const std::optional<TrackedPoint> twin = TwinPoint(result->tracks[p].point);
    const auto q = std::find_if(result->tracks.begin(), result->tracks.end(), [&](const auto& t) {
      return twin && t.point == *twin;
    });
    if (q == result->tracks.end()) continue;
    const int twin_level = setup.levels[q - result->tracks.begin()];
    for (int i = begin; i <= end; ++i) {
      if (!redetected[p][i] || q->state[i] == TrackState::kLost) continue;
      const Eigen::Vector2d mine = FromLevel(result->tracks[p].position[i], setup.levels[p]);
      const Eigen::Vector2d theirs = FromLevel(q->position[i], twin_level);
      if ((mine - theirs).norm() <= options.agreement_fraction * setup.full_seeds[p][0].length)
        dropped.emplace_back(p, i);
    }
  }
  for (const auto& [p, i] : dropped) {
    result->tracks[p].state[i] = TrackState::kLost;
    result->tracks[p].confidence[i] = 0;
  }
}

// Checks the keys against the video and the points, and returns empty tracks (every frame lost)
// over the tracked range, with the points' seeds in `setup`. A point's level is set by its
// shortest keyed segment: a part foreshortened at one keyframe must still be matchable there.
PointTracks StartTracks(const VideoReader& video,
                        const KeysFile& keys,
                        const std::vector<TrackedPoint>& points,
                        const TemplateTrackerOptions& options,
                        const std::string& keys_path,
                        MatchSetup* setup) {
  options.Check();
  VMOCAP_CHECK(!keys.keyframes.empty());
  CheckKeyframesInVideo(keys, video.num_frames(), keys_path);
  PointTracks result;
  result.first_frame = keys.keyframes.front().frame;
  result.last_frame =
      keys.keyframes.size() > 1 ? keys.keyframes.back().frame : video.num_frames() - 1;
  // Validate every point against the keys before decoding anything.
  for (TrackedPoint point : points) {
    setup->full_seeds.push_back(
        SeedsOf(point, keys, video.width(), video.height(), options, keys_path));
  }
  setup->seeds.resize(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    const std::vector<Seed>& full = setup->full_seeds[p];
    double shortest = full[0].length;
    for (const Seed& seed : full) shortest = std::min(shortest, seed.length);
    setup->levels.push_back(MatchLevel(shortest, options));
    setup->num_levels = std::max(setup->num_levels, setup->levels.back() + 1);
    for (const Seed& seed : full)
      setup->seeds[p].push_back(SeedAtLevel(seed, points[p], setup->levels.back(), options));

    PointTrack track;
    track.point = points[p];
    track.template_size = 2 * TemplateHalf(full[0].outline) + 1;
    track.position.assign(result.num_frames(), Eigen::Vector2d::Zero());
    track.angle_rad.assign(result.num_frames(), 0.0);
    track.confidence.assign(result.num_frames(), 0.0);
    track.state.assign(result.num_frames(), TrackState::kLost);
    result.tracks.push_back(std::move(track));
  }
  return result;
}

// Takes the tracks' measured positions from their match levels to full resolution, puts the
// keyframe positions into them and interpolates the lost frames.
void FinishTracks(const MatchSetup& setup, PointTracks* result) {
  for (size_t p = 0; p < result->tracks.size(); ++p) {
    PointTrack& track = result->tracks[p];
    for (size_t i = 0; i < track.position.size(); ++i) {
      if (track.state[i] != TrackState::kLost)
        track.position[i] = FromLevel(track.position[i], setup.levels[p]);
    }
    for (const Seed& seed : setup.full_seeds[p]) {
      const int i = seed.frame - result->first_frame;
      if (i < 0 || i >= result->num_frames()) continue;
      track.position[i] = seed.point;
      track.angle_rad[i] = seed.angle;
      track.confidence[i] = 1.0;
      track.state[i] = TrackState::kKeyframe;
    }
    InterpolateLost(&track);
  }
}

PointTracks TrackPointsAsAsked(VideoReader& video,
                               const KeysFile& keys,
                               const std::vector<TrackedPoint>& points,
                               const TemplateTrackerOptions& options,
                               const std::string& keys_path);

}  // namespace

PointTracks TrackPoints(VideoReader& video,
                        const KeysFile& keys,
                        const std::vector<TrackedPoint>& points,
                        const TemplateTrackerOptions& options,
                        const std::string& keys_path) {
  // The head's track carries lost points along with the body: track it even when not asked for (a
  // subset of points then gets the same tracks as the full set), unless the keys cannot give it.
  const auto has = [](const std::vector<TrackedPoint>& list, TrackedPoint point) {
    return std::find(list.begin(), list.end(), point) != list.end();
  };
  if (!points.empty() && !has(points, TrackedPoint::kHead) &&
      has(DefaultPoints(keys), TrackedPoint::kHead)) {
    std::vector<TrackedPoint> with_head = {TrackedPoint::kHead};
    with_head.insert(with_head.end(), points.begin(), points.end());
    std::optional<PointTracks> tracks;
    try {
      tracks = TrackPointsAsAsked(video, keys, with_head, options, keys_path);
    } catch (const InputError&) {
      // The head's template is unusable (e.g. mostly outside the image): the keys are checked
      // before any frame is decoded, so tracking without it below costs nothing extra and reports
      // the asked points' own errors.
    }
    if (tracks) {
      tracks->tracks.erase(tracks->tracks.begin());
      return *std::move(tracks);
    }
  }
  return TrackPointsAsAsked(video, keys, points, options, keys_path);
}

namespace {

// TrackPoints for exactly `points`.
PointTracks TrackPointsAsAsked(VideoReader& video,
                               const KeysFile& keys,
                               const std::vector<TrackedPoint>& points,
                               const TemplateTrackerOptions& options,
                               const std::string& keys_path) {
  MatchSetup setup;
  PointTracks result = StartTracks(video, keys, points, options, keys_path, &setup);
  if (points.empty()) return result;
  const int first = result.first_frame, num_frames = result.num_frames();
  const std::vector<std::vector<Seed>>& seeds = setup.seeds;
  const std::vector<int>& levels = setup.levels;
  const int num_levels = setup.num_levels;

  // One chunk per keyframe interval (with one keyframe: the whole range). Forward passes need no
  // old frames: they step as frames are decoded and run on across a keyframe that does not give
  // their point. A backward pass starts at the chunk's end keyframe when that gives its point, so
  // only a chunk ending in a keyframe keeps its frames: memory grows with the interval between
  // keyframes, not with the video.
  const auto seed_at = [&](size_t p, int frame) -> const Seed* {
    for (const Seed& seed : seeds[p]) {
      if (seed.frame == frame) return &seed;
    }
    return nullptr;
  };
  std::vector<int> boundaries;
  for (const Keyframe& k : keys.keyframes) boundaries.push_back(k.frame);
  const bool ends_on_keyframe = boundaries.back() == result.last_frame;
  if (!ends_on_keyframe) boundaries.push_back(result.last_frame);
  std::vector<Pass> forward(points.size(), Pass(num_frames)),
      backward(points.size(), Pass(num_frames));
  std::vector<std::optional<PointPass>> ahead(points.size());
  // The head, when tracked, tells how the body moves: lost points are carried along with it.
  const auto head_it = std::find(points.begin(), points.end(), TrackedPoint::kHead);
  const int head = head_it == points.end() ? -1 : static_cast<int>(head_it - points.begin());
  // Starts point p's pass of one direction at its keyframe `seed` (image `keyframe_gray`).
  const auto start_pass = [&](size_t p,
                              const Seed& seed,
                              const cv::Mat& keyframe_gray,
                              std::vector<std::optional<PointPass>>* running,
                              std::vector<Pass>* passes) {
    (*running)[p].emplace(
        points[p],
        CutTemplates(keyframe_gray, seed.point, seed.angle, seed.outline, options),
        seed.outline,
        seed.point,
        seed.angle,
        seed.length,
        options);
    (*passes)[p].Record(seed.frame - first, {true, seed.point, seed.angle, 0.0}, seed.frame);
  };
  ProgressReporter progress("points", num_frames);
  cv::Mat bgr;
  std::vector<cv::Mat> pyramid;
  video.Read(first, &bgr);
  DecodePyramid8(bgr, num_levels, &pyramid);
  // The current chunk's frames (pyramids), when it keeps them.
  std::vector<std::vector<cv::Mat>> gray = {pyramid};
  pyramid = {};  // the kept frame owns those buffers now
  for (size_t c = 0; c + 1 < boundaries.size() || c == 0; ++c) {
    const int chunk_begin = boundaries[c];
    const int chunk_end = c + 1 < boundaries.size() ? boundaries[c + 1] : chunk_begin;
    const bool keep_frames = c + 1 < boundaries.size() - (ends_on_keyframe ? 0 : 1);
    for (size_t p = 0; p < points.size(); ++p) {
      if (const Seed* seed = seed_at(p, chunk_begin))
        start_pass(p, *seed, gray.front()[levels[p]], &ahead, &forward);
    }
    // With a backward pass and two threads, the chunk is decoded first and the passes then run at
    // once; otherwise the forward passes step as the frames are decoded.
    const bool at_once = keep_frames && options.parallel_passes;
    const auto step_forward = [&](int f, const std::vector<cv::Mat>& frame) {
      StepPasses(frame, levels, f - first, f - first - 1, head, &ahead, &forward);
      progress.Update(f - first + 1);
    };
    for (int f = chunk_begin + 1; f <= chunk_end; ++f) {
      video.Read(f, &bgr);
      DecodePyramid8(bgr, num_levels, &pyramid);
      if (!at_once) step_forward(f, pyramid);
      if (keep_frames || f == chunk_end) {
        gray.push_back(pyramid);
        pyramid = {};  // the kept frame owns those buffers now
      }
    }
    if (keep_frames) {
      std::vector<std::optional<PointPass>> behind(points.size());
      for (size_t p = 0; p < points.size(); ++p) {
        if (const Seed* seed = seed_at(p, chunk_end))
          start_pass(p, *seed, gray.back()[levels[p]], &behind, &backward);
      }
      const auto step_backward = [&] {
        for (int f = chunk_end - 1; f >= chunk_begin; --f)
          StepPasses(
              gray[f - chunk_begin], levels, f - first, f - first + 1, head, &behind, &backward);
      };
      if (!at_once) {
        step_backward();
      } else {
        // The forward and backward passes share only the kept frames (read-only) and the
        // options: the backward ones run on a second thread, with the same result as one after
        // the other.
        RunAtOnce(
            [&] {
              for (int f = chunk_begin + 1; f <= chunk_end; ++f)
                step_forward(f, gray[f - chunk_begin]);
            },
            step_backward);
      }
    }
    std::vector<std::vector<char>> redetected(points.size(), std::vector<char>(num_frames, 0));
    for (size_t p = 0; p < points.size(); ++p) {
      Blend(forward[p],
            backward[p],
            first,
            chunk_begin - first,
            chunk_end - first,
            seeds[p][0].length,
            options,
            &result.tracks[p],
            &redetected[p]);
    }
    DropRedetectionsOnTwins(
        setup, redetected, chunk_begin - first, chunk_end - first, options, &result);
    // The chunk's end frame starts the next chunk.
    gray.erase(gray.begin(), gray.end() - 1);
  }

  FinishTracks(setup, &result);
  return result;
}

}  // namespace

PointTracks TrackPointsAlongGuide(VideoReader& video,
                                  const KeysFile& keys,
                                  const std::vector<TrackedPoint>& points,
                                  const PointGuideFunction& guide,
                                  const TemplateTrackerOptions& options,
                                  const std::string& keys_path) {
  MatchSetup setup;
  PointTracks result = StartTracks(video, keys, points, options, keys_path, &setup);
  if (points.empty()) return result;
  const std::vector<std::vector<Seed>>& seeds = setup.seeds;
  const std::vector<int>& levels = setup.levels;
  // Every seed's templates, cut from its keyframe image up front (each keyframe decoded once).
  std::vector<std::vector<TemplateSet>> templates(points.size());
  cv::Mat bgr;
  std::vector<cv::Mat> pyramid;
  for (const Keyframe& keyframe : keys.keyframes) {
    bool decoded = false;
    for (size_t p = 0; p < points.size(); ++p) {
      for (const Seed& seed : seeds[p]) {
        if (seed.frame != keyframe.frame) continue;
        if (!decoded) {
          video.Read(keyframe.frame, &bgr);
          DecodePyramid8(bgr, setup.num_levels, &pyramid);
          decoded = true;
        }
        templates[p].push_back(
            CutTemplates(pyramid[levels[p]], seed.point, seed.angle, seed.outline, options));
      }
    }
  }
  std::vector<int> radius, wide_radius;  // per point, level pixels
  for (size_t p = 0; p < points.size(); ++p) {
    const double length = seeds[p][0].length;
    radius.push_back(
        std::max(options.min_search_radius_px,
                 static_cast<int>(std::ceil(options.guided_search_fraction * length))));
    wide_radius.push_back(
        static_cast<int>(std::ceil(options.WideSearchFractionOf(points[p]) * length)));
  }
  // The last good match's templates: a hand or foot turns away from its keyframe look between
  // keyframes; the guide bounds the drift that following it frame to frame would otherwise bring.
  std::vector<std::optional<TemplateSet>> recent(points.size());
  ProgressReporter progress("points", result.num_frames());
  for (int f = result.first_frame; f <= result.last_frame; ++f) {
    video.Read(f, &bgr);
    DecodePyramid8(bgr, setup.num_levels, &pyramid);
    const int i = f - result.first_frame;
    for (size_t p = 0; p < points.size(); ++p) {
      const PointGuide where = guide(points[p], f);
      if (where.visible_fraction < options.guided_min_visible_fraction) continue;  // covered
      // Templates: the keyframes' on either side of f that give the point (one when f is beyond
      // them) and the last good match's. Centres: the guide's and its alternative.
      size_t after = 0;
      while (after < seeds[p].size() && seeds[p][after].frame < f) ++after;
      const size_t before = after == 0 ? 0 : after - 1;
      after = std::min(after, seeds[p].size() - 1);
      std::vector<const TemplateSet*> sets = {&templates[p][before]};
      if (after != before) sets.push_back(&templates[p][after]);
      if (recent[p]) sets.push_back(&*recent[p]);
      std::vector<std::pair<Eigen::Vector2d, double>> centres = {
          {ToLevel(where.position, levels[p]), where.angle_rad}};
      if (where.alternative_position) {
        centres.emplace_back(ToLevel(*where.alternative_position, levels[p]),
                             where.alternative_angle_rad);
      }
      const cv::Mat& gray = pyramid[levels[p]];
      // The best match of every template around every centre within `search_radius`.
      const auto best_within = [&](int search_radius) {
        Located best;
        for (const TemplateSet* set : sets) {
          for (const auto& [centre, angle] : centres) {
            const Located found = Locate(gray,
                                         *set,
                                         centre,
                                         angle,
                                         search_radius,
                                         options.angle_search_steps,
                                         options.guided_motion_prior,
                                         options.fit);
            if (found.inside && found.residual_ratio < best.residual_ratio) best = found;
          }
        }
        return best;
      };
      const auto usable = [&](const Located& found, double max_ratio) {
        return found.inside && found.residual_ratio <= max_ratio;
      };
      Located best = best_within(radius[p]);
      if (!usable(best, options.guided_lost_residual_ratio) && wide_radius[p] > radius[p]) {
        const Located wide = best_within(wide_radius[p]);
        if (usable(wide, options.guided_wide_lost_residual_ratio)) best = wide;
      }
      if (!usable(best, options.guided_lost_residual_ratio)) {
        recent[p].reset();
        continue;
      }
      if (best.residual_ratio <= options.guided_update_residual_ratio) {
        recent[p] = CutTemplates(gray, best.point, best.angle, seeds[p][0].outline, options);
        // With its own texture, not the keyframe's: a part turned away has another texture, and
        // judging its matches by the keyframe's made bench paper's walk template-ik + refine
        // 1.14 -> 1.47 px.
      }
      PointTrack& track = result.tracks[p];
      track.position[i] = best.point;
      track.angle_rad[i] = best.angle;
      track.confidence[i] =
          ResidualConfidence(best.residual_ratio, options.guided_lost_residual_ratio);
      track.state[i] = TrackState::kTracked;
    }
    progress.Update(i + 1);
  }
  FinishTracks(setup, &result);
  return result;
}

}  // namespace vmocap
