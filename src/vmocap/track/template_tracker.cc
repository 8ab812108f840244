#include "vmocap/track/template_tracker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vmocap/core/error.h"
#include "vmocap/core/progress.h"
#include "vmocap/image/gray.h"

namespace vmocap {
namespace {

const std::array<std::string, kNumTrackedPoints> kPointNames = {
    "head", "l_hand", "r_hand", "l_foot", "r_foot"};
const std::array<std::string, 3> kStateNames = {"tracked", "lost", "keyframe"};

constexpr double kInfiniteResidual = std::numeric_limits<double>::infinity();

// A template cut at a keyframe (or re-cut along a pass): pixels, where the point sits in it, and
// its texture (the SAD a misplacement by a fraction of N costs), which makes residuals comparable
// across templates.
struct Template {
  cv::Mat pixels;          // N x N, CV_8UC1, owned
  Eigen::Vector2d centre;  // the point relative to the template's top-left pixel
  double texture_sad = 1;  // mean SAD of the template against its image displaced by +-shift
};

int TemplateSize(double body_size_px, double fraction, const TemplateTrackerOptions& options) {
  const int rounded = 8 * static_cast<int>(std::lround(fraction * body_size_px / 8.0));
  return std::clamp(rounded, options.min_template_size, options.max_template_size);
}

// The larger side of the bounding box of a keyframe's landmarks (pixels): the body's size in the
// image.
double BodySize(const Keyframe& keyframe) {
  Eigen::Vector2d low(1e18, 1e18), high(-1e18, -1e18);
  int count = 0;
  for (const auto& joint : keyframe.joints) {
    if (!joint) continue;
    low = low.cwiseMin(*joint);
    high = high.cwiseMax(*joint);
    ++count;
  }
  return count < 2 ? 0.0 : (high - low).maxCoeff();
}

// The top-left pixel of an N x N template whose centre is nearest `point`.
Eigen::Vector2i TopLeftFor(const Eigen::Vector2d& point, int n) {
  const double half = 0.5 * (n - 1);
  return {static_cast<int>(std::lround(point.x() - half)),
          static_cast<int>(std::lround(point.y() - half))};
}

bool Fits(const Eigen::Vector2i& top_left, int n, const cv::Mat& image) {
  return top_left.x() >= 0 && top_left.y() >= 0 && top_left.x() + n <= image.cols &&
         top_left.y() + n <= image.rows;
}

// Cuts the template around `point` from `gray`; the caller has checked that it fits.
Template CutTemplate(const cv::Mat& gray,
                     const Eigen::Vector2d& point,
                     int n,
                     const TemplateTrackerOptions& options) {
  const Eigen::Vector2i tl = TopLeftFor(point, n);
  VMOCAP_CHECK(Fits(tl, n, gray)) << "template at " << tl.transpose() << " size " << n;
  Template t;
  t.pixels = gray(cv::Rect(tl.x(), tl.y(), n, n)).clone();
  t.centre = point - tl.cast<double>();
  const int shift = std::max(1, static_cast<int>(std::lround(options.texture_shift_fraction * n)));
  double sum = 0;
  int count = 0;
  for (const Eigen::Vector2i& d : {Eigen::Vector2i(shift, 0),
                                   Eigen::Vector2i(-shift, 0),
                                   Eigen::Vector2i(0, shift),
                                   Eigen::Vector2i(0, -shift)}) {
    const Eigen::Vector2i moved = tl + d;
    if (!Fits(moved, n, gray)) continue;
    sum += SadAt(gray, t.pixels, moved.x(), moved.y());
    ++count;
  }
  // A flat template cannot be localised; the floor (2 grey levels per pixel, above coding noise)
  // keeps the ratio finite, and such a template is then lost at the first real change.
  t.texture_sad = std::max(count > 0 ? sum / count : 0.0, 2.0 * n * n);
  return t;
}

// The outcome of matching a template near a predicted point position.
struct Located {
  bool inside = false;                        // the template fits in the image at the prediction
  Eigen::Vector2d point{0, 0};                // matched point position (pixels)
  double residual_ratio = kInfiniteResidual;  // SAD / texture_sad
};

Located Locate(const cv::Mat& gray,
               const Template& t,
               const Eigen::Vector2d& predicted_point,
               int radius,
               SubpixelFit fit) {
  const int n = t.pixels.cols;
  const Eigen::Vector2d tl_pred = predicted_point - t.centre;
  const Eigen::Vector2i tl(static_cast<int>(std::lround(tl_pred.x())),
                           static_cast<int>(std::lround(tl_pred.y())));
  Located located;
  if (!Fits(tl, n, gray)) return located;  // the point is at (or beyond) the image border: lost
  located.inside = true;
  const int x0 = std::max(0, tl.x() - radius), x1 = std::min(gray.cols - n, tl.x() + radius);
  const int y0 = std::max(0, tl.y() - radius), y1 = std::min(gray.rows - n, tl.y() + radius);
  const cv::Mat window = gray(cv::Rect(x0, y0, x1 - x0 + n, y1 - y0 + n));
  const SadMatch match = SsdaMatch(window, t.pixels, {tl.x() - x0, tl.y() - y0}, fit);
  located.point = Eigen::Vector2d(x0, y0) + match.refined + t.centre;
  located.residual_ratio = match.sad / t.texture_sad;
  return located;
}

// One pass of frame-to-frame tracking, indexed by frame - first frame of the tracked range.
struct Pass {
  std::vector<Eigen::Vector2d> position;
  std::vector<double> residual_ratio;  // infinite where lost
  std::vector<char> tracked;
};

// Tracks from keyframe frame `start` (point `start_point`, template `keyframe_template`) to frame
// `end` (inclusive) in steps of `direction` (+1 forward, -1 backward), writing into `pass`.
void RunPass(const std::vector<cv::Mat>& gray,
             int first_frame,
             int start,
             int end,
             int direction,
             const Eigen::Vector2d& start_point,
             const Template& keyframe_template,
             const TemplateTrackerOptions& options,
             Pass* pass) {
  const int n = keyframe_template.pixels.cols;
  const int radius = std::max(1, static_cast<int>(std::lround(options.search_radius_fraction * n)));
  Template current = keyframe_template;
  Eigen::Vector2d point = start_point, velocity(0, 0);
  bool lost = false;
  const int s = start - first_frame;
  pass->position[s] = start_point;
  pass->residual_ratio[s] = 0;
  pass->tracked[s] = 1;
  for (int frame = start + direction; frame != end + direction; frame += direction) {
    const int i = frame - first_frame;
    const cv::Mat& image = gray[i];
    const Eigen::Vector2d predicted = point + velocity;
    Located found = Locate(image, current, predicted, lost ? 2 * radius : radius, options.fit);
    const double threshold = lost ? options.recover_residual_ratio : options.lost_residual_ratio;
    bool ok = found.inside && found.residual_ratio <= threshold;
    if (ok && options.refresh == TemplateRefresh::kUpdateWithDriftCheck) {
      // Drift control (Matthews, Ishikawa and Baker's template update with correction): the
      // keyframe template, matched within 2 pixels of the new position, must agree within a pixel
      // before the template is re-cut there; otherwise the old template is kept and the match
      // stands unrefreshed.
      const Located anchor = Locate(image, keyframe_template, found.point, 2, options.fit);
      if (anchor.inside && anchor.residual_ratio <= options.lost_residual_ratio &&
          (anchor.point - found.point).norm() <= 1.0) {
        found.point = anchor.point;
        const Eigen::Vector2i tl = TopLeftFor(found.point, n);
        if (Fits(tl, n, image)) {
          const double texture = current.texture_sad;
          current = CutTemplate(image, found.point, n, options);
          current.texture_sad = texture;  // residuals stay relative to the keyframe's texture
        }
      }
    }
    if (ok && options.refresh == TemplateRefresh::kUpdateEveryFrame &&
        found.residual_ratio <= options.update_residual_ratio) {
      if (Fits(TopLeftFor(found.point, n), n, image))
        current = CutTemplate(image, found.point, n, options);
    }
    if (ok) {
      velocity = lost ? Eigen::Vector2d::Zero() : Eigen::Vector2d(found.point - point);
      point = found.point;
      lost = false;
      pass->position[i] = point;
      pass->residual_ratio[i] = found.residual_ratio;
      pass->tracked[i] = 1;
    } else {
      // Coast on a decaying velocity: the point is hidden or outside, not measured.
      lost = true;
      point = predicted;
      velocity *= 0.5;
      pass->position[i] = point;
      pass->residual_ratio[i] = kInfiniteResidual;
      pass->tracked[i] = 0;
    }
  }
}

// Confidence of a match from its residual ratio: 1 for a perfect match, 0 at the lost threshold.
double ResidualConfidence(double ratio, const TemplateTrackerOptions& options) {
  return std::clamp(1.0 - ratio / options.lost_residual_ratio, 0.0, 1.0);
}

// Fills lost frames' positions by linear interpolation between the nearest measured frames (held
// constant beyond the first and last).
void InterpolateLost(PointTrack* track) {
  const int count = static_cast<int>(track->state.size());
  int previous = -1;
  for (int i = 0; i <= count; ++i) {
    if (i < count && track->state[i] == TrackState::kLost) continue;
    const int gap_begin = previous + 1, gap_end = i;  // lost frames [gap_begin, gap_end)
    for (int j = gap_begin; j < gap_end; ++j) {
      if (previous < 0 && i < count) {
        track->position[j] = track->position[i];
      } else if (i >= count && previous >= 0) {
        track->position[j] = track->position[previous];
      } else if (previous >= 0) {
        const double w = double(j - previous) / (i - previous);
        track->position[j] = (1 - w) * track->position[previous] + w * track->position[i];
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

void TemplateTrackerOptions::Check() const {
  VMOCAP_CHECK(head_template_fraction > 0 && limb_template_fraction > 0)
      << head_template_fraction << ", " << limb_template_fraction;
  VMOCAP_CHECK(border_template_size >= 3 && min_template_size >= border_template_size &&
               max_template_size >= min_template_size)
      << border_template_size << ", " << min_template_size << ".." << max_template_size;
  VMOCAP_CHECK(search_radius_fraction > 0) << search_radius_fraction;
  VMOCAP_CHECK(texture_shift_fraction > 0) << texture_shift_fraction;
  VMOCAP_CHECK(recover_residual_ratio > 0 && recover_residual_ratio <= lost_residual_ratio)
      << recover_residual_ratio << " vs " << lost_residual_ratio;
  VMOCAP_CHECK(agreement_fraction > 0) << agreement_fraction;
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

PointTracks TrackPoints(VideoReader& video,
                        const KeysFile& keys,
                        const std::vector<TrackedPoint>& points,
                        const TemplateTrackerOptions& options,
                        const std::string& keys_path) {
  options.Check();
  VMOCAP_CHECK(!keys.keyframes.empty());
  CheckKeyframesInVideo(keys, video.num_frames(), keys_path);
  PointTracks result;
  result.first_frame = keys.keyframes.front().frame;
  result.last_frame =
      keys.keyframes.size() > 1 ? keys.keyframes.back().frame : video.num_frames() - 1;
  const int num_frames = result.num_frames();

  // Validate every point against the keys before decoding anything.
  struct Seed {
    int keyframe_index;  // into keys.keyframes
    Eigen::Vector2d point;
    int size;
  };
  std::vector<std::vector<Seed>> seeds(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    const TrackedPoint point = points[p];
    const PointAnchor anchor = AnchorOf(point);
    const double fraction = point == TrackedPoint::kHead ? options.head_template_fraction
                                                         : options.limb_template_fraction;
    for (size_t k = 0; k < keys.keyframes.size(); ++k) {
      const auto position = AnchorPosition(point, keys.keyframes[k].joints);
      if (!position) continue;
      int n = TemplateSize(BodySize(keys.keyframes[k]), fraction, options);
      // Near the image border the template shrinks (in steps of 8, keeping whole vector rows) to
      // fit.
      const auto fits = [&](int size) {
        const Eigen::Vector2i tl = TopLeftFor(*position, size);
        return tl.x() >= 0 && tl.y() >= 0 && tl.x() + size <= video.width() &&
               tl.y() + size <= video.height();
      };
      while (n > options.min_template_size && !fits(n))
        n = std::max(options.min_template_size, n - 8);
      if (!fits(n)) {
        throw InputError(keys_path,
                         "keyframes[" + std::to_string(k) + "].joints." + LandmarkName(anchor.from),
                         "the " + std::to_string(n) + "x" + std::to_string(n) +
                             " template around " + TrackedPointName(point) + " at (" +
                             std::to_string(position->x()) + ", " + std::to_string(position->y()) +
                             ") falls outside the " + std::to_string(video.width()) + "x" +
                             std::to_string(video.height()) +
                             " image (expected the point at least " +
                             std::to_string(options.border_template_size / 2) + " px inside)");
      }
      seeds[p].push_back({static_cast<int>(k), *position, n});
    }
    if (seeds[p].empty()) {
      throw InputError(
          keys_path,
          "keyframes[*].joints",
          "no keyframe gives both " + LandmarkName(anchor.from) + " and " +
              LandmarkName(anchor.to) + ", which tracking " + TrackedPointName(point) +
              " needs (expected them in at least one keyframe, or drop the point / exclude " +
              PartName(PartOf(point)) + ")");
    }
  }

  std::vector<cv::Mat> gray(num_frames);
  {
    ProgressReporter progress("points: reading", num_frames);
    cv::Mat frame;
    for (int i = 0; i < num_frames; ++i) {
      video.Read(result.first_frame + i, &frame);
      ToGray8(frame, &gray[i]);
      progress.Update(i + 1);
    }
  }

  for (size_t p = 0; p < points.size(); ++p) {
    PointTrack track;
    track.point = points[p];
    track.template_size = seeds[p].front().size;
    track.position.assign(num_frames, Eigen::Vector2d::Zero());
    track.confidence.assign(num_frames, 0.0);
    track.state.assign(num_frames, TrackState::kLost);
    const auto new_pass = [&] {
      return Pass{std::vector<Eigen::Vector2d>(num_frames, Eigen::Vector2d::Zero()),
                  std::vector<double>(num_frames, kInfiniteResidual),
                  std::vector<char>(num_frames, 0)};
    };
    // Forward passes end at the next seed keyframe (or the range's end), backward passes at the
    // previous one (or the range's start).
    Pass forward = new_pass(), backward = new_pass();
    std::vector<int> forward_origin(num_frames, -1),
        backward_origin(num_frames, -1);  // seed frames
    const std::vector<Seed>& point_seeds = seeds[p];
    for (size_t s = 0; s < point_seeds.size(); ++s) {
      const Seed& seed = point_seeds[s];
      const int frame = keys.keyframes[seed.keyframe_index].frame;
      const Template keyframe_template =
          CutTemplate(gray[frame - result.first_frame], seed.point, seed.size, options);
      const int forward_end = s + 1 < point_seeds.size()
                                  ? keys.keyframes[point_seeds[s + 1].keyframe_index].frame
                                  : result.last_frame;
      const int backward_end =
          s > 0 ? keys.keyframes[point_seeds[s - 1].keyframe_index].frame : result.first_frame;
      RunPass(gray,
              result.first_frame,
              frame,
              forward_end,
              +1,
              seed.point,
              keyframe_template,
              options,
              &forward);
      for (int f = frame; f <= forward_end; ++f) forward_origin[f - result.first_frame] = frame;
      // The backward pass writes into the frames the forward pass of the previous seed also covers;
      // keep the two apart.
      Pass back = new_pass();
      RunPass(gray,
              result.first_frame,
              frame,
              backward_end,
              -1,
              seed.point,
              keyframe_template,
              options,
              &back);
      for (int f = backward_end; f <= frame; ++f) {
        const int i = f - result.first_frame;
        backward.position[i] = back.position[i];
        backward.residual_ratio[i] = back.residual_ratio[i];
        backward.tracked[i] = back.tracked[i];
        backward_origin[i] = frame;
      }
    }

    // Blend: weight of the backward pass grows linearly from its far end to its keyframe, so the
    // blend equals each keyframe position exactly.
    const double tolerance = options.agreement_fraction * track.template_size;
    for (int i = 0; i < num_frames; ++i) {
      const int frame = result.first_frame + i;
      const bool has_f = forward_origin[i] >= 0 && forward.tracked[i];
      const bool has_b = backward_origin[i] >= 0 && backward.tracked[i];
      if (has_f && has_b) {
        const int f0 = forward_origin[i], b0 = backward_origin[i];
        const double w = b0 > f0 ? double(frame - f0) / (b0 - f0) : 0.5;
        const double disagreement = (forward.position[i] - backward.position[i]).norm();
        if (disagreement <= tolerance) {
          track.position[i] = (1 - w) * forward.position[i] + w * backward.position[i];
          const double ratio = (1 - w) * forward.residual_ratio[i] + w * backward.residual_ratio[i];
          track.confidence[i] =
              ResidualConfidence(ratio, options) * (1.0 - disagreement / tolerance);
        } else {
          // They cannot both be right: take the better match, with little confidence.
          const bool take_forward = forward.residual_ratio[i] <= backward.residual_ratio[i];
          const Pass& pass = take_forward ? forward : backward;
          track.position[i] = pass.position[i];
          track.confidence[i] = 0.25 * ResidualConfidence(pass.residual_ratio[i], options);
        }
        track.state[i] = TrackState::kTracked;
      } else if (has_f || has_b) {
        // One pass only (the other lost, or no keyframe on that side): no agreement check possible.
        const Pass& pass = has_f ? forward : backward;
        track.position[i] = pass.position[i];
        track.confidence[i] = 0.5 * ResidualConfidence(pass.residual_ratio[i], options);
        track.state[i] = TrackState::kTracked;
      }
    }
    for (const Seed& seed : point_seeds) {
      const int i = keys.keyframes[seed.keyframe_index].frame - result.first_frame;
      track.position[i] = seed.point;
      track.confidence[i] = 1.0;
      track.state[i] = TrackState::kKeyframe;
    }
    InterpolateLost(&track);
    result.tracks.push_back(std::move(track));
  }
  return result;
}

}  // namespace vmocap
