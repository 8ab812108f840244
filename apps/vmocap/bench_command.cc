// vmocap bench paper [--out DIR]: the paper's two experiments reproduced on synthetic clips with
// exact ground truth. The shelf reach (39 frames) and the side-view walk (153 frames, the far arm
// excluded as the paper did), each tracked from its start and end keyframes only with the four
// variants: linear, linear + refine, template-ik, template-ik + refine. Prints a table of mean and
// p95 2D error and writes overlay strips like the paper's figures 3 and 4. Two oracle rows per clip
// follow: template + IK from the ground truth's point positions (a perfect tracker), without and
// with the refinement; they are the reference for the refinement, not results of the tool.
#include <algorithm>
#include <iomanip>
#include <iostream>

#include "auto_pose_bench.h"
#include "bench_clips.h"
#include "bench_speed.h"
#include "command.h"
#include "experiment.h"

namespace vmocap::cli {
namespace {

struct Experiment {
  std::string name, motion;
  std::pair<int, int> frames;
  std::vector<Part> exclude;
};

void RunPaperExperiments(const std::filesystem::path& out, int width, int height) {
  const std::vector<Experiment> experiments = {
      {"shelf", "builtin:shelf", {0, -1}, {}},
      // Walking right to left in a side view shows the subject's left side; its right arm is behind
      // the body, and the paper left it out of the measurement.
      {"walk", "builtin:walk", {0, -1}, {Part::kRUpperArm, Part::kRForearm, Part::kRHand}},
  };
  struct Variant {
    std::string name;
    InitialTrajectoryKind init;
    bool refine;
    bool true_tracks = false;  // oracle: the tracked points from the ground truth
  };
  const std::vector<Variant> variants = {
      {"linear", InitialTrajectoryKind::kLinear, false},
      {"linear + refine", InitialTrajectoryKind::kLinear, true},
      {"template-ik", InitialTrajectoryKind::kTemplateIk, false},
      {"template-ik + refine", InitialTrajectoryKind::kTemplateIk, true},
      {"oracle: template-ik (true tracks)", InitialTrajectoryKind::kTemplateIk, false, true},
      {"oracle: template-ik (true tracks) + refine",
       InitialTrajectoryKind::kTemplateIk,
       true,
       true}};
  std::cout
      << "| clip | frames | variant | mean 2D error (px) | p95 (px) | max (px) | mean, visible "
         "landmarks (px) | PCK@5% | time (s) |\n"
      << "|---|---|---|---|---|---|---|---|---|\n";
  for (const Experiment& e : experiments) {
    const MeasuredClip clip = Measured(
        MakeClip(e.motion, out / e.name, CameraView::kSide, width, height, e.frames, e.exclude),
        e.name);
    const int n = static_cast<int>(clip.truth.frames.size());
    for (const Variant& v : variants) {
      TrackOptions options;
      options.init = v.init;
      options.refine = v.refine;
      if (v.true_tracks) options.given_tracks = TrueTracks(clip);
      const VariantOutcome outcome = RunVariant(clip, v.name, options);
      const ErrorStats& s = outcome.evaluation.error2d_px;
      std::cout << std::fixed << std::setprecision(2) << "| " << e.name << " | " << n << " | "
                << v.name << " | " << s.mean << " | " << s.p95 << " | " << s.max << " | "
                << outcome.evaluation.error2d_visible_px.mean << " | " << std::setprecision(1)
                << 100 * outcome.evaluation.pck5 << "% | " << outcome.seconds << " |\n"
                << std::flush;
      std::string file = v.name;
      file.erase(
          std::remove_if(
              file.begin(), file.end(), [](char c) { return c == ':' || c == '(' || c == ')'; }),
          file.end());
      for (char& c : file) c = (c == ' ' || c == '+') ? '_' : c;
      WriteOverlayStrip(clip,
                        outcome,
                        {0, n / 4, n / 2, 3 * n / 4, n - 1},
                        240,
                        out / (e.name + "_" + file + ".png"));
    }
  }
  std::cout
      << "\nvisible landmarks: those the rendered body does not hide in that frame (the far "
         "side's are often hidden in these side views and cannot be measured from the image)."
         "\noracle rows: the tracked points (head, hands, feet) and their image angles taken from "
         "the ground truth, a perfect tracker; the reference for the refinement, not results of "
         "the tool.\n";
}

void SetupBench(CLI::App& app) {
  struct Args {
    std::string out = "out/paper";
    int width = 640, height = 480;
  };
  auto args = std::make_shared<Args>();
  CLI::App* bench = app.add_subcommand("bench", "Reproducible experiments");
  bench->require_subcommand(1);
  CLI::App* paper = bench->add_subcommand(
      "paper", "The paper's experiments: 4 variants and 2 oracle rows on shelf and walk");
  paper->add_option(
      "--out", args->out, "folder for the clips and overlay strips (default out/paper)");
  paper->add_option("--width", args->width, "image width (default 640)");
  paper->add_option("--height", args->height, "image height (default 480)");
  paper->callback([args] {
    std::filesystem::create_directories(args->out);
    RunPaperExperiments(args->out, args->width, args->height);
  });
  struct AutoPoseArgs {
    std::vector<std::filesystem::path> clips, detections;
    AutoPoseBenchOptions options;
  };
  auto auto_pose = std::make_shared<AutoPoseArgs>();
  CLI::App* ap = bench->add_subcommand(
      "auto-pose", "The editor's Auto-pose pre-fill against rendered clips' truth");
  ap->add_option("--clip", auto_pose->clips, "a rendered clip's folder (keys.json, truth.json)")
      ->required();
  ap->add_option("--detections", auto_pose->detections, "its detections.json, one per --clip")
      ->required();
  ap->add_option("--key-every",
                 auto_pose->options.key_every,
                 "also keyframes from the truth every N frames (default 0: keys.json's only)");
  ap->add_option("--swap-below",
                 auto_pose->options.swap_below,
                 "left/right swapped below this share of the unswapped distance (default 0.5)");
  ap->add_option("--move",
                 auto_pose->options.move_fraction,
                 "a landmark is moved when off by more than this share "
                 "of the body's height (default 0.02)");
  ap->callback([auto_pose] {
    RunAutoPoseBench(auto_pose->clips, auto_pose->detections, auto_pose->options);
  });
  SetupBenchClips(bench);
  SetupBenchSpeed(bench);
}

}  // namespace
VMOCAP_REGISTER_COMMAND(bench, SetupBench);
}  // namespace vmocap::cli
