// MediaPipe Pose over a video's frames (vmocap detect): vmocap decodes the frames and serves them,
// with the detector's page (detect/ of the source tree) and the npm package @mediapipe/pose, from a
// loopback HTTP server to headless chromium, which runs the model on the CPU and posts the
// landmarks back. Nothing is fetched from the network. The output depends on the frames and the
// model only.
#pragma once

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vmocap/detect/detections.h"
#include "vmocap/video/video_io.h"

namespace vmocap {

// MediaPipe Pose's three landmark models (its modelComplexity 0, 1, 2): lite is the fastest, heavy
// the most accurate (timings and errors in docs/DETECT.md).
enum class PoseModel { kLite, kFull, kHeavy };

// Returns the model named "lite", "full" or "heavy"; throws InputError (place "--model") otherwise.
PoseModel ParsePoseModel(std::string_view name);
// Returns "lite", "full" or "heavy".
std::string PoseModelName(PoseModel model);

// Where the detector's files are: chromium, and the folder holding detect.html, detect.js,
// pose_detector.js and node_modules/@mediapipe/pose (npm ci there installs the package).
struct DetectorInstall {
  std::filesystem::path chromium;    // the chromium executable
  std::filesystem::path assets_dir;  // the source tree's detect/ folder

  // The defaults: $VMOCAP_CHROMIUM or /usr/bin/chromium; $VMOCAP_DETECT_DIR or the source tree's
  // detect/ folder (compiled in).
  static DetectorInstall Default();
  // Returns the package folder, assets_dir/node_modules/@mediapipe/pose.
  std::filesystem::path PackageDir() const;
  // Throws InputError naming what is missing and how to install it: chromium, the page's files, or
  // the npm package (its pose.js and the three models).
  void Check() const;
  // As Check() without chromium: what a page that runs the detector itself (the editor's) needs.
  void CheckPackage() const;
  // Returns "@mediapipe/pose@VERSION" from the installed package's package.json.
  std::string PackageVersion() const;
};

struct DetectOptions {
  PoseModel model = PoseModel::kFull;
  int first_frame = 0;  // the first video frame to detect
  int last_frame = -1;  // the last one (inclusive); -1: the video's last frame
  // Every `every`-th frame from first_frame is detected, and the last one; the others are left out
  // of the output (vmocap track fills them in from the detected ones on either side). 1: all.
  int every = 1;
  // Frames detected whatever `every` says (vmocap track: the keyframes); those outside
  // first_frame..last_frame are ignored.
  std::vector<int> also;
  // The longer side (pixels) of the frames the detector is given: larger frames are scaled down
  // (area averaging) first; 0 gives every frame at the video's size. MediaPipe crops the person
  // to 256x256 itself, so a phone video's full size costs time and adds nothing
  // (docs/experiments/speed.md#S11). The landmarks are always in the video's pixels.
  int max_side = 640;
  // Seconds chromium may take to start and load the model, and then to detect each frame, before
  // the run fails (generous: a loaded 2-core machine runs heavy at over 1 s per frame).
  double startup_timeout_s = 300;
  double frame_timeout_s = 120;

  // Throws (VMOCAP_CHECK) on first_frame < 0, last_frame < first_frame (other than -1), timeouts <=
  // 0, max_side < 0, every < 1.
  void Check() const;
};

// Returns the frames `options` asks for in a video whose last frame is `last` (sorted, each once):
// first_frame, first_frame + every, ..., the last one, and `also` within them.
std::vector<int> DetectedFrames(const DetectOptions& options, int last);

// Returns the size the detector is given `width` x `height` frames at: scaled down, aspect kept
// (each side rounded, at least 1), so that the longer side is at most `max_side`; unchanged when
// they are no larger or `max_side` is 0.
std::pair<int, int> DetectorInputSize(int width, int height, int max_side);

// Reports progress: `stage` ("starting chromium", "loading the model", "detecting"), `done` of
// `total` steps (frames while detecting, else 0 of 1), about ten times a second. Returns false to
// stop the run (DetectPoses then stops chromium and throws DetectCancelled).
using DetectProgress = std::function<bool(const std::string& stage, int done, int total)>;

// Thrown by DetectPoses when its progress callback asked it to stop (an interrupted command).
class DetectCancelled : public std::runtime_error {
 public:
  DetectCancelled() : std::runtime_error("vmocap detect was interrupted") {}
};

// Timing of a run (not part of the output, which does not depend on it).
struct DetectTiming {
  double startup_s = 0;    // from the start to the model loaded
  double detector_ms = 0;  // mean time of the detector per frame, in the page
  double total_s = 0;      // the whole run
};

// Returns MediaPipe Pose's landmarks in DetectedFrames(options) of `video` (video mode: the
// person is tracked from frame to frame and the landmarks smoothed by MediaPipe's filter, timed by
// the frame indices). Throws InputError when the frame range is outside the video, or the install
// is incomplete (install.Check()); DetectCancelled when `progress` returns false;
// std::runtime_error when chromium or the page fails or times out (the message carries chromium's
// last output lines).
DetectionsFile DetectPoses(VideoReader& video,
                           const DetectorInstall& install,
                           const DetectOptions& options,
                           const DetectProgress& progress = nullptr,
                           DetectTiming* timing = nullptr);

}  // namespace vmocap
