// Internals the template tracker's files share (not part of the track module's API).
//
// part_templates.cc: part outlines, their rotated templates and locating them in a frame;
// point_pass.cc: one pass (one direction from one keyframe) of frame-to-frame matching;
// pass_fusion.cc: the forward and backward passes blended into a track;
// match_setup.cc: a run's keyframe seeds, match levels and frame pyramids, and its finished tracks.
// Positions are pixels of the point's match level unless said otherwise; angles are image angles
// (radians, atan2(dy, dx), y down).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/track/sad_match.h"
#include "vmocap/track/template_tracker.h"
#include "vmocap/video/video_io.h"

namespace vmocap::track_internal {

inline constexpr double kInfiniteResidual = std::numeric_limits<double>::infinity();

// ---- Part templates (part_templates.cc) ----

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
inline Outline OutlineOf(TrackedPoint point, double length, const TemplateTrackerOptions& options) {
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
  outline.radius = radius * length + options.templates.edge_margin_px;
  return outline;
}

// Half the side of the square window that holds `outline` at any rotation, pixels.
inline int TemplateHalf(const Outline& outline) {
  return static_cast<int>(std::ceil(outline.Extent())) + 1;
}

// A point's templates, cut around its anchor in one image: the part seen at the cut's angle and
// rotated about the anchor in steps of templates.angle_step_deg through the full turn. Template k
// shows the part at image angle base_angle + k * step; its pixel (half, half) is the anchor. A
// frame searches a few angles of the turn, so each rotation is cut when first asked for, from a
// copy of the image around the anchor (cutting all of them after every good match dominated the
// model-guided matching's time: docs/experiments/matching.md#M15).
class TemplateSet {
 public:
  // One rotation's template.
  struct Rotation {
    cv::Mat pixels;       // CV_8UC1
    TemplateSpans spans;  // the outline's pixels inside the cut image
    int pixel_count = 0;  // spans.Pixels()
  };

  // The templates of the part at `anchor` with image angle `angle` in `gray` (texture left at 1:
  // CutTemplates measures it).
  TemplateSet(const cv::Mat& gray,
              const Eigen::Vector2d& anchor,
              double angle,
              const Outline& outline,
              const TemplateTrackerOptions& options);

  double base_angle = 0;  // radians
  double step = 0;        // radians
  int half = 0;           // templates are (2 half + 1) pixels square
  double texture = 1;     // mean absolute difference per pixel of a misplacement (gray levels)

  int count() const { return static_cast<int>(rotations_.size()); }
  // Returns the index of the rotation nearest image angle `angle`.
  int Index(double angle) const;
  // Returns rotation k (0 <= k < count()), cutting it on first use.
  const Rotation& At(int k) const;

 private:
  Outline outline_;
  cv::Mat source_;  // the image around the anchor
  cv::Point origin_{0, 0};
  Eigen::Vector2d anchor_in_source_{0, 0};
  cv::Size image_;
  mutable std::vector<std::optional<Rotation>> rotations_;
};

// Cuts the templates of a part at `anchor` with image angle `angle` in `gray`, and measures their
// texture (the unrotated template against the image displaced by residual.texture_shift_fraction
// of the outline radius, at least a pixel, floored at 2 grey levels per pixel).
TemplateSet CutTemplates(const cv::Mat& gray,
                         const Eigen::Vector2d& anchor,
                         double angle,
                         const Outline& outline,
                         const TemplateTrackerOptions& options);

// The outcome of matching a point's templates near a predicted position and angle.
struct Located {
  bool inside = false;                        // the predicted and matched anchors are in the image
  Eigen::Vector2d point{0, 0};                // matched anchor (pixels)
  double angle = 0;                           // matched image angle of the part (radians)
  double residual_ratio = kInfiniteResidual;  // mean abs difference per pixel / texture
};

// Returns the best match of `set` in `gray` within `radius` pixels of `predicted_point` and
// `angle_steps` rotations either side of `predicted_angle`, by SSDA over the outline's pixels with
// a motion prior (a candidate at the radius pays `motion_prior` times the texture), refined to
// sub-pixel position (parabola) and sub-step angle.
Located Locate(const cv::Mat& gray,
               const TemplateSet& set,
               const Eigen::Vector2d& predicted_point,
               double predicted_angle,
               int radius,
               int angle_steps,
               double motion_prior);

// Confidence of a match from its residual ratio: 1 for a perfect match, 0 at `lost_ratio`.
inline double ResidualConfidence(double ratio, double lost_ratio) {
  return std::clamp(1.0 - ratio / lost_ratio, 0.0, 1.0);
}

// ---- One pass (point_pass.cc) ----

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
        motion_prior_(options.motion_prior.Of(point)) {}

