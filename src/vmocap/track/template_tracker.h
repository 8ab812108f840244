// Template matching of the head, hands and feet between keyframes (METHOD.md section 3.1).
//
// TrackPoints: a template of each point's part, cut at a keyframe, is matched by SSDA (sad_match.h)
// in a window around a motion-predicted position in every following frame (forward from each
// keyframe) and every preceding frame (backward from the next keyframe); the two passes are
// blended so that every track passes exactly through the keyframe positions. Each frame gets a
// confidence and a state: a point that is hidden (e.g. a hand behind the body) or has left the
// image is reported lost, with an interpolated position for later stages.
//
// TrackPointsAlongGuide: each frame is matched near where a body model fitted to the video puts the
// point, against the templates of the keyframes around it and of the last good match.
//
// A point's template is the image of its part only: an outline (a capsule along the anchor segment
// for a hand or a foot, a disc for the head, sized from the keyframe landmarks like the body
// model's proportions) plus a rim, cut at the keyframe and pre-rotated; the search covers
// positions and angles, and SSDA sums over the outline's pixels only (matching.md#M1).
//
// Options: each default's history is an entry Mn of docs/experiments/matching.md. Units: L is the
// point's anchor segment length; pixel lengths are pixels of the pyramid level the point is matched
// on; a residual ratio is a match's mean absolute difference per outline pixel divided by the
// template's texture (residual.texture_shift_fraction).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/core/motion_files.h"
#include "vmocap/track/tracked_points.h"
#include "vmocap/video/video_io.h"

namespace vmocap {

// How a pass's templates evolve (TrackPoints; `vmocap points --refresh`).
enum class TemplateRefresh {
  kKeyframeOnly,          // every frame is matched against the keyframe's templates
  kUpdateWithDriftCheck,  // the templates are re-cut at each confident match, accepted only when
                          // the keyframe's templates, matched near the new position, agree within
                          // a pixel
  kUpdateEveryFrame  // the templates are re-cut at every match below refresh.update_residual_ratio;
                     // drift is bounded by the keyframes (forward/backward blend), not by the
                     // template
};

// Options of TrackPoints and TrackPointsAlongGuide (both call Check() first).
struct TemplateTrackerOptions {
  // The part templates.
  struct Templates {
    // A point is matched on the coarsest level of a 2x2 box pyramid (up to 4 halvings) where its
    // anchor segment is still this long, pixels: a dozen or so pixels locate a part
    // (matching.md#M2).
    double match_segment_px = 16;
    // Rim of background kept around the outline, pixels: the part's edges are most of what locates
    // a small, evenly coloured hand.
    double edge_margin_px = 1.0;
    // Angle step of the pre-rotated templates, degrees.
    double angle_step_deg = 7.5;
  } templates;

  // One frame's search in a pass: within R = radius_fraction * L + velocity_allowance * |v| pixels
  // (v: the last frame-to-frame motion, 0 at the keyframe: matching.md#M4), at least
  // min_radius_px, and angle_steps rotation steps either side of the predicted angle.
  struct Search {
    double radius_fraction = 0.5;
    double velocity_allowance = 0.5;
    int min_radius_px = 4;  // also the guided search's minimum
    int angle_steps = 2;
    // A lost point rides with the head's track and is searched at twice the angle steps, within
    // max(2 R, lost_growth_fraction * L per frame lost) up to lost_max_fraction * L
    // (matching.md#M5).
    double lost_growth_fraction = 0.25;
    double lost_max_fraction = 1.5;
  } search;

  // Motion prior per kind of point: a candidate at the search radius pays this many times the
  // template's texture (squared in the distance from the prediction), so that of two look-alikes
  // the predicted one wins; a lost point searches without it. Feet 1, hands 0 (matching.md#M6).
  struct MotionPrior {
    double head = 0.0;
    double hand = 0.0;  // a hand accelerates too hard for a constant-velocity prediction
    double foot = 1.0;  // the swinging foot passing the standing one
    // Returns the prior of `point`'s kind.
    double Of(TrackedPoint point) const;
  } motion_prior;

  // When a pass loses and finds again a point.
  struct Residual {
    // The texture: the template's mean absolute difference per pixel against its keyframe image
    // displaced by this fraction of the outline radius (at least a pixel).
    double texture_shift_fraction = 0.5;
    // A match above lost_ratio is lost; a lost point is found again only below recover_ratio, so a
    // hand sliding behind a plain shirt is not tracked onto it (matching.md#M7).
    double lost_ratio = 0.9;
    double recover_ratio = 0.6;
  } residual;

