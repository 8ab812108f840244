// The template-matching + inverse-kinematics initial trajectory (METHOD.md, "the paper's
// contribution"): the linear trajectory between keyframes, corrected in every frame by image points
// tracked through the video (head, hands, feet):
//  - the head: its deviation from the interpolated head is taken up by the root's translation and
//  the
//    trunk's lean (waist and chest), in the proportion the keyframes show: a body that moved
//    between the keyframes translates, one that bent over leans;
//  - each arm and leg: the analytic 2-DOF IK (equations 5-9) puts the tracked hand/foot point on
//  its
//    track, rotating the upper arm/thigh and forearm/shin about the optical axis. The hand/foot
//    keeps its interpolated angle relative to the forearm/shin, so the tracked point (between wrist
//    and hand tip, ankle and toe) is the end of a rigid second link. The branch (which way the
//    elbow/knee bends) is chosen per limb from the keyframes: the anatomical flexion direction
//    where the keyframes show it (side views), else the keyframes' own bend, else theta2 > 0.
// In 3D mode the limbs are solved by damped least squares over all three rotation axes instead.
// Lost track samples are filled by linear interpolation between the nearest tracked samples.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap {

// Whether motion is restricted to the image plane (the paper's configuration) or general 3D.
enum class MotionMode { kPlanar, k3d };

// An image point on the body tracked through the video (template matching gives these).
struct TrackedTarget {
  // The point on the model: from + fraction * (to - from) between two landmarks. For hands and feet
  // both landmarks are on the distal part (l_wrist -> l_hand_tip, l_ankle -> l_toe).
  Landmark from = Landmark::kHeadTop, to = Landmark::kNeck;
  double fraction = 0;
  int first_frame = 0;                                // pixel[i] is frame first_frame + i
  std::vector<std::optional<Eigen::Vector2d>> pixel;  // nullopt where the track is lost
};

// Options of TemplateIkTrajectory.
struct TemplateIkOptions {
  MotionMode mode = MotionMode::kPlanar;
};

// Returns a copy of `pixel` with every lost sample (nullopt) between two tracked ones filled
// linearly and lost samples before the first / after the last tracked one held at that sample. All
// nullopt stays all nullopt.
std::vector<std::optional<Eigen::Vector2d>> FillTrackGaps(
    const std::vector<std::optional<Eigen::Vector2d>>& pixel);

// Returns the bend sign (+1 or -1, SolveTwoLink's bend_sign) for the limb ending in `distal` (a
// hand or foot), from the keyframe poses as described above.
double LimbBendSign(const BodyModel& model,
                    const std::vector<FittedKeyframe>& keyframes,
                    Part distal);

// Returns the initial trajectory for frames keyframes.front().frame .. last_frame. `head`
// (optional) and `limb_ends` (hands and feet, any subset) are the tracked points; limbs with a part
// in `exclude` keep the interpolated pose. Keyframe frames keep their fitted poses.
Trajectory TemplateIkTrajectory(const BodyModel& model,
                                const PinholeCamera& camera,
                                const std::vector<FittedKeyframe>& keyframes,
                                int last_frame,
                                const std::optional<TrackedTarget>& head,
                                const std::vector<TrackedTarget>& limb_ends,
                                const std::vector<Part>& exclude,
                                const TemplateIkOptions& options = {});

}  // namespace vmocap
