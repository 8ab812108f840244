// Point tracks against a synthetic clip's truth (track_accuracy.h): errors, lost-state agreement.
#include "vmocap/eval/track_accuracy.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// Running counts behind a PointAccuracy.
struct Tally {
  PointAccuracy figures;
  double error_sum = 0;
  int lost_hidden = 0, lost_visible = 0, visible_non_keyframe = 0;

  void Add(const Tally& other) {
    figures.visible_frames += other.figures.visible_frames;
    figures.hidden_frames += other.figures.hidden_frames;
    figures.partial_frames += other.figures.partial_frames;
    figures.tracked_visible += other.figures.tracked_visible;
    figures.max_error_px = std::max(figures.max_error_px, other.figures.max_error_px);
    error_sum += other.error_sum;
    lost_hidden += other.lost_hidden;
    lost_visible += other.lost_visible;
    visible_non_keyframe += other.visible_non_keyframe;
  }
  PointAccuracy Finish() const {
    PointAccuracy f = figures;
    f.mean_error_px = f.tracked_visible > 0 ? error_sum / f.tracked_visible : 0.0;
    f.lost_when_hidden = f.hidden_frames > 0 ? double(lost_hidden) / f.hidden_frames : 0.0;
    f.lost_when_visible =
        visible_non_keyframe > 0 ? double(lost_visible) / visible_non_keyframe : 0.0;
    return f;
  }
};

}  // namespace

TrackAccuracy EvaluateTracks(const PointTracks& tracks,
                             const MotionFile& truth,
                             int width,
                             int height,
                             const std::string& truth_name) {
  std::map<int, const MotionFrame*> by_frame;
  for (const MotionFrame& f : truth.frames) {
    if (!f.visible) {
      throw InputError(truth_name,
                       "frames[frame " + std::to_string(f.frame) + "].visible",
                       "missing, expected a truth.json with per-landmark visibility");
    }
    by_frame[f.frame] = &f;
  }
  TrackAccuracy accuracy;
  Tally pooled;
  for (const PointTrack& track : tracks.tracks) {
    const PointAnchor anchor = AnchorOf(track.point);
    Tally tally;
    for (int i = 0; i < tracks.num_frames(); ++i) {
      const auto it = by_frame.find(tracks.first_frame + i);
      if (it == by_frame.end()) continue;
      const MotionFrame& f = *it->second;
      const Eigen::Vector2d true_point = AnchorPosition(track.point, f.joints);
      const bool inside = true_point.x() >= 0 && true_point.y() >= 0 &&
                          true_point.x() <= width - 1 && true_point.y() <= height - 1;
      const bool from_visible = (*f.visible)[Index(anchor.from)];
      const bool to_visible = (*f.visible)[Index(anchor.to)];
      const TrackState state = track.state[i];
      if (!inside || (!from_visible && !to_visible)) {
        ++tally.figures.hidden_frames;
        if (state == TrackState::kLost) ++tally.lost_hidden;
      } else if (from_visible && to_visible) {
        ++tally.figures.visible_frames;
        if (state == TrackState::kKeyframe) continue;
        ++tally.visible_non_keyframe;
        if (state == TrackState::kLost) {
          ++tally.lost_visible;
        } else {
          const double error = (track.position[i] - true_point).norm();
          ++tally.figures.tracked_visible;
          tally.error_sum += error;
          tally.figures.max_error_px = std::max(tally.figures.max_error_px, error);
        }
      } else {
        ++tally.figures.partial_frames;
      }
    }
    accuracy.points.push_back(track.point);
    accuracy.per_point.push_back(tally.Finish());
    pooled.Add(tally);
  }
  accuracy.all = pooled.Finish();
  return accuracy;
}

std::string FormatTrackAccuracy(const TrackAccuracy& accuracy) {
  std::string text =
      "point    visible hidden partial  mean_px  max_px  lost|hidden  lost|visible\n";
  char line[160];
  const auto row = [&](const std::string& name, const PointAccuracy& a) {
    std::snprintf(line,
                  sizeof(line),
                  "%-8s %7d %6d %7d %8.2f %7.2f %11.1f%% %12.1f%%\n",
                  name.c_str(),
                  a.visible_frames,
                  a.hidden_frames,
                  a.partial_frames,
                  a.mean_error_px,
                  a.max_error_px,
                  100 * a.lost_when_hidden,
                  100 * a.lost_when_visible);
    text += line;
  };
  for (size_t p = 0; p < accuracy.points.size(); ++p) {
    row(TrackedPointName(accuracy.points[p]), accuracy.per_point[p]);
  }
  row("all", accuracy.all);
  return text;
}

}  // namespace vmocap
