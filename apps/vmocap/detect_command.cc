// vmocap detect VIDEO --out detections.json [--model lite|full|heavy] [--frames A:B]: MediaPipe
// Pose on every frame in headless chromium, written as detections.json (docs/DETECT.md).
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>

#include "command.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/output_files.h"
#include "vmocap/core/progress.h"
#include "vmocap/detect/pose_detector.h"
#include "vmocap/synth/synthesize.h"
#include "vmocap/video/video_io.h"

namespace vmocap::cli {
namespace {

namespace fs = std::filesystem;

// The run's progress on stderr: ProgressReporter's refreshed line on a terminal, else (a log, CI) a
// line per stage and one every few seconds while detecting.
class DetectStatus {
 public:
  DetectStatus() : terminal_(::isatty(STDERR_FILENO) && std::getenv("CI") == nullptr) {}

  void Update(const std::string& stage, int done, int total) {
    const auto now = std::chrono::steady_clock::now();
    if (stage != stage_) {
      reporter_.reset();
      stage_ = stage;
      stage_start_ = now;
      last_line_ = now;
      if (stage == "detecting" && terminal_) {
        reporter_ = std::make_unique<ProgressReporter>("vmocap detect: detecting", total);
      } else {
        std::fprintf(stderr, "vmocap detect: %s\n", stage.c_str());
      }
    }
    if (stage != "detecting") return;
    if (reporter_) {
      reporter_->Update(done);
    } else if (done == total || now - last_line_ >= std::chrono::seconds(5)) {
      if (done == last_done_ || done == 0) return;
      last_line_ = now;
      last_done_ = done;
      const double elapsed_s = std::chrono::duration<double>(now - stage_start_).count();
      const double fps = elapsed_s > 0 ? done / elapsed_s : 0.0;
      std::fprintf(stderr,
                   "vmocap detect: detecting: %d/%d frames, %.1f fps, ETA %.0f s\n",
                   done,
                   total,
                   fps,
                   fps > 0 ? (total - done) / fps : 0.0);
    }
  }
  void Finish() { reporter_.reset(); }

 private:
  bool terminal_;
  std::unique_ptr<ProgressReporter> reporter_;
  std::string stage_;
  std::chrono::steady_clock::time_point stage_start_, last_line_;
  int last_done_ = -1;
};

// The signal that interrupted the run (SIGINT, SIGTERM), 0 while none has.
volatile std::sig_atomic_t g_interrupt = 0;
extern "C" void OnInterrupt(int signal) { g_interrupt = signal; }

// Turns SIGINT and SIGTERM into a request to stop (so that chromium is stopped and its temporary
// profile removed) while it lives; restores the previous handlers.
class InterruptGuard {
 public:
  InterruptGuard() {
    previous_int_ = std::signal(SIGINT, OnInterrupt);
    previous_term_ = std::signal(SIGTERM, OnInterrupt);
  }
  ~InterruptGuard() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

void SetupDetect(CLI::App& app) {
  struct Args {
    std::string video, out, model = "full", frames;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "detect", "Run MediaPipe Pose on every frame (headless chromium): detections.json");
  cmd->add_option("video", args->video, "the video")->required();
  cmd->add_option("--out", args->out, "detections.json to write")->required();
  cmd->add_option("--model",
                  args->model,
                  "MediaPipe Pose's landmark model: lite (fastest), full or heavy (most accurate)")
      ->capture_default_str();
  cmd->add_option(
      "--frames", args->frames, "video frames A:B to detect (0-based, inclusive; default all)");
  cmd->callback([args] {
    DetectOptions options;
    options.model = ParsePoseModel(args->model);
    if (!args->frames.empty()) {
      std::tie(options.first_frame, options.last_frame) = ParseFrameRange(args->frames);
    }
    VideoReader video(args->video);
    if (options.last_frame >= video.num_frames()) {
      throw InputError("command line",
                       "--frames",
                       "got '" + args->frames + "', but " + args->video + " has " +
                           std::to_string(video.num_frames()) + " frames (0.." +
                           std::to_string(video.num_frames() - 1) + ")");
    }
    OutputFiles outputs({args->video});
    const fs::path out = outputs.Add(args->out, "--out");
    const DetectorInstall install = DetectorInstall::Default();
    install.Check();

    DetectStatus status;
    DetectTiming timing;
    std::optional<DetectionsFile> result;
    {
      InterruptGuard guard;
      try {
        result = DetectPoses(
            video,
            install,
            options,
            [&status](const std::string& stage, int done, int total) {
              status.Update(stage, done, total);
              return g_interrupt == 0;
            },
            &timing);
      } catch (const DetectCancelled&) {
        // Everything is cleaned up: die of the signal, as without the guard.
        status.Finish();
        std::signal(g_interrupt, SIG_DFL);
        std::raise(g_interrupt);
        throw;
      }
    }
    status.Finish();
    const DetectionsFile& detections = *result;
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
