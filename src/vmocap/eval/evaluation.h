// Accuracy of measured motion against ground truth (vmocap eval): 2D errors in pixels, PCK relative
// to the figure's height in the image, per-landmark means, and 3D errors where both sides have
// joints3d.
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
      landmark_mean_px{};                         // per-landmark mean 2D error (NaN if excluded)
  std::optional<ErrorStats> error3d_m;            // when both files carry joints3d
  std::optional<VisibilityAgreement> visibility;  // when both files carry `visible` maps
  std::vector<double> frame_mean_px;  // mean 2D error per compared frame, in frame order
  std::vector<int> frames;            // the compared frame indices
};

// Compares `result` with `truth` frame by frame (matched by frame index), leaving out `excluded`
// landmarks. The figure's height in a frame is the vertical extent of truth's 20 landmarks there.
// Throws InputError (naming `result_name`) when no frame is in both.
Evaluation Evaluate(const MotionFile& result,
                    const MotionFile& truth,
                    const std::array<bool, kNumLandmarks>& excluded,
                    const std::string& result_name);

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
