// Accuracy of point tracks against a synthetic clip's truth.json: position error where the point is
// visible, and how well the lost state agrees with truth's visibility.
#pragma once

#include <string>
#include <vector>

#include "vmocap/core/motion_files.h"
#include "vmocap/track/template_tracker.h"

namespace vmocap {

// Figures of one point (or of all points together).
struct PointAccuracy {
  int visible_frames = 0;    // both anchor landmarks visible and the point inside the image
  int hidden_frames = 0;     // both anchor landmarks hidden, or the point outside the image
  int partial_frames = 0;    // one of the two hidden: counted in neither measure
  int tracked_visible = 0;   // visible frames with state tracked (keyframes are not counted)
  double mean_error_px = 0;  // mean distance to the true anchor over tracked visible frames
  double max_error_px = 0;
  double lost_when_hidden = 0;  // fraction of hidden frames reported lost (goal >= 0.9)
  double lost_when_visible =
      0;  // fraction of visible non-keyframe frames reported lost (goal < 0.05)
};

// Per-point figures and the pooled figures.
struct TrackAccuracy {
  std::vector<TrackedPoint> points;
  std::vector<PointAccuracy> per_point;
  PointAccuracy all;
};

// Compares `tracks` with `truth` (needs joints2d and the visible map) frame by frame; frames
// missing from truth are skipped. `width` x `height` is the image size. Throws InputError naming
// `truth_name` when truth has no visibility map.
TrackAccuracy EvaluateTracks(const PointTracks& tracks,
                             const MotionFile& truth,
                             int width,
                             int height,
                             const std::string& truth_name);

// Returns the figures as a small text table (what `vmocap points --truth` prints).
std::string FormatTrackAccuracy(const TrackAccuracy& accuracy);

}  // namespace vmocap
