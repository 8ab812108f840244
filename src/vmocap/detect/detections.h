// detections.json: a learned 2D pose detector's per-frame landmarks (MediaPipe Pose via vmocap
// detect), the mapping of MediaPipe's 33 landmarks onto the contract's names, and the file's writer
// and reader. The format is specified in docs/formats/detections.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vmocap/core/landmarks.h"

namespace vmocap {

// A landmark the detector found in the image.
struct DetectedPoint {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // the contract's pixels (centre of the top-left
                                                    // pixel at 0, 0)
  double score = 0;  // 0..1, the detector's visibility: how likely the point is in the image and
                     // not hidden
};

// One frame's detection. Without a person found every map is empty.
struct FrameDetection {
  int frame = 0;  // 0-based video frame index
  // The contract's landmarks the detector gives (MediaPipe: 16 of 20, no head_top, chest,
  // hand_tip).
  std::array<std::optional<DetectedPoint>, kNumLandmarks> joints;
  // The same landmarks in the detector's own 3D frame, metres (MediaPipe: origin midway between the
  // hips, axes parallel to the camera's: x right, y down, z away from the camera).
  std::array<std::optional<Eigen::Vector3d>, kNumLandmarks> joints3d_world;
  // The detector's other landmarks, by its own names (MediaPipe: nose, eyes, ears, mouth, fingers,
  // heels), pixels as `joints`.
  std::map<std::string, DetectedPoint> extra_joints;

  bool found() const;  // a person was detected in this frame
};

// detections.json.
struct DetectionsFile {
  int version = 1;
  std::string video;  // the video's file name (without its folder)
  int width = 0, height = 0;
  double fps = 30;
  std::string detector;  // "mediapipe-pose"
  std::string package;   // the detector's package and version, "@mediapipe/pose@0.5.1675469404"
  std::string model;     // "lite", "full" or "heavy"
  // The size of the frames the detector was given (the video's, or scaled down: max_side); 0 when
  // not recorded (files written before it was).
  int input_width = 0, input_height = 0;
  std::vector<FrameDetection> frames;  // increasing frame order, one entry per frame processed
};

// Returns detections.json text (keys in alphabetical order, numbers at full precision).
std::string DetectionsToJson(const DetectionsFile& detections);
// Returns the detections in JSON `text` read from `source` (named in errors). Throws InputError for
// a field of the wrong type, an unknown landmark, a score outside 0..1, frames not increasing.
DetectionsFile DetectionsFromJson(const std::string& text, const std::filesystem::path& source);
// Returns the detections in `path`; throws InputError as DetectionsFromJson, or when unreadable.
DetectionsFile ReadDetectionsFile(const std::filesystem::path& path);

// MediaPipe Pose (BlazePose) landmarks, in its order (0 nose .. 32 right_foot_index).
inline constexpr int kNumMediaPipeLandmarks = 33;
// Returns MediaPipe's landmark names in its order ("nose", "left_eye_inner", ...,
// "right_foot_index").
const std::array<std::string_view, kNumMediaPipeLandmarks>& MediaPipeLandmarkNames();

// One MediaPipe landmark as its solution returns it.
struct MediaPipeLandmark {
  double x = 0, y = 0, z = 0;  // image: x, y normalised (0..1 from the image's left and top edges),
                               // z relative depth; world: metres
  double visibility = 0;       // 0..1
};
using MediaPipePose = std::array<MediaPipeLandmark, kNumMediaPipeLandmarks>;

// Returns the pose in `value`, as the detector's page posts it (33 x [x, y, z, visibility]); throws
// std::runtime_error otherwise.
MediaPipePose MediaPipePoseFromJson(const nlohmann::json& value);

// Returns frame `frame`'s detection from MediaPipe's image and world landmarks in a `width` x
// `height` image: the subject's left_*/right_* shoulders, elbows, wrists, hips, knees, ankles and
// foot_index (toe) under the contract's l_/r_ names; neck = mid-shoulders and pelvis = mid-hips
// (score the lower of the two); every other MediaPipe landmark in extra_joints. Pixels: x·width −
// 0.5, y·height − 0.5 (MediaPipe's 0 is the image's edge, the contract's the first pixel's centre).
FrameDetection FrameFromMediaPipe(
    int frame, const MediaPipePose& image, const MediaPipePose& world, int width, int height);

}  // namespace vmocap
