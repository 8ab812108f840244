// The linear initial trajectory: the fitted keyframe poses interpolated frame by frame.
//
// METHOD.md "drift correction with keyframes": between consecutive keyframes each part's rotation
// from the start pose to the end pose turns about one axis with its angle divided evenly over the
// frames, and the root moves along a straight line (body InterpolatePoses).
#pragma once

#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap {

// Returns poses for frames keyframes.front().frame .. last_frame: interpolated between consecutive
// keyframes, the last keyframe's pose held after it (one keyframe: that pose throughout).
// `keyframes` sorted by frame, frames unique, last_frame >= the last keyframe's frame (checked).
Trajectory InterpolateKeyframes(const std::vector<FittedKeyframe>& keyframes, int last_frame);

// Returns the index of the keyframe interval holding `frame`: i with keyframes[i].frame <= frame <
// keyframes[i + 1].frame, or the last index for frames at or after the last keyframe.
int KeyframeIntervalOf(const std::vector<FittedKeyframe>& keyframes, int frame);

}  // namespace vmocap
