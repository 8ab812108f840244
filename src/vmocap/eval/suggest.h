// Where another keyframe would help: the middles of the stretches of a tracked result that the
// method trusts least.
#pragma once

#include <string>
#include <vector>

#include "vmocap/core/motion_files.h"

namespace vmocap {

// Returns up to `count` frames of `result` to key next, most useful first: each maximises the sum
// over frames of their badness (1 - confidence, or for frames without one the residual relative to
// the largest) times how many frames nearer a keyframe it would bring them, given `keyframes` and
// the frames already suggested; each is at least `min_spacing` frames from the others and from
// `keyframes`. Frames with neither confidence nor residual are never suggested.
std::vector<int> SuggestKeyframes(const MotionFile& result,
                                  const std::vector<int>& keyframes,
                                  int count,
                                  int min_spacing);

// Returns why SuggestKeyframes(result, keyframes, count, min_spacing) suggests nothing, e.g. "every
// frame is within 9 frames of a keyframe (a suggestion is at least 10 from one)"; for the user.
std::string WhyNoSuggestion(const MotionFile& result,
                            const std::vector<int>& keyframes,
                            int min_spacing);

}  // namespace vmocap
