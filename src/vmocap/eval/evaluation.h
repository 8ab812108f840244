// Accuracy of measured motion against ground truth or a reference (vmocap eval): 2D errors in
// pixels and in % of the body's height in the image, PCK, per-landmark means, and, where both
// sides have 3D joints, the camera-frame error, the root-aligned MPJPE and the PA-MPJPE (after the
// best similarity alignment, per frame). A reference may give only some landmarks (a learned
// detector's): only landmarks both files give are compared.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/core/motion_files.h"

namespace vmocap {

// Summary statistics of a set of errors.
struct ErrorStats {
  int count = 0;
  double mean = 0, median = 0, p95 = 0, max = 0;
};

// How a result's own `visible` map agrees with the truth's, over the compared landmark positions.
struct VisibilityAgreement {
  int truth_hidden = 0, marked_hidden = 0;    // hidden in truth; of those, hidden in the result too
  int truth_visible = 0, wrongly_hidden = 0;  // visible in truth; of those, hidden in the result
};

// The result of comparing a result file with a truth file.
struct Evaluation {
  int frames_compared = 0;        // frames present in both files
  ErrorStats error2d_px;          // every compared landmark
  ErrorStats error2d_visible_px;  // landmarks that truth marks visible (all, when truth has no map)
  double pck5 = 0, pck10 = 0;     // fraction within 5% / 10% of the figure's height in the image
  std::array<double, kNumLandmarks>
      landmark_mean_px{};  // per-landmark mean 2D error (NaN if excluded)
  // Median over the compared frames of the vertical extent of the truth's 2D landmarks, pixels:
  // the "body height" that the % figures and PCK refer to.
  double body_height_px = 0;
  std::optional<ErrorStats> error3d_m;  // camera frame, unaligned, when both files carry joints3d
  // Over the 12 limb joints (shoulders, elbows, wrists, hips, knees, ankles) both files give in 3D,
  // metres, one value per frame: the mean joint distance after translating the result's root
  // (pelvis, else the mid-hip point) onto the truth's (MPJPE), and after the similarity transform
  // (rotation, translation, scale; Umeyama) that fits the result's joints best to the truth's
  // (PA-MPJPE). Frames with fewer than 4 such joints are left out.
  std::optional<ErrorStats> mpjpe_root_m, pa_mpjpe_m;
  std::optional<VisibilityAgreement> visibility;  // when both files carry `visible` maps
  std::vector<double> frame_mean_px;  // mean 2D error per compared frame, in frame order
  std::vector<int> frames;            // the compared frame indices
};

// Compares `result` with `truth` frame by frame (matched by frame index), leaving out `excluded`
// landmarks, landmarks either file lacks, and the frames in `skip_frames`. PCK's height in a
// frame is the vertical extent of the truth's landmarks there. Throws InputError (naming
// `result_name`) when no frame is left to compare.
Evaluation Evaluate(const MotionFile& result,
                    const MotionFile& truth,
                    const std::array<bool, kNumLandmarks>& excluded,
                    const std::string& result_name,
                    const std::vector<int>& skip_frames = {});

// Returns the frames of a comma-separated list of frame indices and ranges A:B (inclusive), e.g.
// "0,45:50,99". Throws InputError naming `option` for anything else.
std::vector<int> ParseFrameList(const std::string& list, const std::string& option);

// Returns the landmarks named in a comma-separated list of landmark or part names (a part stands
// for the landmark at its end, e.g. r_forearm -> r_wrist, and for the head: head_top). Throws
// InputError naming `option` for an unknown name.
std::array<bool, kNumLandmarks> ParseLandmarkList(const std::string& list,
                                                  const std::string& option);

// Returns a human-readable report (the text `vmocap eval` prints).
std::string FormatEvaluation(const Evaluation& evaluation);
// Returns the evaluation as JSON text (for scripts).
std::string EvaluationToJson(const Evaluation& evaluation);

// Returns statistics of `errors` (sorted copy; p95 by nearest rank).
ErrorStats ComputeStats(std::vector<double> errors);

}  // namespace vmocap
