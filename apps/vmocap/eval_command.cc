// vmocap eval RESULT.json TRUTH.json [--exclude LIST] [--skip-frames LIST] [--skip-keyframes KEYS]
// [--json OUT]: accuracy against ground truth or a reference with some of the landmarks.
#include <iostream>

#include "command.h"
#include "vmocap/core/files.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/core/output_files.h"
#include "vmocap/eval/evaluation.h"

namespace vmocap::cli {
namespace {

void SetupEval(CLI::App& app) {
  struct Args {
    std::string result, truth, exclude, json_out, skip_frames, skip_keyframes;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("eval", "Compare a result.json with a truth.json: 2D/3D errors, PCK");
  cmd->add_option("result", args->result, "result.json written by vmocap track")->required();
  cmd->add_option("truth", args->truth, "truth.json written by vmocap synth")->required();
  cmd->add_option("--exclude",
                  args->exclude,
                  "comma-separated landmarks or parts left out (e.g. r_elbow,r_wrist,r_hand_tip)");
  cmd->add_option("--skip-frames",
                  args->skip_frames,
                  "comma-separated frames or ranges A:B left out (e.g. 0,45:50,99)");
  cmd->add_option("--skip-keyframes",
                  args->skip_keyframes,
                  "keys.json whose keyframes are left out (the frames the user pinned)");
  cmd->add_option("--json", args->json_out, "also write the figures as JSON to this file");
  cmd->callback([args] {
    OutputFiles outputs({args->result, args->truth});
    const std::filesystem::path json_out =
        args->json_out.empty() ? "" : outputs.Add(args->json_out, "--json");
    const MotionFile result = ReadMotionFile(args->result);
    const MotionFile truth = ReadMotionFile(args->truth);
    std::vector<int> skip = ParseFrameList(args->skip_frames, "--skip-frames");
    if (!args->skip_keyframes.empty()) {
      for (const Keyframe& kf : ReadKeysFile(args->skip_keyframes).keyframes)
        skip.push_back(kf.frame);
    }
    const Evaluation ev =
        Evaluate(result, truth, ParseLandmarkList(args->exclude, "--exclude"), args->result, skip);
    std::cout << FormatEvaluation(ev);
    if (!json_out.empty()) {
      WriteFileAtomically(json_out, EvaluationToJson(ev));
      outputs.Commit();
    }
  });
}

}  // namespace
VMOCAP_REGISTER_COMMAND(eval, SetupEval);
}  // namespace vmocap::cli
