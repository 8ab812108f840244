// Running the pose detector from a command (progress on stderr, SIGINT/SIGTERM stopping chromium
// cleanly), and its detections as the track job's input.
#pragma once

#include <cstdint>
#include <filesystem>
#include <future>
#include <mutex>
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

// The detector run on a thread of its own (chromium takes a core of its own) while the caller
// works: vmocap track fits the keyframes meanwhile. Get() is TrackOptions::detections_later.
class BackgroundDetection {
 public:
  // Starts RunDetector over `options`' frames of `source`, progress lines prefixed by `prefix`.
  BackgroundDetection(const VideoSource& source, const DetectOptions& options, std::string prefix);
  // Waits for the run and returns its detections as the detector trajectory's input (once);
  // rethrows the run's error.
  std::vector<LandmarkObservation> Get();
  // The run's timing; valid after Get().
  const DetectTiming& timing() const { return timing_; }

 private:
  VideoSource source_;
  DetectTiming timing_;
  std::future<DetectionsFile> running_;
};

// What a detector run's landmarks depend on: the input (its path, its images' rate when a
// sequence, and each file's device, inode, size, modification and change times), the frames
// detected (MediaPipe's video mode tracks the person through exactly these), the model and the
// size the frames are given at.
struct DetectionKey {
  struct File {
    std::uint64_t device = 0, inode = 0, bytes = 0;
    std::int64_t modified_ns = 0, changed_ns = 0;
    bool operator==(const File&) const = default;
  };
  std::filesystem::path video;
  double fps = 0;
  std::vector<File> files;
  std::vector<int> frames;
  PoseModel model = PoseModel::kFull;
  int max_side = 0;
  bool operator==(const DetectionKey&) const = default;
};
// The key of detecting `options`' frames of `source`, whose last frame is `video_last_frame` (read
// only when options.last_frame is -1).
DetectionKey KeyOfDetection(const VideoSource& source,
                            const DetectOptions& options,
                            int video_last_frame);

// The last detector run's landmarks, kept between vmocap edit's Track runs: a re-track after a
// depth flip or a moved landmark detects the same frames and need not start chromium again (the
// result is the same as with a new run). Thread-safe.
class DetectionMemo {
 public:
  // The kept landmarks when they are of `key`.
  std::optional<std::vector<LandmarkObservation>> Find(const DetectionKey& key) const;
  // Keeps `observations` as `key`'s, in place of what was kept.
  void Keep(DetectionKey key, std::vector<LandmarkObservation> observations);

 private:
  mutable std::mutex mutex_;
  std::optional<DetectionKey> key_;
  std::vector<LandmarkObservation> observations_;
};

// The default initial trajectory (`--init auto`): the detector where it is installed
// (DetectorInstall::Default), else template-ik, saying so and why on stderr as "PREFIX: ...".
InitialTrajectoryKind AutoInitialTrajectory(const std::string& prefix);

// Returns `detections` (read from `source`, named in errors) as the detector trajectory's input.
// Throws InputError when their image size is not `video`'s or a frame is beyond its end.
std::vector<LandmarkObservation> ObservationsOf(const DetectionsFile& detections,
                                                const std::string& source,
                                                const VideoReader& video);

}  // namespace vmocap::cli