  // Tracks the point into the next frame of the pass. `body_shift` is how far the body moved
  // since the previous frame of the pass (pixels; the head's track, zero when unknown): a lost
  // point is carried along with it.
  Observation Step(const cv::Mat& gray, const Eigen::Vector2d& body_shift);

 private:
  // Re-cuts the templates after the good match `found` as refresh.policy says.
  void Refresh(const cv::Mat& gray, Located* found);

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

  explicit Pass(int frames);

  void Record(int i, const PointPass::Observation& o, int from_keyframe) {
    position[i] = o.point;
    angle[i] = o.angle;
    residual_ratio[i] = o.residual_ratio;
    tracked[i] = o.tracked;
    origin_of[i] = from_keyframe;
  }
};

// Steps every running pass of one direction into frame index `i` (coming from index `previous`),
// recording into `passes`: the head (index `head`, -1: not tracked) first, so that its motion
// carries the lost points along. Each point's pass runs on pyramid level levels[p], in that
// level's coordinates.
void StepPasses(const std::vector<cv::Mat>& pyramid,
                const std::vector<int>& levels,
                int i,
                int previous,
                int head,
                std::vector<std::optional<PointPass>>* running,
                std::vector<Pass>* passes);

// ---- A run's set-up and finish (match_setup.cc) ----

// A keyframe that gives a point: where the point starts its passes.
struct Seed {
  int frame;
  Eigen::Vector2d point;  // anchor, pixels
  double angle;           // image angle of the anchor segment, radians
  double length;          // anchor segment length, pixels
  Outline outline;
};

// The points of one tracking run: their keyframe seeds at full resolution and at each point's match
// level.
struct MatchSetup {
  std::vector<std::vector<Seed>> full_seeds;  // per point, image pixels (the keyframe positions)
  std::vector<std::vector<Seed>> seeds;       // the same at the point's match level
  std::vector<int> levels;                    // per point
  int num_levels = 1;                         // pyramid levels to build per frame
};

// Full-resolution pixel coordinates of level-`level` coordinates `p` (level l+1's pixel i averages
// pixels 2i and 2i+1 of level l), and back.
Eigen::Vector2d FromLevel(const Eigen::Vector2d& p, int level);
Eigen::Vector2d ToLevel(const Eigen::Vector2d& p, int level);

// Levels 0..levels-1 of the gray pyramid of video frame `bgr` (level 0 converted in place, no
// copy); an odd last row or column is dropped before each halving so that every level pixel
// averages exactly 2x2 pixels.
void DecodePyramid8(const cv::Mat& bgr, int levels, std::vector<cv::Mat>* pyramid);

// Checks the keys against the video and the points, and returns empty tracks (every frame lost)
// over the tracked range, with the points' seeds in `setup`. A point's level is set by its
// shortest keyed segment: a part foreshortened at one keyframe must still be matchable there.
PointTracks StartTracks(const VideoReader& video,
                        const KeysFile& keys,
                        const std::vector<TrackedPoint>& points,
                        const TemplateTrackerOptions& options,
                        const std::string& keys_path,
                        MatchSetup* setup);

// Takes the tracks' measured positions from their match levels to full resolution, puts the
// keyframe positions into them and interpolates the lost frames.
void FinishTracks(const MatchSetup& setup, PointTracks* result);

// ---- Pass fusion (pass_fusion.cc) ----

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
           std::vector<char>* redetected);

// Reports lost the re-detected frames (Blend's `redetected`) of frames begin..end where the point
// sits on its twin's track (the other hand, the other foot), compared at full resolution within
// fusion.agreement_fraction of the point's anchor segment.
void DropRedetectionsOnTwins(const MatchSetup& setup,
                             const std::vector<std::vector<char>>& redetected,
                             int begin,
                             int end,
                             const TemplateTrackerOptions& options,
                             PointTracks* result);

}  // namespace vmocap::track_internal
