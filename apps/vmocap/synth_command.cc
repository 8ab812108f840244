// vmocap synth --motion FILE.bvh|builtin:NAME --out DIR [--camera side|front|three-quarter]
// [--frames A:B]
// [--fps F] [--size WxH]: a synthetic clip with exact ground truth (DIR/video.mp4, truth.json,
// keys.json).
#include <cstdio>
#include <filesystem>
#include <memory>

#include "command.h"
#include "vmocap/core/error.h"
#include "vmocap/core/output_files.h"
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
    // The outputs before any work: the folder (removed again if the run fails while it is still
    // empty), then its three files, staged so that all or none of them appear.
    namespace fs = std::filesystem;
    const fs::path dir = args->out;
    std::error_code ec;
    const bool created = fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir)) {
      throw InputError(args->out, "--out", "cannot be created as a folder: " + ec.message());
    }
    SynthResult result;
    try {
      const bool builtin = args->motion.rfind("builtin:", 0) == 0;
      OutputFiles outputs({builtin ? fs::path() : fs::path(args->motion)});
      const SynthPaths final_paths = SynthPaths::In(dir);
      const SynthPaths staged{outputs.Add(final_paths.video, "--out"),
                              outputs.Add(final_paths.truth, "--out"),
                              outputs.Add(final_paths.keys, "--out")};
      result = SynthesizeClip(LoadMotion(args->motion), options, staged);
      outputs.Commit();
    } catch (...) {
      if (created) fs::remove(dir, ec);  // only when empty
      throw;
    }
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
