// `vmocap bench auto-pose`: the editor's Auto-pose pre-fill (editor/auto_pose.h) measured against a
// rendered clip's truth, from a detections.json of the clip (docs/experiments/detector.md).
#pragma once

#include <filesystem>
#include <vector>

namespace vmocap::cli {

// Prints, per clip (DIR/keys.json, DIR/truth.json) and over all: the pre-fill's error per landmark
// at the keyed frames and at every frame, and how many of the 20 landmarks are off by more than
// `move_fraction` of the body's height (what a user would have to move). Left and right are
// checked (CheckLeftRight with `swap_below`) against keys.json's keyframes and, with `key_every` >
// 0, keyframes made from the truth every `key_every` frames (a user's keyframes; the measured
// frame's own always left out). Throws InputError.
struct AutoPoseBenchOptions {
  double move_fraction = 0.02;
  double swap_below = 0.5;
  int key_every = 0;
};
void RunAutoPoseBench(const std::vector<std::filesystem::path>& clips,
                      const std::vector<std::filesystem::path>& detections,
                      const AutoPoseBenchOptions& options);

}  // namespace vmocap::cli
