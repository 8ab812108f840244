// The template-ik initial trajectory: keyframe interpolation corrected by tracked points and IK.
//
// METHOD.md, "the paper's contribution": the linear trajectory between keyframes, corrected in
// every frame by image points tracked through the video (head, hands, feet):
//  - the head: its deviation from the interpolated head is taken up by the root's translation
//    and the trunk's lean (waist and chest), in the proportion the keyframes show: a body that
//    moved between the keyframes translates, one that bent over leans;
//  - each arm and leg: the analytic 2-DOF IK (equations 5-9) puts the tracked hand/foot point on
//    its track, rotating the upper arm/thigh and forearm/shin about the optical axis. Where the
//    tracker measured the hand's/foot's image angle too (planar mode), the IK targets the wrist/
//    ankle the point and angle give, and the hand/foot turns to that angle; elsewhere the hand/foot
//    keeps its angle relative to the forearm/shin (interpolated between the nearest frames that
//    measured it, else between the keyframes), so the tracked point is the end of a rigid second
//    link. The branch (which way the elbow/knee bends) is chosen per limb from the keyframes: the
//    anatomical flexion direction where the keyframes show it (side views), else the keyframes'
//    own bend, else theta2 > 0.
// In 3D mode the limbs are solved by damped least squares over all three rotation axes instead.
// Lost track samples are filled by linear interpolation between the nearest tracked samples;
// across a long gap the limb's joint angles are interpolated instead (TemplateIkOptions).
//
// Units and frames: pixels (x right, y down), image angles in radians (atan2(dy, dx)), poses in the
// camera frame (core/camera.h), metres. Frames are video frame numbers.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap {

// An image point on the body tracked through the video (template matching gives these).
struct TrackedTarget {
  // The point on the model: from + fraction * (to - from) between two landmarks. For hands and feet
  // both landmarks are on the distal part (l_wrist -> l_hand_tip, l_ankle -> l_toe).
  Landmark from = Landmark::kHeadTop, to = Landmark::kNeck;
  double fraction = 0;
  int first_frame = 0;                                // pixel[i] is frame first_frame + i
  std::vector<std::optional<Eigen::Vector2d>> pixel;  // nullopt where the track is lost
  // Image angle of from -> to (radians, atan2(dy, dx), y down) where the tracker measured it, by
  // frame like `pixel`; empty, or nullopt in a frame, where it did not.
  std::vector<std::optional<double>> angle_rad;
};

// Options of TemplateIkTrajectory.
struct TemplateIkOptions {
  // kPlanar: limbs solved in the image plane (the paper's analytic IK); k3d: by damped least
  // squares over all three rotation axes. The pipeline sets it from --mode.
  MotionMode mode = MotionMode::kPlanar;
  // A limb without a track of its own in a keyframe interval follows its tracked twin's motion
  // there when, in both keyframes, its measured landmarks lie within this distance (metres, in the
  // image at the landmark's depth, >= 0) of where the twin's mirrored pose puts them
  // (TwinFollowers). 0.1 m couples a squat's legs and not a walk's
  // (docs/experiments/initial-trajectory.md#I2).
  double twin_follow_max_miss_m = 0.1;
  // Across a track gap of at least this many frames (>= 0; 0 turns it off) the limb's joint angles
  // are interpolated between the solved poses at its ends instead of solving the limb for the
  // straight-line gap fill, which a hand lost for most of a swing is far from
  // (docs/experiments/initial-trajectory.md#I4).
  int joint_interpolation_min_gap_frames = 20;

  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// Returns a copy of `pixel` with every lost sample (nullopt) between two tracked ones filled
// linearly and lost samples before the first / after the last tracked one held at that sample. All
// nullopt stays all nullopt.
std::vector<std::optional<Eigen::Vector2d>> FillTrackGaps(
    const std::vector<std::optional<Eigen::Vector2d>>& pixel);
// FillTrackGaps for image angles (radians): each gap turns the shorter way between its ends.
std::vector<std::optional<double>> FillAngleGaps(const std::vector<std::optional<double>>& angle);

// Returns the bend sign (+1 or -1, SolveTwoLink's bend_sign) for the limb ending in `distal` (a
// hand or foot), from the keyframe poses as described above.
double LimbBendSign(const BodyModel& model,
                    const std::vector<FittedKeyframe>& keyframes,
                    Part distal);

// Returns, for each keyframe interval i (the frames after keyframes[i] up to the next keyframe; the
// last one up to last_frame), the upper parts of the limbs that follow their twin's motion there:
// the limb has no track sample inside the interval (no tracked point, or lost throughout) while its
// twin has, neither has an excluded part, and both keyframes of the interval measure the limb's
// landmarks within options.twin_follow_max_miss_m of where the twin's mirrored pose puts them (a
// squat's legs, not a walk's). Planar mode only (options.mode;
// docs/experiments/initial-trajectory.md#I3). Calls options.Check().
std::vector<std::vector<Part>> TwinFollowers(const BodyModel& model,
                                             const PinholeCamera& camera,
                                             const std::vector<FittedKeyframe>& keyframes,
                                             int last_frame,
                                             const std::vector<TrackedTarget>& limb_ends,
                                             const std::vector<Part>& exclude,
                                             const TemplateIkOptions& options = {});

// Sets each follower (TwinFollowers) in `refined` to its pose in `initial` turned by its twin's
// change from `initial` to `refined`, mirrored: the refinement sees a far limb hidden behind the
// near one hardly at all, while it corrects the near one. `initial` and `refined` cover the same
// frames; empty `followers` (no template-ik trajectory) change nothing.
void FollowTwinsAfterRefinement(const std::vector<FittedKeyframe>& keyframes,
                                const std::vector<std::vector<Part>>& followers,
                                const Trajectory& initial,
                                Trajectory* refined);

// Returns the initial trajectory for frames keyframes.front().frame .. last_frame. `head`
// (optional) and `limb_ends` (hands and feet, any subset) are the tracked points; limbs with a part
// in `exclude` keep the interpolated pose. A limb TwinFollowers names for an interval takes its
// interpolated pose there turned by its twin's deviation from the twin's (after following the
// head), mirrored; those limbs per interval go to `followers` when given (for
// FollowTwinsAfterRefinement). Keyframe frames keep their fitted poses. VMOCAP_CHECK: `keyframes`
// as InterpolateKeyframes requires them, hand and foot targets on one part; calls options.Check().
Trajectory TemplateIkTrajectory(const BodyModel& model,
                                const PinholeCamera& camera,
                                const std::vector<FittedKeyframe>& keyframes,
                                int last_frame,
                                const std::optional<TrackedTarget>& head,
                                const std::vector<TrackedTarget>& limb_ends,
                                const std::vector<Part>& exclude,
                                const TemplateIkOptions& options = {},
                                std::vector<std::vector<Part>>* followers = nullptr);

}  // namespace vmocap
