// The editor's tracking job: runs the whole track (initial trajectory + refinement) in a background
// thread on a snapshot of the keys, reports progress, and keeps the last result for the page and
// exports.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "vmocap/core/motion_files.h"
#include "vmocap/pipeline/track_stage.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap::editor {

// What a track run produces for the editor.
struct TrackOutput {
  MotionFile result;    // result.json content: one frame per video frame tracked
  std::string bvh;      // BVH text of the motion (empty when the run could not make one)
  std::string glb;      // glTF binary of the motion (empty when the run could not make one)
  std::string summary;  // one line for the user ("refined 120 frames, mean residual 3.1")
};

// How the page asks for a run to track (POST /api/track?mode=planar|3d).
struct TrackSettings {
  MotionMode mode = MotionMode::kPlanar;  // `vmocap track --mode`
};

// Runs tracking of `video` from `keys` with `settings`, reporting its stages to `progress` as
// RunTrack does; throws on failure (InputError for bad input). Injected so tests can run the server
// without the pipeline.
using TrackRunner = std::function<TrackOutput(const std::filesystem::path& video,
                                              const KeysFile& keys,
                                              const TrackSettings& settings,
                                              const TrackProgress& progress)>;

// One background tracking job at a time.
class TrackJob {
 public:
  enum class State { kIdle, kRunning, kDone, kFailed };

  // Snapshot of the job for the page.
  struct Status {
    State state = State::kIdle;
    int run = 0;             // increments with every Start()
    double progress = 0;     // 0..1 (OverallProgress)
    std::string stage;       // "starting", a TrackStageName, "done" or "failed"
    std::string message;     // summary when done, the error when failed
    TrackSettings settings;  // of the last run started
  };

  explicit TrackJob(TrackRunner runner);
  // Asks a running job to stop (at its next progress report) and waits for it.
  ~TrackJob();
  TrackJob(const TrackJob&) = delete;
  TrackJob& operator=(const TrackJob&) = delete;

  // Starts tracking `video` from `keys` with `settings` in the background; returns false when a
  // job is still running.
  bool Start(const std::filesystem::path& video,
             const KeysFile& keys,
             const TrackSettings& settings = {});
  Status status() const;
  // Returns the output of the last successful run, or nullptr.
  std::shared_ptr<const TrackOutput> output() const;

 private:
  void Run(std::filesystem::path video, KeysFile keys, TrackSettings settings);

  TrackRunner runner_;
  mutable std::mutex mutex_;
  Status status_;
  std::shared_ptr<const TrackOutput> output_;
  std::atomic<bool> cancel_{false};
  std::thread thread_;
};

// Returns the share (0..1) of the whole job done when `stage` has done `done` of `total` steps,
// weighting the stages by their typical share of the run time (the refinement dominates); nullopt
// for kRematch, which runs between and after the refinement's passes (whose steps count both): the
// last figure holds there.
std::optional<double> OverallProgress(TrackStage stage, int done, int total);

// Returns the name of `state` as the API gives it ("idle", "running", "done", "failed").
const char* StateName(TrackJob::State state);

}  // namespace vmocap::editor
