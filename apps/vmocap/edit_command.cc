// vmocap edit VIDEO [--fps F] [--keys keys.json] [--port N] [--host H]: the keyframe editor in the
// browser.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <thread>

#include "command.h"
#include "detect_run.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/editor/editor_server.h"
#include "vmocap/export/bvh_export.h"
#include "vmocap/gltf/gltf_export.h"
#include "vmocap/pipeline/track_pipeline.h"

namespace vmocap::cli {
namespace {
namespace fs = std::filesystem;

// Tracks as `vmocap track` does by default (its --init auto: `init`, the detector where it is
// installed, run while the keyframes are fitted and not refined; else template-ik + refine), in
// planar or 3D motion as the page asks, and exports the BVH and glTF from the same result.
// The detector's landmarks of an earlier run over the same frames come from `cache`
// (DetectionCache): a re-track after a depth flip or a moved landmark does not run it again.
editor::TrackOutput TrackWithPipeline(const VideoSource& video,
                                      const KeysFile& keys,
                                      const editor::TrackSettings& settings,
                                      InitialTrajectoryKind init,
                                      const DetectionCache& cache,
                                      const TrackProgress& progress) {
  TrackOptions options;
  options.mode = settings.mode;
  options.init = init;
  std::optional<BackgroundDetection> detecting;
  if (init == InitialTrajectoryKind::kDetector && !keys.keyframes.empty()) {
    options.refine = false;
    const DetectOptions detect = TrackDetectOptions(keys);
    // The video's length only after a single keyframe (counting its frames decodes them all).
    const int last =
        detect.last_frame >= 0 ? detect.last_frame : VideoReader(video).num_frames() - 1;
    detecting.emplace(video, detect, "vmocap edit", &cache, KeyOfDetection(video, detect, last));
    options.detections_later = [&detecting] { return detecting->Get(); };
  }
  const TrackResult result = RunTrack(video, keys, "keys (editor)", options, progress);
  editor::TrackOutput output;
  output.result = result.motion;
  output.bvh = ExportBvh(result.model, result.world.poses, result.motion.fps, BvhPoseFrame::kScene);
  output.glb =
      ExportGlb(result.model, result.world.poses, result.motion.fps, result.world.first_frame);
  output.summary = result.summary + "; " + FitQualityLine(result.fit_quality);
  return output;
}

// The keys file when --keys is not given: NAME.keys.json in the current folder (never beside the
// video, in a folder the user may not own), NAME the video's stem or the images' folder's name.
fs::path DefaultKeysPath(const fs::path& video) {
  const fs::path normal = video.lexically_normal();
  fs::path name = normal.has_filename() ? normal.stem() : normal.parent_path().filename();
  if (normal.has_filename() && !fs::is_directory(normal) &&
      name.string().find('%') != std::string::npos) {
    name = normal.parent_path().filename();  // a pattern: its folder's name
  }
  if (name.empty() || name == "." || name == "..") name = "images";
  return name.string() + ".keys.json";
}

void SetupEdit(CLI::App& app) {
  struct Args {
    std::string video, keys, host = "127.0.0.1";
    int port = 0;
    double fps = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("edit", "Keyframe editor in the browser (a local web server)");
  AddVideoInput(cmd, &args->video, &args->fps);
  cmd->add_option("--keys",
                  args->keys,
                  "keys.json to edit and save (default: NAME.keys.json in the current folder, "
                  "NAME the video's)");
  cmd->add_option("--port", args->port, "port to listen on (default: any free port)")
      ->check(CLI::Range(0, 65535));
  cmd->add_option(
      "--host",
      args->host,
      "address to bind (default 127.0.0.1; anything else exposes the editor to the network)");
  cmd->callback([args] {
    const fs::path keys = args->keys.empty() ? DefaultKeysPath(args->video) : fs::path(args->keys);
    std::error_code ec;
    const fs::path beside = fs::path(args->video).replace_extension(".keys.json");
    if (args->keys.empty() && fs::exists(beside, ec) && !fs::equivalent(beside, keys, ec)) {
      std::printf("vmocap edit: note: %s exists beside the video; --keys %s edits it\n",
                  beside.c_str(),
                  beside.c_str());
    }
    // Stop on Ctrl-C or SIGTERM: a thread waits for the signal and stops the server cleanly.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    editor::EditorOptions options;
    options.video = args->video;
    options.fps = args->fps;
    options.keys = keys;
    options.host = args->host;
    options.port = args->port;
    const double fps = args->fps;
    const InitialTrajectoryKind init = AutoInitialTrajectory("vmocap edit");
    auto cache = std::make_shared<DetectionCache>(DetectionCache::Default());
    editor::EditorServer server(
        options,
        [fps, init, cache](const fs::path& video,
                           const KeysFile& keys,
                           const editor::TrackSettings& settings,
                           const TrackProgress& progress) {
          return TrackWithPipeline(VideoSource(video, fps), keys, settings, init, *cache, progress);
        });
    std::printf("vmocap edit: serving %s\n", server.url().c_str());
    std::printf("vmocap edit: saving keyframes to %s (%s; --keys chooses) - Ctrl-C to stop\n",
                fs::absolute(keys).lexically_normal().c_str(),
                fs::exists(keys, ec) ? "it exists: its keyframes are loaded" : "a new file");
    std::fflush(stdout);
    std::thread waiter([&server, stop_signals] {
      int signal = 0;
      sigwait(&stop_signals, &signal);
      server.Stop();
    });
    server.Run();
    // Run() also returns when listening fails; wake the waiter so it can be joined.
    ::kill(::getpid(), SIGTERM);
    waiter.join();
  });
}

}  // namespace
VMOCAP_REGISTER_COMMAND(edit, SetupEdit);
}  // namespace vmocap::cli
