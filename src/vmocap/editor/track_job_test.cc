// The editor's tracking job: the overall progress figure over the track job's stages.
#include "vmocap/editor/track_job.h"

#include <gtest/gtest.h>

namespace vmocap::editor {
namespace {

TEST(OverallProgress, RunsFromZeroToOneThroughTheStagesInOrder) {
  EXPECT_DOUBLE_EQ(*OverallProgress(TrackStage::kFit, 0, 1), 0.0);
  double last = 0;
  for (TrackStage stage : {TrackStage::kFit,
                           TrackStage::kMatch,
                           TrackStage::kInitial,
                           TrackStage::kRefine,
                           TrackStage::kOutput}) {
    for (int done = 0; done <= 4; ++done) {
      const double now = *OverallProgress(stage, done, 4);
      EXPECT_GE(now, last) << TrackStageName(stage) << " " << done;
      last = now;
    }
  }
  EXPECT_NEAR(last, 1.0, 1e-12);
}

TEST(OverallProgress, HoldsDuringTheRematch) {
  // It runs between the refinement's two passes, whose steps count both: no figure of its own.
  EXPECT_FALSE(OverallProgress(TrackStage::kRematch, 0, 1).has_value());
  EXPECT_LT(*OverallProgress(TrackStage::kRefine, 1, 2),
            *OverallProgress(TrackStage::kOutput, 0, 1));
}

}  // namespace
}  // namespace vmocap::editor
