// vmocap synth --motion FILE.bvh|builtin:NAME --out DIR [--camera side|front|three-quarter]
// [--frames A:B]
// [--fps F] [--size WxH]: a synthetic clip with exact ground truth (DIR/video.mp4, truth.json,
// keys.json).
#include <cstdio>
#include <memory>

#include "command.h"
#include "vmocap/synth/synthesize.h"

namespace vmocap::cli {
namespace {

void SetupSynth(CLI::App& app) {
  struct Args {
    std::string motion, out, camera = "side", frames, size = "640x480";
    double fps = 30.0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("synth", "Render a synthetic clip with ground truth from a motion");
  cmd->add_option("--motion", args->motion, "FILE.bvh or builtin:walk, builtin:shelf, builtin:wave")
      ->required();
  cmd->add_option("--out", args->out, "output folder (video.mp4, truth.json, keys.json)")
      ->required();
  cmd->add_option("--camera",
                  args->camera,
                  "side, front or three-quarter (relative to the subject's facing)")
      ->capture_default_str();
  cmd->add_option(
      "--frames", args->frames, "clip frames A:B to render (0-based, inclusive; default all)");
  cmd->add_option("--fps", args->fps, "output frame rate (the motion is resampled)")
      ->capture_default_str();
  cmd->add_option("--size", args->size, "image size WxH")->capture_default_str();
  cmd->callback([args] {
    SynthOptions options;
    options.view = ParseCameraView(args->camera);
    if (!args->frames.empty()) options.frames = ParseFrameRange(args->frames);
    options.fps = args->fps;
    std::tie(options.width, options.height) = ParseImageSize(args->size);
    options.source = args->motion;
    const MotionClip clip = LoadMotion(args->motion);
    const SynthResult result = SynthesizeClip(clip, options, args->out);
    std::printf("wrote %s/video.mp4 (%zu frames, %dx%d, %.6g fps), truth.json, keys.json\n",
                args->out.c_str(),
                result.truth.frames.size(),
                options.width,
                options.height,
                options.fps);
  });
}

}  // namespace
VMOCAP_REGISTER_COMMAND(synth, SetupSynth);
}  // namespace vmocap::cli
