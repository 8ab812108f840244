// Auto-pose (issue 21): a keyframe's 20 landmarks proposed by a learned detector (MediaPipe Pose,
// run in the editor's page), completed where the detector has no such landmark, with left and right
// checked against the neighbouring keyframes. The user then corrects what is wrong. Figures:
// docs/experiments/detector.md.
//
// Units: pixels (the contract's: the centre of the top-left pixel at 0, 0).
#pragma once

#include <array>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/core/motion_files.h"
#include "vmocap/detect/detections.h"

namespace vmocap::editor {

// CheckLeftRight's default margin (docs/experiments/detector.md#D1).
inline constexpr double kSwapBelow = 0.5;

// A proposed pose.
struct AutoPose {
  Landmarks2d joints;                           // all 20 landmarks
  std::array<double, kNumLandmarks> score{};    // the detector's visibility 0..1 (estimated: the
                                                // lowest of the points they come from)
  std::array<bool, kNumLandmarks> estimated{};  // not a detector landmark (head_top, chest,
                                                // hand tips): placed from the detector's others
  bool swapped_arms = false, swapped_legs = false;  // left and right exchanged (CheckLeftRight)
};

// Returns the pose of `detection` (FrameFromMediaPipe's landmarks and extra_joints), or nullopt
// when it found no person or lacks a landmark the estimates need. MediaPipe has no head_top, chest
// or hand tip: the crown lies beyond the ears' midpoint on the line from the neck, the chest on the
// line from the pelvis to the neck, each hand tip beyond the knuckles (index and pinky) on the line
// from the wrist, at fixed proportions (auto_pose.cc).
std::optional<AutoPose> AutoPoseFromDetection(const FrameDetection& detection);

// Returns the landmarks the keyframes nearest `frame` give there: linear between the nearest
// keyframe before and after (a landmark either lacks: the other's), the one keyframe on a side, or
// nothing. A keyframe at `frame` itself is skipped (the one being proposed).
Landmarks2d NeighbourReference(const std::vector<Keyframe>& keyframes, int frame);

// Exchanges the left and right arms (shoulder, elbow, wrist, hand tip), and independently the legs
// (hip, knee, ankle, toe), of `pose` where the exchanged limbs lie clearly closer to `reference`:
// their sum of squared distances over the landmarks `reference` gives below `below` times the
// unexchanged one's. Records what it swapped.
void CheckLeftRight(const Landmarks2d& reference, AutoPose* pose, double below = kSwapBelow);

// Returns the editor's answer to POST /api/auto-pose `body`: {"frame", "image", "world"
// (MediaPipe's 33 landmarks each, as detect/pose_detector.js gives them), "keys" (the page's keys
// document, read by `parse_keys`)} in a `width` x `height` video of `num_frames` frames ->
// {"found": false} or {"found": true, "joints", "scores", "estimated": [names], "swapped": {"arms",
// "legs"}}: AutoPoseFromDetection of FrameFromMediaPipe's mapping, checked against the keys'
// neighbouring keyframes. Throws InputError naming the field for a bad request.
nlohmann::json AutoPoseAnswer(const std::string& body,
                              int width,
                              int height,
                              int num_frames,
                              const std::function<KeysFile(const std::string&)>& parse_keys);

}  // namespace vmocap::editor
