// vmocap demo [--out DIR]: the main job on the embedded default. Synthesises the built-in side-view
// walk, tracks it from its first and last keyframes (template matching + IK, then the gradient
// method), writes result.json, motion.bvh and overlay.mp4, and prints the accuracy against the
// exact ground truth.
#include <iostream>

#include "command.h"
#include "experiment.h"
#include "vmocap/core/files.h"
#include "vmocap/core/output_files.h"
#include "vmocap/export/bvh_export.h"
#include "vmocap/export/model_overlay.h"

namespace vmocap::cli {
namespace {

void SetupDemo(CLI::App& app) {
  struct Args {
    std::string out = "out/demo", motion = "builtin:walk";
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("demo", "Synthesise the built-in walk, track it, report accuracy");
  cmd->add_option("--out", args->out, "output folder (default out/demo)");
  cmd->add_option("--motion", args->motion, "motion to synthesise (default builtin:walk)");
  cmd->callback([args] {
    const std::filesystem::path out = args->out;
    std::filesystem::create_directories(out);
    // The three outputs are checked before the work and staged: all of them appear, or none.
    OutputFiles outputs({});
    const std::filesystem::path result_json = outputs.Add(out / "result.json", "--out");
    const std::filesystem::path motion_bvh = outputs.Add(out / "motion.bvh", "--out");
    const std::filesystem::path overlay_mp4 = outputs.Add(out / "overlay.mp4", "--out");
    std::cout << "vmocap demo: synthesising " << args->motion << " into " << (out / "clip").string()
              << "\n";
    // In the side view the subject's right arm is behind the body at the keyframes; like the paper,
    // it is left out of the measurement.
    const SyntheticClip clip = MakeClip(args->motion,
                                        out / "clip",
                                        CameraView::kSide,
                                        640,
                                        480,
                                        {0, -1},
                                        {Part::kRUpperArm, Part::kRForearm, Part::kRHand});
    std::cout << "vmocap demo: tracking " << clip.synth.truth.frames.size()
              << " frames from 2 keyframes (template-ik + refine)\n";
    const VariantOutcome outcome =
        RunVariant(Measured(clip, "demo"), "template-ik + refine", TrackOptions{});
    WriteFileAtomically(result_json, MotionToJson(outcome.track.motion));
    WriteBvhFile(motion_bvh,
                 outcome.track.model,
                 outcome.track.world.poses,
                 outcome.track.motion.fps,
                 BvhPoseFrame::kScene);
    WriteOverlayVideo(clip.dir / "video.mp4",
                      overlay_mp4,
                      outcome.track.model,
                      outcome.track.camera,
                      outcome.track.trajectory,
                      clip.synth.keys);
    outputs.Commit();
    std::cout << "vmocap demo: " << outcome.track.summary << " (" << outcome.seconds << " s)\n";
    std::cout << "wrote " << (out / "result.json").string() << ", " << (out / "motion.bvh").string()
              << ", " << (out / "overlay.mp4").string() << "\n\naccuracy against ground truth:\n"
              << FormatEvaluation(outcome.evaluation);
  });
}

}  // namespace
VMOCAP_REGISTER_COMMAND(demo, SetupDemo);
}  // namespace vmocap::cli
