// vmocap eval RESULT.json TRUTH.json [--exclude LIST] [--json OUT]: accuracy against ground truth.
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
    std::string result, truth, exclude, json_out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd =
      app.add_subcommand("eval", "Compare a result.json with a truth.json: 2D/3D errors, PCK");
  cmd->add_option("result", args->result, "result.json written by vmocap track")->required();
  cmd->add_option("truth", args->truth, "truth.json written by vmocap synth")->required();
  cmd->add_option("--exclude",
                  args->exclude,
                  "comma-separated landmarks or parts left out (e.g. r_elbow,r_wrist,r_hand_tip)");
  cmd->add_option("--json", args->json_out, "also write the figures as JSON to this file");
  cmd->callback([args] {
    OutputFiles outputs({args->result, args->truth});
    const std::filesystem::path json_out =
        args->json_out.empty() ? "" : outputs.Add(args->json_out, "--json");
    const MotionFile result = ReadMotionFile(args->result);
    const MotionFile truth = ReadMotionFile(args->truth);
    const Evaluation ev =
        Evaluate(result, truth, ParseLandmarkList(args->exclude, "--exclude"), args->result);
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