  // Blending the forward and backward passes.
  struct Fusion {
    // Passes further apart than agreement_fraction * L cannot both be right: the frame is lost,
    // unless one matches below clearly_better_fraction of the other's residual ratio and
    // clearly_better_margin below it; that one is then kept (fraction 0: never; matching.md#M8).
    double agreement_fraction = 0.25;
    double clearly_better_fraction = 0.5;
    double clearly_better_margin = 0.25;
    // Where both passes are lost, re-detections each below redetect_residual_ratio that agree
    // within redetect_agreement_fraction * L, off the twin point's track, are tracked (0: off;
    // matching.md#M9).
    double redetect_agreement_fraction = 0.25;
    double redetect_residual_ratio = 0.75;
  } fusion;

  // How a pass's templates evolve.
  struct Refresh {
    TemplateRefresh policy = TemplateRefresh::kKeyframeOnly;
    // kUpdateEveryFrame re-cuts the templates only after a match below this ratio: a partly hidden
    // point's match must not teach the template the occluder (matching.md#M14).
    double update_residual_ratio = 0.35;
  } refresh;

  // Matching along a guide (TrackPointsAlongGuide; matching.md#M10).
  struct Guided {
    // Search radius around the guide's position (and its alternative), * L pixels.
    double search_fraction = 0.3;
    // Motion prior toward the guide (as motion_prior): at 1 it pulls the match off the part toward
    // a guide a pixel or two off.
    double motion_prior = 0.25;
    // Share of the part's model pixels that must be unoccluded for a match to be tried.
    double min_visible_fraction = 0.5;
    // A best match above this ratio is rejected: the refinement tolerates a poor target better
    // than a gap (a textured background matches a hand at about 1.0-1.3).
    double lost_residual_ratio = 1.2;
    // A match below this ratio replaces the previous good match's templates.
    double update_residual_ratio = 0.5;
    // Where the guide's window holds no usable match: a window of F * L around the same centres
    // (F per kind of point, 0: off), its best match taken below lost_residual_ratio. The guide can
    // be a hand's length off a fast limb; off for the feet, whose look-alikes are near
    // (matching.md#M11).
    struct WideSearch {
      double head = 1.0;
      double hand = 1.0;
      double foot = 0.0;
      double lost_residual_ratio = 0.8;
      // Returns F of `point`'s kind.
      double FractionOf(TrackedPoint point) const;
    } wide;
  } guided;

  // TrackPoints runs a keyframe interval's backward passes on a second thread while the forward
  // passes run; false: one after the other (the result is the same).
  bool parallel_passes = true;

  // Checks the options (VMOCAP_CHECK: a caller's mistake).
  void Check() const;
};

// Returns the tracks of `points` from the first to the last keyframe of `keys` (to the video's last
// frame when there is one keyframe). The video is streamed: only the frames of one keyframe
// interval are held. The head is tracked as well when the keys give it (its motion carries lost
// points along), whether or not `points` has it; only `points` are returned. Throws InputError
// naming `keys_path`: a keyframe beyond the video's end, a point whose anchor landmarks no keyframe
// gives, a template mostly outside the image.
PointTracks TrackPoints(VideoReader& video,
                        const KeysFile& keys,
                        const std::vector<TrackedPoint>& points,
                        const TemplateTrackerOptions& options,
                        const std::string& keys_path = "keys.json");

// Where a body model fitted to the video puts a tracked point in one frame.
struct PointGuide {
  Eigen::Vector2d position{0, 0};  // the point's anchor, pixels
  double angle_rad = 0;            // image angle of the anchor segment (as PointTrack::angle_rad)
  double visible_fraction = 1;     // share of the part's pixels no other part covers, 0..1
  // A second place to look, e.g. where the template tracker alone found the point (pixels,
  // radians); searched as well when set, the better match wins.
  std::optional<Eigen::Vector2d> alternative_position;
  double alternative_angle_rad = 0;
};
// The guide of `point` in video frame `frame` (positions in full-resolution image pixels).
using PointGuideFunction = std::function<PointGuide(TrackedPoint point, int frame)>;

// Returns the tracks of `points` over the same frames as TrackPoints, each frame matched near where
// `guide` (e.g. the refined body model) puts the point (and near its alternative position), against
// the templates of the keyframes before and after it and those of the previous frame's good match
// (the best match wins): a point the guide says is more than half covered by other parts, or whose
// best match is poor, is lost. Throws InputError as TrackPoints does.
PointTracks TrackPointsAlongGuide(VideoReader& video,
                                  const KeysFile& keys,
                                  const std::vector<TrackedPoint>& points,
                                  const PointGuideFunction& guide,
                                  const TemplateTrackerOptions& options,
                                  const std::string& keys_path = "keys.json");

}  // namespace vmocap
