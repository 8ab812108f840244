// Tracking accuracy on a small synthetic clip with exact truth (vmocap synth's renderer): the
// thresholds are the measured figures with a margin, so a regression in matching, blending or the
// lost test fails.
#include "vmocap/eval/track_accuracy.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "vmocap/synth/builtin_motions.h"
#include "vmocap/synth/synthesize.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

TEST(TrackAccuracy, WaveClipFrontViewMeetsTheGoalsExceptTheWavingHand) {
  const fs::path dir =
      fs::temp_directory_path() / ("vmocap_track_accuracy_" + std::to_string(::getpid()));
  SynthOptions synth;
  synth.view = CameraView::kFront;
  synth.width = 320;
  synth.height = 240;
  synth.source = "builtin:wave";
  const SynthResult clip = SynthesizeClip(BuiltinMotion("wave"), synth, dir);
  VideoReader video(dir / "video.mp4");
  const std::vector<TrackedPoint> points = DefaultPoints(clip.keys);
  ASSERT_EQ(points.size(), 5u);
  const PointTracks tracks = TrackPoints(video, clip.keys, points, TemplateTrackerOptions{});
  const TrackAccuracy accuracy = EvaluateTracks(tracks, clip.truth, 320, 240, "truth.json");
  SCOPED_TRACE(FormatTrackAccuracy(accuracy));
  for (size_t p = 0; p < points.size(); ++p) {
    const PointAccuracy& a = accuracy.per_point[p];
    SCOPED_TRACE(TrackedPointName(points[p]));
    EXPECT_GT(a.visible_frames, 60);
    EXPECT_GT(a.tracked_visible, 0);
    if (points[p] == TrackedPoint::kRHand) {
      // The waving hand turns ~10 degrees a frame: the keyframe template stops matching within a
      // few frames (measured 97% of its frames lost), but where it is reported tracked it is right.
      EXPECT_LT(a.mean_error_px, 2.5);
    } else {
      // Measured: mean 0.02..0.23 px, nothing lost.
      EXPECT_LT(a.mean_error_px, 1.0);
      EXPECT_LT(a.lost_when_visible, 0.05);
    }
  }
  // Every track passes exactly through the keyframe positions.
  for (const PointTrack& track : tracks.tracks) {
    for (const Keyframe& k : clip.keys.keyframes) {
      const auto key = AnchorPosition(track.point, k.joints);
      ASSERT_TRUE(key.has_value());
      EXPECT_EQ(track.state[k.frame - tracks.first_frame], TrackState::kKeyframe);
      EXPECT_EQ(track.position[k.frame - tracks.first_frame], *key);
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vmocap
