// vmocap detect VIDEO --out detections.json [--model lite|full|heavy] [--max-side PX] [--frames
// A:B] [--every N]: MediaPipe Pose on every (N-th) frame in headless chromium, written as
// detections.json (docs/DETECT.md).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "command.h"
#include "detect_run.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/output_files.h"
#include "vmocap/detect/pose_detector.h"
#include "vmocap/synth/synthesize.h"
#include "vmocap/video/video_io.h"

namespace vmocap::cli {
namespace {

namespace fs = std::filesystem;

void SetupDetect(CLI::App& app) {
  struct Args {
    std::string video, out, model = "full", frames;
    double fps = 0;
    int max_side = DetectOptions().max_side;
    int every = 1;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "detect", "Run MediaPipe Pose on every frame (headless chromium): detections.json");
  AddVideoInput(cmd, &args->video, &args->fps);
  cmd->add_option("--out", args->out, "detections.json to write")->required();
  cmd->add_option("--model",
                  args->model,
                  "MediaPipe Pose's landmark model: lite (fastest), full or heavy (most accurate)")
      ->capture_default_str();
  cmd->add_option(
         "--max-side",
         args->max_side,
         "scale frames down to this longer side (pixels) before the detector sees them; 0: "
         "the video's size (the landmarks are in the video's pixels either way)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd->add_option(
      "--frames", args->frames, "video frames A:B to detect (0-based, inclusive; default all)");
  cmd->add_option("--every",
                  args->every,
                  "detect every N-th frame of them (and the last); the others are left out of "
                  "detections.json")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->callback([args] {
    DetectOptions options;
    options.model = ParsePoseModel(args->model);
    options.max_side = args->max_side;
    options.every = args->every;
    if (!args->frames.empty()) {
      std::tie(options.first_frame, options.last_frame) = ParseFrameRange(args->frames);
    }
    const VideoSource source(args->video, args->fps);
    VideoReader video(source);
    if (options.last_frame >= video.num_frames()) {
      throw InputError("command line",
                       "--frames",
                       "got '" + args->frames + "', but " + args->video + " has " +
                           std::to_string(video.num_frames()) + " frames (0.." +
                           std::to_string(video.num_frames() - 1) + ")");
    }
    OutputFiles outputs(InputsOf(source, {}));
    const fs::path out = outputs.Add(args->out, "--out");
    DetectTiming timing;
    const DetectionsFile detections = RunDetector(video, options, "vmocap detect", &timing);
    WriteFileAtomically(out, DetectionsToJson(detections));
    outputs.Commit();
    int found = 0;
    for (const FrameDetection& frame : detections.frames) found += frame.found() ? 1 : 0;
    std::fprintf(stderr,
                 "vmocap detect: %s model: %.0f ms per frame in the detector; %.1f s to start, "
                 "%.1f s in all\n",
                 detections.model.c_str(),
                 timing.detector_ms,
                 timing.startup_s,
                 timing.total_s);
    std::printf("wrote %s (%zu frames, a person in %d; %s, model %s)\n",
                args->out.c_str(),
                detections.frames.size(),
                found,
                detections.package.c_str(),
                detections.model.c_str());
  });
}

}  // namespace
VMOCAP_REGISTER_COMMAND(detect, SetupDetect);
}  // namespace vmocap::cli
