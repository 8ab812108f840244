// Keyframes whose keyed arms or legs a pose detector sees on the other side: clicking a side view,
// a user easily mixes up the far and the near limb (docs/experiments/detector.md#D6).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "vmocap/core/landmarks.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/trajectory/detector_trajectory.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap {

// One video frame's detector landmarks (nullopt: not detected).
using DetectedLandmarks = std::array<std::optional<ObservedLandmark>, kNumLandmarks>;

// Returns the doubts (in keyframe order, arms before legs) of `keyframes` against `detected`, the
// detector's landmarks of frames first, first + 1, ... (nullopt: not detected; a landmark scored 0
// or below `min_score` is not used), in a body `body_px` tall. Per keyframe and limb pair, over its
// keyed elbows and wrists (knees, ankles and toes; the shoulders and hips stay with the trunk): the
// mean distance of the keyframe fit's landmarks there (within the fit's RMS of the clicks) from the
// detector's in the keyframe's frame as labelled, and from the other side's. A doubt where at least
// 2 landmarks were compared, the labelled distance is over 5% of `body_px` and the swapped one at
// most half of it, unless the nearest detected frame on either side (within 4 frames) labels the
// limbs the other way from the keyframe's frame: a detector flipping its sides in one frame alone
// is its own error. Frames detected further apart (vmocap track --detect-every 5 or more) are not
// compared.
std::vector<KeyframeSideDoubt> KeyframeSideDoubts(
    const std::vector<FittedKeyframe>& keyframes,
    const std::vector<std::optional<DetectedLandmarks>>& detected,
    int first,
    double body_px,
    double min_score);

}  // namespace vmocap
