// A pose detector's left and right: keyframes whose keyed arms or legs it sees on the other side
// (clicking a side view, a user easily mixes up the far and the near limb: docs/experiments/
// detector.md#D6), and its frames between keyframes relabelled where it swaps them (#D9).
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

// The limb pairs MatchSides relabels: shoulder, elbow, wrist and hand tip; hip, knee, ankle, toe.
enum class LimbPair { kArms, kLegs };

// Chooses for each of `frames` (consecutive video frames' detections between two keyframes,
// nullptr where there is none) whether the detector's left and right of one limb pair are swapped,
// as the most consistent labelling from `start` (the opening keyframe's landmark pixels; nullptr:
// none) to `end` (the closing one's; nullptr after the last keyframe): a Viterbi over the two
// labellings, each frame's costing its distance from the labellings before it (docs/experiments/
// detector.md#D9), each swapped frame `swap_margin` of the body's height `body_px`, so that where
// either labelling fits (limbs crossing in a side view, hands meeting overhead) the detector's
// stands. Swaps the chosen frames' landmarks; returns how many.
int MatchSides(LimbPair pair,
               const std::array<Eigen::Vector2d, kNumLandmarks>* start,
               const std::array<Eigen::Vector2d, kNumLandmarks>* end,
               double body_px,
               double swap_margin,
               const std::vector<DetectedLandmarks*>& frames);

}  // namespace vmocap
