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
// 1 / (1 + (its distance from the posed landmark / agreement_fraction of `body_px`)^2) and the
// least length ratio (at most 1) of the limb segments between the trunk and it; neck, chest and
// pelvis the least of the shoulders' and hips' they lie between, head_top the head's. 0 where the
// detector gives no usable landmark. `joints` and `head` as the frame's fit saw them (sides
// relabelled, shifted to the keyframes); `pose` the trajectory's.
std::array<double, kNumLandmarks> LandmarkConfidence(const BodyModel& model,
                                                     const PinholeCamera& camera,
                                                     const BodyPose& pose,
                                                     const Observed& joints,
                                                     const std::optional<ObservedLandmark>& head,
                                                     const SegmentLengths& median,
                                                     double frame_confidence,
                                                     double body_px,
                                                     const DetectorTrajectoryOptions& options);

}  // namespace vmocap::detector_internal
