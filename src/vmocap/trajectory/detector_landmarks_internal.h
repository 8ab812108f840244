// Internals of the detector trajectory (detector_trajectory.cc), in detector_landmarks.cc: the
// detector's 3D segments and their lengths over the clip, and how sure each fitted landmark is.
#pragma once

#include <array>
#include <cstddef>
#include <iterator>
#include <optional>
#include <utility>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/trajectory/detector_trajectory.h"

namespace vmocap::detector_internal {

using Observed = std::array<std::optional<ObservedLandmark>, kNumLandmarks>;

// The segments whose depth the detector's 3D landmarks give: start and end landmark.
inline constexpr std::pair<Landmark, Landmark> kDepthSegments[] = {
    {Landmark::kLShoulder, Landmark::kLElbow},
    {Landmark::kLElbow, Landmark::kLWrist},
    {Landmark::kRShoulder, Landmark::kRElbow},
    {Landmark::kRElbow, Landmark::kRWrist},
    {Landmark::kLHip, Landmark::kLKnee},
    {Landmark::kLKnee, Landmark::kLAnkle},
    {Landmark::kRHip, Landmark::kRKnee},
    {Landmark::kRKnee, Landmark::kRAnkle},
    {Landmark::kLAnkle, Landmark::kLToe},
    {Landmark::kRAnkle, Landmark::kRToe},
    {Landmark::kLShoulder, Landmark::kRShoulder},
    {Landmark::kLHip, Landmark::kRHip}};
inline constexpr size_t kNumDepthSegments = std::size(kDepthSegments);
// The first kNumLimbDepthSegments are limb segments (the rest the shoulders' and hips' widths).
inline constexpr size_t kNumLimbDepthSegments = 10;
static_assert(kDepthSegments[kNumLimbDepthSegments].first == Landmark::kLShoulder &&
              kDepthSegments[kNumLimbDepthSegments].second == Landmark::kRShoulder);

// MediaPipe's hand landmark (the knuckles) stands in the hand tips' entries.
inline bool IsKnuckles(Landmark l) { return l == Landmark::kLHandTip || l == Landmark::kRHandTip; }

// Where on the model a detected point sits: a part and a point in it (metres, the part's frame).
struct PointOnModel {
  Part part;
  Eigen::Vector3d point_in_part;
};
// Landmark `l` as the detector places it in a frame whose landmarks are `joints` (the knuckles
// hand_fraction of the way to the hand's tip, a wrist or an ankle options.along of its segment
// beyond the joint: a wrist onto the hand where the frame's knuckles are usable).
PointOnModel DetectedPoint(const BodyModel& model,
                           Landmark l,
                           const Observed& joints,
                           const DetectorTrajectoryOptions& options);
// The segment ending at a landmark DetectorTrajectoryOptions::along places (the wrists' forearms,
// the ankles' shins); nullopt for the others. The one list of the landmarks placed (DetectedPoint,
// and the estimate from the keyframes).
std::optional<Part> AlongSegment(Landmark l);
// The detector's head middle (LandmarkObservation::head): head_fraction of the way up the head.
PointOnModel DetectedHead(const BodyModel& model, const DetectorTrajectoryOptions& options);
// The detector's nose tip (LandmarkObservation::nose) on the model (nose_in_head set); the head's
// frame at rest: its crown up (-y), the body's front -z (as the toes point).
PointOnModel DetectedNose(const BodyModel& model, const DetectorTrajectoryOptions& options);

// The detector's 3D length of segment `s` in `joints`, where it gives both ends.
std::optional<double> SeenLength(const Observed& joints, size_t s);

// Per segment, the median of its detector's 3D length over the detected frames (0 where never
// given): a person's lengths are fixed, so a length drawn shorter is the detector's error, not a
// turn in depth.
using SegmentLengths = std::array<double, kNumDepthSegments>;
SegmentLengths MedianLengths(const std::vector<std::optional<Observed>>& detected);

// Segment `s`'s 3D length in `joints` over its median, where both are given.
std::optional<double> LengthRatio(const Observed& joints, const SegmentLengths& median, size_t s);

// How near the detector's 3D body in `joints` is to a rigid one (0..1): the least of its
// segments' 3D lengths over their medians, at most 1. A detector confused about a limb draws it
// short (MediaPipe's arms collapsed onto the head, a leg it lost), so this ranks its bad frames
// where the fit, following it, agrees with it (docs/experiments/initial-trajectory.md#I21).
double Consistency(const Observed& joints, const SegmentLengths& median);

// How sure a frame's posed landmarks are, 0..1 each (DetectorTrajectoryStats::
// landmark_confidence): `frame_confidence` times, per landmark the detector gives, its score,
// 1 / (1 + (its distance from the posed point (DetectedPoint) / agreement_fraction of `body_px`)^2)
// and the least length ratio (at most 1) of the limb segments between the trunk and it; head_top
// the head's middle's; neck, chest and pelvis by TrunkConfidence. 0 where the detector gives no
// usable point. `joints` and `head` as the frame's fit saw them (sides relabelled, shifted to the
// keyframes); `pose` the trajectory's.
std::array<double, kNumLandmarks> LandmarkConfidence(const BodyModel& model,
                                                     const PinholeCamera& camera,
                                                     const BodyPose& pose,
                                                     const Observed& joints,
                                                     const std::optional<ObservedLandmark>& head,
                                                     const SegmentLengths& median,
                                                     double frame_confidence,
                                                     double body_px,
                                                     const DetectorTrajectoryOptions& options);

// Sets neck and pelvis to the lesser of the shoulders' / hips' confidence and chest to the lesser
// of those two (where the detector gives them, they are its guesses from the same four), except
// where `keep` is set (a keyframe's keyed landmarks).
void TrunkConfidence(const std::array<bool, kNumLandmarks>& keep,
                     std::array<double, kNumLandmarks>* sure);

}  // namespace vmocap::detector_internal
