// The body model drawn over video frames, like the paper's figures: each part's outline (its
// tapered solid's silhouette edges), the skeleton lines between landmarks, and at keyframes the
// user's landmarks and a "KEY" mark.
#pragma once

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/video/video_io.h"

namespace vmocap {

// Draws `model` posed as `pose`, seen by `camera`, onto `image` (BGR, the camera's size). Parts in
// `exclude` are drawn grey. When `keyframe` is given, its landmarks are marked (crosses) and the
// frame is labelled as a keyframe. When `tracked` (result.json's frame) is given, the bones toward
// the landmarks it is unsure of (UnsureLandmark) are drawn amber.
void DrawModelOverlay(const BodyModel& model,
                      const BodyPose& pose,
                      const PinholeCamera& camera,
                      const std::vector<Part>& exclude,
                      const Keyframe* keyframe,
                      cv::Mat* image,
                      const MotionFrame* tracked = nullptr);

// Writes `out` (mp4, atomically): the frames `trajectory` covers, read from `video` one at a time,
// with the model drawn over them and the keyframes of `keys` marked; where `result` (result.json)
// has the frame, its unsure landmarks marked too. `progress(done, total)` after each frame.
void WriteOverlayVideo(const VideoSource& video,
                       const std::filesystem::path& out,
                       const BodyModel& model,
                       const PinholeCamera& camera,
                       const Trajectory& trajectory,
                       const KeysFile& keys,
                       const MotionFile* result = nullptr,
                       const std::function<void(int done, int total)>& progress = {});

}  // namespace vmocap
