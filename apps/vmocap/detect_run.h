// Running the pose detector from a command (progress on stderr, SIGINT/SIGTERM stopping chromium
// cleanly), and its detections as the track job's input.
#pragma once

#include <string>
#include <vector>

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

// The default initial trajectory (`--init auto`): the detector where it is installed
// (DetectorInstall::Default), else template-ik, saying so and why on stderr as "PREFIX: ...".
InitialTrajectoryKind AutoInitialTrajectory(const std::string& prefix);

// Returns `detections` (read from `source`, named in errors) as the detector trajectory's input.
// Throws InputError when their image size is not `video`'s or a frame is beyond its end.
std::vector<LandmarkObservation> ObservationsOf(const DetectionsFile& detections,
                                                const std::string& source,
                                                const VideoReader& video);

}  // namespace vmocap::cli
