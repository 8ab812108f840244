// Template tracking of the head, hands and feet between keyframes (METHOD.md section 3.1): an N x N
// template cut around each point at a keyframe is matched by SSDA in an M x M window around a
// motion-predicted position in every following frame (forward from each keyframe) and every
// preceding frame (backward from the next keyframe); the two passes are blended so that every track
// passes exactly through the keyframe positions. Each frame gets a confidence and a state: a point
// that is hidden (e.g. a hand behind the body) or has left the image is reported lost, with an
// interpolated position for later stages.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vmocap/core/landmarks.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/track/sad_match.h"
#include "vmocap/video/video_io.h"

namespace vmocap {

// What a track says about its point in one frame.
enum class TrackState {
  kTracked,  // matched in this frame
  kLost,     // occluded or outside the image: the position is interpolated, not measured
  kKeyframe  // the user's keyframe position
};

// The five tracked points.
enum class TrackedPoint { kHead, kLHand, kRHand, kLFoot, kRFoot };
inline constexpr int kNumTrackedPoints = 5;

// Where a tracked point sits on the body: point = from + fraction * (to - from), in the image as on
// the model (so inverse kinematics can compute the same point on the body model).
struct PointAnchor {
  Landmark from, to;
  double fraction;
};

// Returns the anchor of `point`: head 0.45 of the way from head_top to neck (the face), hand
// halfway from wrist to hand_tip (the palm), foot halfway from ankle to toe.
PointAnchor AnchorOf(TrackedPoint point);
// Returns the body part `point` lies on (head, l_hand, ...), as keys.json's "exclude" names it.
Part PartOf(TrackedPoint point);
// Returns the point's name in tracks.json and on the command line: head, l_hand, r_hand, l_foot,
// r_foot.
const std::string& TrackedPointName(TrackedPoint point);
// Returns the point named `name`, or std::nullopt.
std::optional<TrackedPoint> TrackedPointFromName(std::string_view name);
// Returns the state's name in tracks.json: tracked, lost, keyframe.
const std::string& TrackStateName(TrackState state);
// Returns the state named `name`, or std::nullopt.
std::optional<TrackState> TrackStateFromName(std::string_view name);

// Returns the anchor position of `point` from `joints` (pixels), or std::nullopt when `from` or
// `to` is missing.
std::optional<Eigen::Vector2d> AnchorPosition(TrackedPoint point, const Landmarks2d& joints);
// Returns the anchor position of `point` from all 20 landmarks (pixels).
Eigen::Vector2d AnchorPosition(TrackedPoint point,
                               const std::array<Eigen::Vector2d, kNumLandmarks>& joints);
// Returns the image angle of `point`'s anchor segment (from -> to, as PointTrack::angle_rad) from
// all 20 landmarks (pixels).
double AnchorAngle(TrackedPoint point, const std::array<Eigen::Vector2d, kNumLandmarks>& joints);

// The track of one point; vectors are indexed by frame - PointTracks::first_frame.
struct PointTrack {
  TrackedPoint point = TrackedPoint::kHead;
  int template_size = 0;  // side (image pixels) of the first keyframe's template window at full
                          // resolution (it is matched on a pyramid level: match_segment_px)
  std::vector<Eigen::Vector2d> position;  // pixels (interpolated where lost)
  // Image-plane angle of the part's axis (anchor landmark `from` towards `to`), radians,
  // atan2(dy, dx) in image coordinates (y down); interpolated where lost.
  std::vector<double> angle_rad;
  std::vector<double> confidence;  // 0..1 (1 at keyframes, 0 where lost)
  std::vector<TrackState> state;
};

// Tracks of several points over the frames first_frame..last_frame (inclusive).
struct PointTracks {
  int first_frame = 0, last_frame = 0;
  std::vector<PointTrack> tracks;
  int num_frames() const { return last_frame - first_frame + 1; }
};

// How templates evolve along a pass.
enum class TemplateRefresh {
  kKeyframeOnly,          // every frame is matched against the keyframe's templates
  kUpdateWithDriftCheck,  // the templates are re-cut at each confident match, accepted only when
                          // the keyframe's templates, matched near the new position, agree within
                          // a pixel
  kUpdateEveryFrame  // the templates are re-cut at every match below update_residual_ratio; drift
                     // is bounded by the keyframes (forward/backward blend), not by the template
};

// Options of TrackPoints.
//
// A point's template is the image of its part only: an outline (a capsule along the anchor segment
// for a hand or a foot, a disc for the head, sized from the keyframe landmarks like the body
// model's proportions) plus a rim of edge_margin_px, cut at the keyframe and pre-rotated in steps
// of angle_step_deg. Each frame searches positions in a window around the predicted position and
// angles around the predicted angle, with SSDA over the outline's pixels only. Measured on vmocap
// synth's walk (640x480, hands 16 px long, feet 19 px): an unmasked, unrotated 16 x 16 square lost
// 85% of the visible frames (the background moving behind a thin hand or foot and the foot's
// pitch change both break the match).
struct TemplateTrackerOptions {
  // Each point is matched on the coarsest level of a 2x2 pyramid (up to 4 halvings) where its
  // anchor segment is still this long, pixels (the 640x480 synthetic clips' 12-20 px hands and
  // feet at full resolution). Measured with `vmocap points --tracker appearance` on 1920x1440
  // synthetic clips (mean px where tracked / wrongly lost / seconds): walk 16: 8.49 / 32.4% / 7.4,
  // 24: 8.45 / 32.4% / 6.0, full resolution 6.77 / 26.8% / 16.7; 60 frames of jumping jacks 16:
  // 3.40 / 46.2% / 4.6, 24: 3.44 / 44.8% / 13.1, full resolution 41.96 / 42.8% / 28.2 (the wide
  // full-resolution windows hold more look-alikes); the 1080x1920 balance clip 66 s -> 4.6 s.
  // Pixel lengths below (rim, search radii) are pixels of the point's match level.
  double match_segment_px = 16;
  // Rim of background kept around the outline, pixels: the part's edges are most of what locates a
  // small, evenly coloured hand.
  double edge_margin_px = 1.0;
  // Angle step of the pre-rotated templates, degrees, and how many steps either side of the
  // predicted angle each frame searches.
  double angle_step_deg = 7.5;
  int angle_search_steps = 2;
  // Tried and not kept: templates also stretched along the part's axis about the anchor (factors
  // 2^(j/4), |j| <= 4, one step searched either side of the last match's), for a foot pointed down
  // at the camera (the jumping jacks' feet 17-23 px long on the ground, 30-34 px in the air) or a
  // foreshortened hand. `vmocap points --truth`, mean px where tracked / wrongly lost, jumping
  // jacks, bench paper's walk, shelf (now 2.70 / 22.0%, 1.16 / 3.7%, 1.24 / 0.0%): hands and
  // feet 3.84 / 15.7%, 1.60 / 5.7%, 2.56; hands only 3.25 / 19.8%, 1.33 / 4.1%, 1.54; feet
  // only 2.63 / 21.3%, 1.33 / 5.9%, 2.23; in the model-guided matching alone 3.02 / 17.2%, 1.31
  // / 3.1%, 1.83. Every extra degree of freedom finds look-alikes as well as the part: the
  // air-borne foot over the floor's dark tiles was still lost.
  //
  // Search radius R = search_radius_fraction * L + velocity_allowance * |v| pixels (L: the anchor
  // segment's length, v: the last frame-to-frame motion), at least min_search_radius_px; a lost
  // point searches twice as far. A pass starts from its keyframe with v = 0, so a hand moving
  // faster than about R per frame there is lost at the first step (jumping jacks keyed mid-swing).
  // Tried and not kept (vmocap synth jumping jacks keyed every 16 frames, mean px where tracked /
  // wrongly lost): a first step searching 1 L and twice the angles gave the appearance tracker
  // 1.25 / 28.0% -> 1.56 / 18.1% (its maximum 14 -> 39 px: a look-alike within reach) and the model
  // tracker 2.44 / 8.0% -> 2.50 / 4.0%; starting with the motion of the pass that arrived at the
  // keyframe gave 1.59 / 24.3% and 2.64 / 7.3%.
  double search_radius_fraction = 0.5;
  double velocity_allowance = 0.5;
  int min_search_radius_px = 4;
  // A lost point is carried along with the body (the head's track, when the head is among the
  // points tracked) and searched for within twice the angle steps either side, at a radius of the
  // larger of twice the normal radius and lost_search_growth_fraction * L per frame lost, up to
  // lost_search_max_fraction * L: a hand or foot moves relative to the body while it is hidden.
  // By measurement (appearance tracker, walk / jacks mean px): a cap of 3 L wrongly re-found the
  // jumping feet on each other (6.6 px), 1.5 L did not (1.1 px), 1 L left the walk's hand lost
  // (5.0 px).
  double lost_search_growth_fraction = 0.25;
  double lost_search_max_fraction = 1.5;
  // Motion prior: a candidate at the search radius pays this many times the template's texture
  // (squared in the distance from the prediction), so that of two look-alike parts (the swinging
  // foot passing the standing one) the predicted one wins. A lost point searches without it.
  // Per kind of point, by measurement (vmocap synth walk, shelf, jumping jacks, 640x480): feet
  // 0 / 1 / 3 gave walk feet 9.8 / 5.2 / 1.3 px mean with every match accepted, but 3 lost the
  // jumping feet (14-25 px) and 1 is the best compromise once passes are checked against each
  // other; hands 0 / 1 / 3 gave shelf 2.4 / 133 / 127 px (a hand accelerates too hard for a
  // constant-velocity prediction to pin it).
  double head_motion_prior = 0.0;
  double hand_motion_prior = 0.0;
  double foot_motion_prior = 1.0;
  // Returns the motion prior of `point`.
  double MotionPriorOf(TrackedPoint point) const;
  // A match is lost when its mean absolute difference per outline pixel exceeds lost_residual_ratio
  // times the template's own texture (the same against its keyframe image displaced by
  // texture_shift_fraction * outline radius, at least a pixel); a lost point is found again only
  // below recover_residual_ratio (hysteresis). By measurement (template-ik, start and end keys,
  // mean px on vmocap bench paper's walk / shelf): 0.5 / 0.4 gave 9.2 / 26.5 (a correctly tracked
  // turning foot or hand reaches 0.6-1.0 as its shading and the background at its rim change, so
  // most visible frames were lost); 0.8 / 0.5 gave 8.8 / 12.0; 0.9 / 0.6 gives 5.9 / 12.0; 1.0 /
  // 0.8 gave 5.1 / 12.0 but then a hand sliding behind a plain shirt is tracked onto it
  // (template_tracker_test's occlusion case): a lost point must match well to come back.
  double texture_shift_fraction = 0.5;
  double lost_residual_ratio = 0.9;
  double recover_residual_ratio = 0.6;
  // Forward and backward passes that disagree by more than agreement_fraction * L cannot both be
  // right; which one is wrong (usually locked onto a look-alike) cannot be told, so the frame is
  // reported lost.
  double agreement_fraction = 0.25;
  // Unless one of them matches below clearly_better_fraction of the other's residual ratio: then
  // that one is kept (clearly_better_fraction 0 turns this off). A pass that has lost a hand can go
  // on "tracking" what was behind it: on a 1920x1440 synthetic shelf reach the forward pass stayed
  // where the hand had hung over the trousers, at 0.87 of the texture (the template's outline is
  // wider than a hand seen from the side), while the backward pass followed the hand at 0.28-0.72;
  // every frame was lost and template-ik + refine came to 68.6 px mean, 15.1 px with this rule. At
  // 640x480 (walk, shelf, jumping jacks, both trackers) only the jacks' appearance tracker
  // changed: 1.13 px / 53.9% wrongly lost -> 1.10 / 52.6% (0.7: 1.74 / 50.7%, a look-alike kept).
  // Two good matches differ by that factor by chance (an exact copy of the hand left behind:
  // 0.03 against 0.07), so the ratios must also be clearly_better_margin apart.
  double clearly_better_fraction = 0.5;
  double clearly_better_margin = 0.25;
  // Where both passes are lost, their best re-detections that are each below
  // redetect_residual_ratio (too poor for recover_residual_ratio) and agree within
  // redetect_agreement_fraction * L are taken as tracked, unless they sit on the twin point's
  // track (the other foot); redetect_agreement_fraction 0 turns this off. The walk's standing foot
  // matches at 0.7-0.8 while lost, in both passes, every frame. Measured on vmocap bench paper's
  // walk (template-ik mean px; `vmocap points --tracker appearance --truth`: wrongly lost, mean px
  // where tracked) and the front-view builtin:wave (its waving hand, mean px where tracked):
  // off: 4.42, 37.4%, 1.13, wave 1.68; ratio 0.9: 3.55, 31.9%, 1.07, wave 5.25 (both passes find
  // the same look-alike while the hand turns); 0.8: 3.62, wave 2.45; 0.75: 3.73, 35.4%, 1.10, wave
  // 1.68. Without the twin check (ratio 0.9) 3.76: both passes find the other foot as the swinging
  // foot passes it. Agreement 0.1 / 0.05 L changed little (3.55 / 3.57 at 0.9).
  double redetect_agreement_fraction = 0.25;
  double redetect_residual_ratio = 0.75;
  // Tracking along a guide (TrackPointsAlongGuide): the search radius around the guide's position,
  // guided_search_fraction * L pixels (at least min_search_radius_px), the motion prior toward it,
  // the share of the part's model pixels that must be unoccluded for a match to be tried, the
  // residual ratio above which a match is rejected, and the one below which a match's templates
  // replace the previous frame's. By measurement (vmocap bench paper, template-ik + refine, walk /
  // shelf mean px; and the walk's tracks wrongly lost where visible): motion prior 0 / 0.25 / 1
  // gave 2.01 / 1.25 / 1.79 px walk (the prior at 1 pulls the match off the part toward a guide
  // that is a pixel or two off, and the worse SAD there is then rejected: 23% wrongly lost; 0.25:
  // 4.9%); rejection ratio 0.9 / 1.2 gave 1.79 / 1.24 px walk, the shelf 2.44 either way (the
  // refinement tolerates a poor target better than a gap; a textured background matches a hand at
  // about 1.0-1.3).
  double guided_search_fraction = 0.3;
  double guided_motion_prior = 0.25;
  double guided_min_visible_fraction = 0.5;
  double guided_lost_residual_ratio = 1.2;
  double guided_update_residual_ratio = 0.5;
  // Where the guide's window gives no match below guided_lost_residual_ratio, a wider window of
  // F * L around the same centres is searched (F per kind of point: WideSearchFractionOf; 0 turns
  // it off), and its best match is taken when below guided_wide_lost_residual_ratio: the guide is a
  // refined model, which can be a hand's length off where a limb swings fast, and a match that far
  // from it has to be clearly good. Off for the feet: the other foot, and the
  // foot's shadow, are often within a foot's length; on the real 12 fps dribble
  // (examples/real/run.sh) the wide search found the right foot on such a look-alike in frame 11
  // and the leg swept off into empty space (mean residual 17.64 -> 17.69), the hands alone left the
  // dribble as it was. Measured for all five points with `vmocap points --tracker model --truth`
  // (mean px where tracked / wrongly lost) at fraction / ratio 1.0 / 0.6, 1.0 / 0.8, 0.6 / 0.9, 1.0
  // / 1.0, 1.0 / 1.2: jumping jacks 3.26 / 28.9% (off) -> 3.26 / 26.2%, 2.67 / 21.3%, 2.68
  // / 20.0%, 3.10 / 12.6%, 2.99 / 9.2%; bench paper's walk 1.16 / 3.7% (off) -> unchanged at 0.8
  // and below, 1.18 / 3.7% at 0.6 / 0.9, 1.72 / 0.6% (a hand 26 px off) at 1.0 / 1.0; the shelf
  // unchanged throughout. Widening the guide's window itself instead (0.3 -> 0.6 / 1.0 L, every
  // match accepted below 1.2) gave the jacks 2.52 / 14.3% and 2.68 / 9.5% but the walk 1.73
  // and 3.91 px. RunTrack's re-tracking uses it too. Head and hands only, at 1.0 / 0.8 (template-ik
  // + refine, mean px): jumping jacks 5.96 -> 5.06, CMU 131_01 walk 15.58 -> 15.94 (all five
  // points: 15.52), bench paper's walk and shelf and builtin:wave unchanged; the jacks' points 3.26
  // / 28.9% -> 2.70 / 22.0% (all five: 2.67 / 21.3%); at 1.0 / 0.9 and 1.0 / 1.0 the jacks' points
  // came to 2.73 / 20.0% and 3.06 / 16.2%, but the walk had a hand 26 px off again (1.68
  // / 1.0%, 1.72 / 0.6%).
  double head_wide_search_fraction = 1.0;
  double hand_wide_search_fraction = 1.0;
  double foot_wide_search_fraction = 0.0;
  double guided_wide_lost_residual_ratio = 0.8;
  // Returns the wide search's fraction F of `point`.
  double WideSearchFractionOf(TrackedPoint point) const;
  // Tried and not kept: a further centre at the previous frame's match plus its motion (radius 1 L
  // + velocity_allowance * |v|), for where the guide is a limb's length off (the jumping jacks'
  // refined model puts a lost hand 14 px, 1 L, from truth on average). Searched with the guide's
  // centres: jacks 2.70 / 22.0% -> 2.22 / 11.5% (0.5 L: 2.33 / 12.5%), but bench paper's walk
  // 1.16 -> 5.50 px (its hand followed onto a look-alike, which the re-tracked refinement then
  // followed); kept within 1 L of the guide: jacks 2.20 / 17.2%, walk 3.96; only where the guide's
  // windows have no match, accepted below 0.8 / 1.0 / 1.2: jacks 2.99 / 19.8%, 2.90 / 16.6%, 3.51 /
  // 8.4% (max 45 px), walk 1.16, 1.91, 1.94.
  //
  // Tried and not kept: where the guide gives no match, searching the circle the wrist (ankle) can
  // be on around the guide's elbow (knee), with the hand (foot) turned as the guide has it and
  // straight on. On the jumping jacks, whose refined model keeps the upper arms but folds a forearm
  // down, the left hand is lost there in 69% of the frames; with the true anchors as the guide
  // every one of its matches is at 0.14-0.95, yet the circle's best match, taken below 0.6 / 0.9 /
  // 1.2, gave the jacks 2.82 px / 27.9% wrongly lost, 2.99 / 23.8% (max 53 px) and 4.73 / 15.6%
  // (max 84 px) and the walk 1.17 / 3.7%, 1.74 / 0.0% (a hand 23 px off), 1.74 / 0.0%: a circle
  // of such small parts holds look-alikes (`vmocap points --tracker model --truth`; now 2.83 /
  // 28.2% and 1.17 / 3.7%).
  // kUpdateEveryFrame re-cuts the templates only after a match this good (a partly hidden point's
  // match is worse and must not teach the template the occluder). Jumping jacks' hands brighten
  // overhead (lit from above) until they match their keyframe templates at 1-3 times the texture,
  // so following them needs updates at poorer matches, but those drift (appearance tracker, start
  // and end keys, mean px where tracked / wrongly lost): 0.35: 2.56 / 47.0%, 0.6: 4.60 / 44.9%,
  // 0.8: 3.52 / 30.7% (left hand 9.0% lost but 2.85 px off).
  double update_residual_ratio = 0.35;
  TemplateRefresh refresh = TemplateRefresh::kKeyframeOnly;
  SubpixelFit fit = SubpixelFit::kParabola;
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

// Returns the points `keys` does not exclude (a point is excluded with its part) and at least one
// keyframe gives the anchor landmarks of, in enum order.
std::vector<TrackedPoint> DefaultPoints(const KeysFile& keys);

}  // namespace vmocap
