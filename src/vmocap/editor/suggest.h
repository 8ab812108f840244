// Where another keyframe would help: the frames of a tracked result that the method trusts least.
#pragma once

#include <vector>

#include "vmocap/core/motion_files.h"

namespace vmocap::editor {

// Returns up to `count` frames of `result`, worst first: lowest confidence (or, for frames without
// one, highest residual ranked after every frame with a confidence), each at least `min_spacing`
// frames from the others and from `keyframes`. Frames with neither confidence nor residual are
// never suggested.
std::vector<int> SuggestKeyframes(const MotionFile& result,
                                  const std::vector<int>& keyframes,
                                  int count,
                                  int min_spacing);

}  // namespace vmocap::editor
