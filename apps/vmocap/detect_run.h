// Running the pose detector from a command (progress on stderr, SIGINT/SIGTERM stopping chromium
// cleanly), and its detections as the track job's input.
#pragma once

#include <cstdint>
#include <filesystem>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/core/motion_files.h"
#include "vmocap/detect/detections.h"
#include "vmocap/detect/pose_detector.h"
#include "vmocap/pipeline/track_pipeline.h"
#include "vmocap/trajectory/detector_trajectory.h"
#include "vmocap/video/video_io.h"

namespace vmocap::cli {

// Runs DetectPoses on `video` with the default install (DetectorInstall::Default, checked first),
// reporting each stage and the frames on stderr as "PREFIX: ..." lines. An interrupting signal
// stops chromium and then ends the process with that signal.
DetectionsFile RunDetector(VideoReader& video,
                           const DetectOptions& options,
                           const std::string& prefix,
                           DetectTiming* timing = nullptr);

// The detector's run for tracking `keys`: the first to the last keyframe (to the video's end after
// a single keyframe), every `every`-th frame and every keyframe, with `model`.
DetectOptions TrackDetectOptions(const KeysFile& keys,
                                 int every = 1,
                                 PoseModel model = PoseModel::kFull);

// What a detector run's landmarks depend on: the input (its path, its images' rate when a
// sequence, and each file's device, inode, size, modification and change times), what makes them
// (the same of this vmocap binary, chromium and the detector's page), the frames detected
// (MediaPipe's video mode tracks the person through exactly these), the model, the size the frames
// are given at and the detector's package version.
struct DetectionKey {
  struct File {
    std::uint64_t device = 0, inode = 0, bytes = 0;
    std::int64_t modified_ns = 0, changed_ns = 0;
    bool operator==(const File&) const = default;
  };
  std::filesystem::path video;
  double fps = 0;
  std::vector<File> files;
  std::vector<File> detector_files;
  std::vector<int> frames;
  PoseModel model = PoseModel::kFull;
  int max_side = 0;
  std::string package;  // "" where the detector is not installed
  bool operator==(const DetectionKey&) const = default;
};
// The key of detecting `options`' frames of `source`, whose last frame is `video_last_frame` (read
// only when options.last_frame is -1).
DetectionKey KeyOfDetection(const VideoSource& source,
                            const DetectOptions& options,
                            int video_last_frame);

// The detector runs vmocap track and vmocap edit keep on disk: tracking a clip again with other
// keys (the first and last keyframe where they were), in this session or another, reuses the
// landmarks of the same frames instead of running chromium, with the result of a new run. One file
// per run in `dir` (the key and the detections as `vmocap detect` writes them), the `max_runs` most
// recently used kept (within 256 MB). A cache that cannot be read or written costs the run only.
class DetectionCache {
 public:
  explicit DetectionCache(std::filesystem::path dir, int max_runs = 32);
  // In $VMOCAP_CACHE_DIR, else $XDG_CACHE_HOME/vmocap/detections, else
  // ~/.cache/vmocap/detections (no cache where there is no home).
  static DetectionCache Default();
  const std::filesystem::path& dir() const { return dir_; }
  // The run of `key`, if kept (and marks it recently used).
  std::optional<DetectionsFile> Find(const DetectionKey& key) const;
  // Keeps `detections` as `key`'s run (written to a temporary file and renamed), then removes the
  // least recently used beyond max_runs. Throws std::filesystem::filesystem_error or InputError.
  void Keep(const DetectionKey& key, const DetectionsFile& detections) const;

 private:
  std::filesystem::path File(const DetectionKey& key) const;
  std::filesystem::path dir_;
  int max_runs_;
};

// The detector run on a thread of its own (chromium takes a core of its own) while the caller
// works: vmocap track fits the keyframes meanwhile. Get() is TrackOptions::detections_later. With a
// cache, a run it keeps is taken from it (no thread, no chromium) and a new one is kept in it.
class BackgroundDetection {
 public:
  // Starts RunDetector over `options`' frames of `source`, progress lines prefixed by `prefix`;
  // `cache` (outliving this) and `key` (KeyOfDetection) as said. Not copied or moved: the run's
  // thread refers to it.
  BackgroundDetection(const VideoSource& source,
                      const DetectOptions& options,
                      std::string prefix,
                      const DetectionCache* cache = nullptr,
                      DetectionKey key = {});
  BackgroundDetection(const BackgroundDetection&) = delete;
  BackgroundDetection& operator=(const BackgroundDetection&) = delete;
  // Waits for the run and returns its detections as the detector trajectory's input (once);
  // rethrows the run's error.
  std::vector<LandmarkObservation> Get();
  // Whether the detections came from the cache.
  bool reused() const { return kept_.has_value(); }
  // The run's timing; valid after Get() (zero when reused).
  const DetectTiming& timing() const { return timing_; }

 private:
  VideoSource source_;
  std::string prefix_;
  const DetectionCache* cache_;
  DetectionKey key_;
  std::optional<DetectionsFile> kept_;
  DetectTiming timing_;
  std::future<DetectionsFile> running_;
};

// The default initial trajectory (`--init auto`): the detector where it is installed
// (DetectorInstall::Default), else template-ik, saying so and why on stderr as "PREFIX: ...".
InitialTrajectoryKind AutoInitialTrajectory(const std::string& prefix);

// Returns `detections` as the detector trajectory's input.
std::vector<LandmarkObservation> Observations(const DetectionsFile& detections);
// The same of detections a user gives (read from `source`, named in errors). Throws InputError when
// their image size is not `video`'s or a frame is beyond its end.
std::vector<LandmarkObservation> ObservationsOf(const DetectionsFile& detections,
                                                const std::string& source,
                                                const VideoReader& video);

}  // namespace vmocap::cli
