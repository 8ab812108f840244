// The track job's stages and its progress callback, shared by RunTrack, the CLI's progress lines
// and the editor's job status.
#pragma once

#include <functional>

namespace vmocap {

// The stages of RunTrack, in the order they first run. A template-ik run with refinement goes
// fit, match, initial, refine (first pass), rematch, refine (second pass), rematch, output; linear
// skips both matching stages, and without refinement the job goes from initial to output.
enum class TrackStage {
  kFit,      // the body model fitted to the keyframes
  kMatch,    // template matching of head, hands and feet (template-ik; given tracks: read)
  kInitial,  // the initial trajectory built
  kRefine,   // the gradient refinement; its steps count both passes as one run
  kRematch,  // template matching again along the refined model (template-ik with refinement)
  kOutput,   // result.json's frames made from the trajectory
};
inline constexpr int kNumTrackStages = 6;

// Returns the stage's name as the progress line and the editor's status show it: "fit", "track",
// "initial", "refine", "retrack", "output".
constexpr const char* TrackStageName(TrackStage stage) {
  switch (stage) {
    case TrackStage::kFit:
      return "fit";
    case TrackStage::kMatch:
      return "track";
    case TrackStage::kInitial:
      return "initial";
    case TrackStage::kRefine:
      return "refine";
    case TrackStage::kRematch:
      return "retrack";
    case TrackStage::kOutput:
      return "output";
  }
  return "?";
}

// Progress of RunTrack: `stage` has done `done` of `total` steps (frames for kRefine, 0 or 1 of 1
// for the others). Called on the caller's thread or, during kRefine, on one of the refinement's
// pass threads, one call at a time. It may throw to cancel the job.
using TrackProgress = std::function<void(TrackStage stage, int done, int total)>;

}  // namespace vmocap
