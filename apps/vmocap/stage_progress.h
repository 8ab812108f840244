// Progress of the track job's stages on stderr (a ProgressReporter per stage: shown on a terminal,
// quiet otherwise), for the commands that run it.
#pragma once

#include <memory>
#include <optional>

#include "vmocap/core/progress.h"
#include "vmocap/pipeline/track_stage.h"

namespace vmocap::cli {

// Reports RunTrack's stages as they come, each line labelled with TrackStageName; a change of
// stage starts a new progress line.
class StageProgress {
 public:
  // Returns the callback to pass to RunTrack (it refers to this object).
  TrackProgress Callback() {
    return [this](TrackStage stage, int done, int total) {
      if (stage != stage_) {
        stage_ = stage;
        // A stage can resume (the refinement after the re-tracking): its rate counts from here.
        reporter_ = std::make_unique<ProgressReporter>(TrackStageName(stage), total, done);
      }
      reporter_->Update(done);
    };
  }
  // Ends the current stage's line.
  void Finish() { reporter_.reset(); }

 private:
  std::unique_ptr<ProgressReporter> reporter_;
  std::optional<TrackStage> stage_;
};

}  // namespace vmocap::cli
