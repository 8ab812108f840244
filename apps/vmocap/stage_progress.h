// What the commands that run the track job share: progress of its stages on stderr (a
// ProgressReporter per stage: shown on a terminal, quiet otherwise) and the --threads option.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "vmocap/core/progress.h"
#include "vmocap/pipeline/track_pipeline.h"

namespace vmocap::cli {

// Adds --threads N (1..kMaxTrackThreads, default the most) to `command`, stored in `threads`.
inline void AddThreadsOption(CLI::App* command, int* threads) {
  command
      ->add_option("--threads",
                   *threads,
                   "threads: " + std::to_string(kMaxTrackThreads) +
                       " (default) runs the forward and backward passes at once, 1 one after the "
                       "other (less memory; the same result)")
      ->check(CLI::Range(1, kMaxTrackThreads));
}

// Reports RunTrack's stages as they come; a new stage name starts a new progress line.
class StageProgress {
 public:
  // Returns the callback to pass to RunTrack (it refers to this object).
  TrackProgress Callback() {
    return [this](const std::string& stage, int done, int total) {
      if (stage != stage_) {
        stage_ = stage;
        // A stage can resume (the refinement after the re-tracking): its rate counts from here.
        reporter_ = std::make_unique<ProgressReporter>(stage, total, done);
      }
      reporter_->Update(done);
    };
  }
  // Ends the current stage's line.
  void Finish() { reporter_.reset(); }

 private:
  std::unique_ptr<ProgressReporter> reporter_;
  std::string stage_;
};

}  // namespace vmocap::cli
