// vmocap track VIDEO --keys keys.json --out result.json [--init linear|template-ik] [--no-refine]
//   [--mode planar|3d] [--height M] [--fov DEG] [--bvh out.bvh] [--overlay out.mp4]
//   [--limb-search]: the whole measurement (CONTRACT.md).
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "command.h"
#include "options_parse.h"
#include "stage_progress.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/core/progress.h"
#include "vmocap/eval/suggest.h"
#include "vmocap/export/bvh_export.h"
#include "vmocap/export/model_overlay.h"
#include "vmocap/pipeline/track_pipeline.h"

namespace vmocap::cli {
namespace {

void SetupTrack(CLI::App& app) {
  struct Args {
    std::string video, keys, out, init = "template-ik", mode = "planar", bvh, overlay;
    bool no_refine = false, suggest_keyframes = false, limb_search = false;
    int threads = kMaxTrackThreads;
    double height_m = KeyframeFitOptions{}.nominal_height_m;
    std::optional<double> fov_deg;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("track", "Measure the motion in VIDEO from the keyframes in keys.json");
  cmd->add_option("video", args->video, "input video")->required();
  cmd->add_option("--keys", args->keys, "keyframes (keys.json)")->required();
  cmd->add_option("--out", args->out, "result.json to write")->required();
  cmd->add_option("--init", args->init, "initial trajectory: linear or template-ik (default)");
  cmd->add_flag("--no-refine", args->no_refine, "skip the spatio-temporal gradient refinement");
  cmd->add_option("--mode", args->mode, "motion model: planar (default, the paper's) or 3d");
  cmd->add_option("--height",
                  args->height_m,
                  "the person's standing height in metres (default 1.7): the scale of every 3D "
                  "position and of the BVH");
  cmd->add_option("--fov",
                  args->fov_deg,
                  "the camera's horizontal field of view in degrees where keys.json gives no "
                  "camera (default 60)");
  cmd->add_option("--bvh", args->bvh, "also write the motion as BVH");
  cmd->add_flag("--limb-search",
                args->limb_search,
                "planar mode: after each refinement step, try each limb turned up to " +
                    std::to_string(static_cast<int>(kLimbSearchDeg)) +
                    " degrees either way (for limbs that swing fast between frames; can also "
                    "fling a limb off)");
  cmd->add_flag("--suggest-keyframes",
                args->suggest_keyframes,
                "print the frames where another keyframe would help most (the middles of the least "
                "confident stretches)");
  cmd->add_option(
      "--overlay", args->overlay, "also write the video with the model drawn over it (mp4)");
  AddThreadsOption(cmd, &args->threads, kMaxTrackThreads);
  cmd->callback([args] {
    TrackOptions options;
    options.init = ParseInitialTrajectory(args->init, "--init");
    options.refine = !args->no_refine;
    options.mode = ParseMotionMode(args->mode, "--mode");
    UseThreads(args->threads, &options);
    if (!(args->height_m >= 0.5 && args->height_m <= 2.5)) {
      throw InputError("command line", "--height", "expected metres in 0.5..2.5");
    }
    options.fit.nominal_height_m = args->height_m;
    if (args->fov_deg && !(*args->fov_deg >= 10 && *args->fov_deg <= 170)) {
      throw InputError("command line", "--fov", "expected degrees in 10..170");
    }
    options.horizontal_fov_deg = args->fov_deg;
    if (args->limb_search) {
      // The search turns limbs about the optical axis; 3D mode was measured worse with it.
      if (options.mode != MotionMode::kPlanar) {
        throw InputError("command line", "--limb-search", "planar mode only, not with --mode 3d");
      }
      options.refinement.limb_search.range_deg = kLimbSearchDeg;
    }
    for (const std::string* output : {&args->out, &args->bvh, &args->overlay}) {
      if (output->empty()) continue;
      CheckNotSameFile(args->video, *output);
      CheckNotSameFile(args->keys, *output);
    }
    const KeysFile keys = ReadKeysFile(args->keys);
    StageProgress progress;
    const TrackResult result =
        RunTrack(args->video, keys, args->keys, options, progress.Callback());
    progress.Finish();
    WriteFileAtomically(args->out, MotionToJson(result.motion));
    if (!args->bvh.empty()) {
      WriteBvhFile(args->bvh, result.model, result.trajectory.poses, result.motion.fps);
    }
    if (!args->overlay.empty()) {
      ProgressReporter overlay_progress("overlay",
                                        static_cast<int>(result.trajectory.poses.size()));
      WriteOverlayVideo(args->video,
                        args->overlay,
                        result.model,
                        result.camera,
                        result.trajectory,
                        keys,
                        [&](int done, int) { overlay_progress.Update(done); });
    }
    std::cerr << "vmocap track: " << result.summary << "\n";
    if (args->suggest_keyframes) {
      // Ranked from result.json's per-frame confidence (residual where a frame has none), the same
      // ranking the editor's strip shows.
      std::vector<int> keyframes;
      for (const Keyframe& k : keys.keyframes) keyframes.push_back(k.frame);
      std::cout << "suggested keyframes:";
      for (int frame : SuggestKeyframes(result.motion, keyframes, 3, 10)) std::cout << " " << frame;
      std::cout << "\n";
    }
  });
}

}  // namespace
VMOCAP_REGISTER_COMMAND(track, SetupTrack);
}  // namespace vmocap::cli
