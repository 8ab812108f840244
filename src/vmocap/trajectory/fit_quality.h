// How well the body model fits the keyframes, for the user: the RMS reprojection error relative to
// the body's height in the image, a verdict, and the worst keyframe and landmark.
#pragma once

#include <string>
#include <vector>

#include "vmocap/core/landmarks.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap {

// The verdict on a keyframe fit's RMS as a fraction of the body's height.
enum class FitVerdict {
  kGood,   // below FitThresholds::check: the clicks and the model agree
  kCheck,  // check..poor: look at the worst keyframe
  kPoor,   // above FitThresholds::poor: a landmark misplaced, or left and right swapped
};

// The verdict's thresholds, fractions of the body's height. The planar model cannot reproduce a
// pose that leaves the image plane, so exact clicks leave more error than in 3D; measured on the
// renders (exact keys) and the real clips (hand-placed keys), docs/experiments/keyframes.md#K12.
struct FitThresholds {
  double check = 0, poor = 0;
};
FitThresholds FitThresholdsFor(MotionMode mode);

// Returns "good", "check" or "poor".
const char* FitVerdictName(FitVerdict verdict);

struct FitQuality {
  double rms_px = 0;          // KeyframeFit::rms_px
  double body_height_px = 0;  // median over keyframes of the fitted landmarks' vertical extent
  double rms_fraction = 0;    // rms_px / body_height_px
  FitVerdict verdict = FitVerdict::kGood;
  FitThresholds thresholds;   // the verdict's
  int worst_frame = 0;        // the keyframe with the largest RMS (video frame)
  double worst_rms_px = 0;    // its RMS
  Landmark worst_landmark{};  // its measured landmark farthest from the model
  double worst_landmark_px = 0;
};

// Returns the quality of `fit`, fitted to `keys` (the same keyframes, in order; VMOCAP_CHECK) in
// `mode`.
FitQuality AssessFit(const KeyframeFit& fit, const KeysFile& keys, MotionMode mode);

// Returns the line for the user, e.g. "keyframe fit 3.1 px RMS, 0.9% of the body's height: good
// (...); worst keyframe: frame 40, 4.2 px RMS, r_wrist 7.9 px off".
std::string FitQualityLine(const FitQuality& quality);

// The 3D fit's depth sides that are guesses (KeyframeDepth::unsure), for the user: "depth sides
// ... frame 0: r_forearm, l_foot; frame 89: r_hand" (parts in the model's order), or "" where
// there is none.
std::string DepthGuessesLine(const std::vector<KeyframeDepth>& keyframe_depth);

// The `vmocap track` line naming the keyframes whose arms or legs the detector sees the other way
// round (result.json's keyframe_side_doubts); empty when none is.
std::string SideDoubtsLine(const std::vector<KeyframeSideDoubt>& doubts);

}  // namespace vmocap
