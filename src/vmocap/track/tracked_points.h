// The five tracked points (head, hands, feet): anchors on the body, names, per-frame tracks.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vmocap/core/landmarks.h"
#include "vmocap/core/motion_files.h"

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

// Returns the points `keys` does not exclude (a point is excluded with its part) and at least one
// keyframe gives the anchor landmarks of, in enum order.
std::vector<TrackedPoint> DefaultPoints(const KeysFile& keys);

// The track of one point; vectors are indexed by frame - PointTracks::first_frame.
struct PointTrack {
  TrackedPoint point = TrackedPoint::kHead;
  int template_size = 0;  // side (image pixels) of the first keyframe's template window at full
                          // resolution (it is matched on a pyramid level:
                          // TemplateTrackerOptions::templates.match_segment_px)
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

}  // namespace vmocap
