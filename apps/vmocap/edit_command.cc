// vmocap edit VIDEO [--keys keys.json] [--port N] [--host H]: the keyframe editor in the browser.
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <thread>

#include "command.h"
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

// Tracks with the library behind `vmocap track` (default options: template matching + IK initial
// trajectory, gradient refinement; planar or 3D motion as the page asks) and exports the BVH and
// glTF from the same result.
editor::TrackOutput TrackWithPipeline(const fs::path& video,
                                      const KeysFile& keys,
                                      const editor::TrackSettings& settings,
                                      const TrackProgress& progress) {
  TrackOptions options;
  options.mode = settings.mode;
  const TrackResult result = RunTrack(video, keys, "keys (editor)", options, progress);
  editor::TrackOutput output;
  output.result = result.motion;
  output.bvh = ExportBvh(result.model, result.world.poses, result.motion.fps, BvhPoseFrame::kScene);
  output.glb =
      ExportGlb(result.model, result.world.poses, result.motion.fps, result.world.first_frame);
  output.summary = result.summary;
  return output;
}

void SetupEdit(CLI::App& app) {
  struct Args {
    std::string video, keys, host = "127.0.0.1";
    int port = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("edit", "Keyframe editor in the browser (a local web server)");
  cmd->add_option("video", args->video, "the video to place keyframes on")->required();
  cmd->add_option("--keys", args->keys, "keys.json to edit (default: VIDEO's name + .keys.json)");
  cmd->add_option("--port", args->port, "port to listen on (default: any free port)")
      ->check(CLI::Range(0, 65535));
  cmd->add_option(
      "--host",
      args->host,
      "address to bind (default 127.0.0.1; anything else exposes the editor to the network)");
  cmd->callback([args] {
    fs::path keys = args->keys;
    if (keys.empty()) keys = fs::path(args->video).replace_extension(".keys.json");
    // Stop on Ctrl-C or SIGTERM: a thread waits for the signal and stops the server cleanly.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    editor::EditorOptions options;
    options.video = args->video;
    options.keys = keys;
    options.host = args->host;
    options.port = args->port;
    editor::EditorServer server(options, TrackWithPipeline);
    std::printf("vmocap edit: serving %s\n", server.url().c_str());
    std::printf("vmocap edit: keys file %s (Ctrl-C to stop)\n", fs::absolute(keys).c_str());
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
