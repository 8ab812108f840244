// Track a clip on disk and measure the result against its ground truth or a reference: the work
// shared by `vmocap demo` and the `vmocap bench` experiments (synthetic clips, realistic renders,
// real clips).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/core/landmarks.h"
#include "vmocap/eval/evaluation.h"
#include "vmocap/pipeline/track_pipeline.h"
#include "vmocap/synth/synthesize.h"

namespace vmocap::cli {

// A clip on disk and what its results are measured against.
struct MeasuredClip {
  std::string name;
  std::filesystem::path video, keys_path;
  KeysFile keys;
  MotionFile truth;  // exact ground truth, or a reference (a detector's landmarks)
  std::array<bool, kNumLandmarks> excluded_landmarks{};  // left out of the evaluation
  std::vector<int> skip_frames;                          // frames left out of the evaluation
};

// A synthetic clip on disk: DIR/video.mp4, DIR/truth.json, DIR/keys.json.
struct SyntheticClip {
  std::filesystem::path dir;
  SynthResult synth;
  std::array<bool, kNumLandmarks> excluded_landmarks{};  // left out of the evaluation
};

// Synthesises `motion` ("builtin:NAME" or a BVH path) into `dir` at `width` x `height`, with
// `frames` (clip frame range, or all when first > last) and `exclude` parts written into keys.json.
SyntheticClip MakeClip(const std::string& motion,
                       const std::filesystem::path& dir,
                       CameraView view,
                       int width,
                       int height,
                       std::pair<int, int> frames,
                       const std::vector<Part>& exclude);
// Returns `clip` as a MeasuredClip named `name` (every frame evaluated).
MeasuredClip Measured(const SyntheticClip& clip, const std::string& name);

// One tracked variant of a clip and its accuracy.
struct VariantOutcome {
  std::string name;  // e.g. "template-ik + refine"
  TrackResult track;
  Evaluation evaluation;
  double seconds = 0;  // wall time of RunTrack
};

// Returns a TrackOptions::given_tracks that reads the tracked points' anchors from the clip's
// ground truth: a perfect tracker. Runs with it are an oracle, the reference for the refinement
// (what it achieves from the best initial trajectory template + IK can give), not results of the
// tool.
std::function<std::optional<GivenTrackSample>(TrackedPoint, int)> TrueTracks(
    const MeasuredClip& clip);

// Tracks `clip` with `options` from its keys and evaluates against its truth (its excluded
// landmarks and skipped frames left out).
VariantOutcome RunVariant(const MeasuredClip& clip,
                          const std::string& name,
                          const TrackOptions& options);

// Writes a PNG strip of `frames` of the clip's video with `outcome`'s model drawn over each (like
// the paper's figures 3 and 4), each tile scaled to `tile_height` pixels. With `close_up`, each
// tile is cropped to the body (the model's and the truth's landmarks, with a margin) and the
// truth's landmarks are drawn as white dots.
void WriteOverlayStrip(const MeasuredClip& clip,
                       const VariantOutcome& outcome,
                       const std::vector<int>& frames,
                       int tile_height,
                       const std::filesystem::path& png,
                       bool close_up = false);

}  // namespace vmocap::cli
