// Template tracking of the head, hands and feet between keyframes (METHOD.md section 3.1): an N x N
// template cut around each point at a keyframe is matched by SSDA in an M x M window around a
// motion-predicted position in every following frame (forward from each keyframe) and every
// preceding frame (backward from the next keyframe); the two passes are blended so that every track
// passes exactly through the keyframe positions. Each frame gets a confidence and a state: a point
// that is hidden (e.g. a hand behind the body) or has left the image is reported lost, with an
// interpolated position for later stages.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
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

// The track of one point; vectors are indexed by frame - PointTracks::first_frame.
struct PointTrack {
  TrackedPoint point = TrackedPoint::kHead;
  int template_size = 0;                  // N (pixels) of the first keyframe's template
  std::vector<Eigen::Vector2d> position;  // pixels (interpolated where lost)
  std::vector<double> confidence;         // 0..1 (1 at keyframes, 0 where lost)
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
  kKeyframeOnly,          // every frame is matched against the keyframe's template
  kUpdateWithDriftCheck,  // the template is re-cut at each confident match, accepted only when the
                          // keyframe template, matched near the new position, agrees within a pixel
  kUpdateEveryFrame  // the template is re-cut at every match below update_residual_ratio; drift
                     // is bounded by the keyframes (forward/backward blend), not by the template
};

// Options of TrackPoints.
struct TemplateTrackerOptions {
  // Template side N = fraction * body size (the larger side of the keyframe landmarks' bounding
  // box), rounded to a multiple of 8 (whole vector rows) and clamped to [min, max] pixels.
  double head_template_fraction = 0.08;
  double limb_template_fraction = 0.07;  // hands and feet
  // 16 rather than 8: on the 145 px tall walker (N would be 8) it halves the mean error (0.81 ->
  // 0.48 px).
  int min_template_size = 16;
  int max_template_size = 64;
  // A keyframe point nearer the image border than N / 2 gets a template shrunk in steps of 8 down
  // to this.
  int border_template_size = 8;
  // Search window M = N + 2 * round(search_radius_fraction * N); a lost point searches twice as
  // far.
  double search_radius_fraction = 1.0;
  // A match is lost when its SAD exceeds lost_residual_ratio times the template's own texture (the
  // mean SAD of the template against its keyframe image displaced by texture_shift_fraction * N
  // pixels); a lost point is found again only below recover_residual_ratio (hysteresis).
  double texture_shift_fraction = 0.25;
  double lost_residual_ratio = 0.5;
  double recover_residual_ratio = 0.4;
  // Forward and backward passes that disagree by more than agreement_fraction * N cannot both be
  // right.
  double agreement_fraction = 0.25;
  // kUpdateEveryFrame re-cuts the template only after a match this good (a partly hidden point's
  // match is worse and must not teach the template the occluder).
  double update_residual_ratio = 0.35;
  // Keyframe-only by measurement (vmocap synth walk / shelf / jumping jacks at 640x480, mean error
  // of tracked visible points): keyframe-only 0.48 / 0.96 / 1.80 px, drift-check 172.6 / 2.16
  // / 2.39 px (on the walk a foot template, re-cut while the foot crossed the floor's edges, ran
  // off along the floor), every-frame 1.53 / 1.90 / 2.87 px. Updating keeps a turning hand or foot
  // matched a little longer (wrongly lost 39-42% instead of 52% on jumping jacks) but the tracks
  // drift, and drift is what the initial trajectory cannot afford; the forward/backward blend
  // already re-anchors on every keyframe.
  TemplateRefresh refresh = TemplateRefresh::kKeyframeOnly;
  SubpixelFit fit = SubpixelFit::kParabola;

  // Checks the options (VMOCAP_CHECK: a caller's mistake).
  void Check() const;
};

// Returns the tracks of `points` from the first to the last keyframe of `keys` (to the video's last
// frame when there is one keyframe). Throws InputError naming `keys_path`: a keyframe beyond the
// video's end, a point whose anchor landmarks no keyframe gives, a template that does not fit in
// the image.
PointTracks TrackPoints(VideoReader& video,
                        const KeysFile& keys,
                        const std::vector<TrackedPoint>& points,
                        const TemplateTrackerOptions& options,
                        const std::string& keys_path = "keys.json");

// Returns the points `keys` does not exclude (a point is excluded with its part) and at least one
// keyframe gives the anchor landmarks of, in enum order.
std::vector<TrackedPoint> DefaultPoints(const KeysFile& keys);

}  // namespace vmocap
