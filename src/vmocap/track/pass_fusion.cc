// Pass fusion: a point's forward and backward passes blended into one track.
#include <algorithm>
#include <optional>
#include <utility>

#include "vmocap/core/angles.h"
#include "vmocap/track/template_tracker_internal.h"

namespace vmocap::track_internal {
namespace {

// Returns the other hand for a hand, the other foot for a foot (the point whose anchor is the
// mirror image of this one's), std::nullopt for the head.
std::optional<TrackedPoint> TwinPoint(TrackedPoint point) {
  const Landmark mirrored = MirrorLandmark(AnchorOf(point).from);
  for (int q = 0; q < kNumTrackedPoints; ++q) {
    const TrackedPoint other = static_cast<TrackedPoint>(q);
    if (other != point && AnchorOf(other).from == mirrored) return other;
  }
  return std::nullopt;
}

}  // namespace

void Blend(const Pass& forward,
           const Pass& backward,
           int first_frame,
           int begin,
           int end,
           double segment_px,
           const TemplateTrackerOptions& options,
           PointTrack* track,
           std::vector<char>* redetected) {
  const double tolerance_px = options.fusion.agreement_fraction * segment_px;
  for (int i = begin; i <= end; ++i) {
    const int frame = first_frame + i;
    const bool has_f = forward.origin_of[i] >= 0 && forward.tracked[i];
    const bool has_b = backward.origin_of[i] >= 0 && backward.tracked[i];
    const Pass* alone = nullptr;  // the one pass the frame is taken from, when not blended
    if (has_f && has_b) {
      const double disagreement = (forward.position[i] - backward.position[i]).norm();
      if (disagreement <= tolerance_px) {
        const int f0 = forward.origin_of[i], b0 = backward.origin_of[i];
        const double w = b0 > f0 ? double(frame - f0) / (b0 - f0) : 0.5;
        track->position[i] = (1 - w) * forward.position[i] + w * backward.position[i];
        track->angle_rad[i] =
            WrapAngle(forward.angle[i] + w * WrapAngle(backward.angle[i] - forward.angle[i]));
        const double ratio = (1 - w) * forward.residual_ratio[i] + w * backward.residual_ratio[i];
        track->confidence[i] = ResidualConfidence(ratio, options.residual.lost_ratio) *
                               (1.0 - disagreement / tolerance_px);
        track->state[i] = TrackState::kTracked;
        continue;
      }
      // They cannot both be right. When one matches far better, the other has lost the point
      // while still matching what was behind it (see fusion.clearly_better_fraction): the better
      // one is kept. Otherwise which one is right cannot be told from here (the wrong one has
      // usually locked onto a look-alike: the other foot, the other hand): lost, so the positions
      // are interpolated from frames where the passes agree. (Explicitly: a keyframe that does not
      // give the point is blended by both intervals it ends and begins.)
      const bool forward_better = forward.residual_ratio[i] <= backward.residual_ratio[i];
      const double better = (forward_better ? forward : backward).residual_ratio[i];
      const double worse = (forward_better ? backward : forward).residual_ratio[i];
      if (!(better < options.fusion.clearly_better_fraction * worse &&
            worse - better >= options.fusion.clearly_better_margin)) {
        track->state[i] = TrackState::kLost;
        track->confidence[i] = 0;
        continue;
      }
      alone = forward_better ? &forward : &backward;
    } else if (has_f || has_b) {
      // One pass only (the other lost, or no keyframe on that side): no agreement check possible.
      alone = has_f ? &forward : &backward;
    } else if (forward.origin_of[i] >= 0 && backward.origin_of[i] >= 0 &&
               options.fusion.redetect_agreement_fraction > 0 &&
               forward.residual_ratio[i] <= options.fusion.redetect_residual_ratio &&
               backward.residual_ratio[i] <= options.fusion.redetect_residual_ratio &&
               (forward.position[i] - backward.position[i]).norm() <=
                   options.fusion.redetect_agreement_fraction * segment_px) {
      // Both passes lost, yet their re-detections (too poor for either pass alone to recover on)
      // found the same place: two searches from opposite keyframes, with different templates,
      // rarely agree on a wrong place by chance (see fusion.redetect_agreement_fraction).
      const double disagreement = (forward.position[i] - backward.position[i]).norm();
      const double ratio = 0.5 * (forward.residual_ratio[i] + backward.residual_ratio[i]);
      track->position[i] = 0.5 * (forward.position[i] + backward.position[i]);
      track->angle_rad[i] =
          WrapAngle(forward.angle[i] + 0.5 * WrapAngle(backward.angle[i] - forward.angle[i]));
      track->confidence[i] = 0.5 * ResidualConfidence(ratio, options.residual.lost_ratio) *
                             (1.0 - disagreement / tolerance_px);
      track->state[i] = TrackState::kTracked;
      (*redetected)[i] = 1;
    }
    if (alone) {
      track->position[i] = alone->position[i];
      track->angle_rad[i] = alone->angle[i];
      track->confidence[i] =
          0.5 * ResidualConfidence(alone->residual_ratio[i], options.residual.lost_ratio);
      track->state[i] = TrackState::kTracked;
    }
  }
}

// Reports lost the re-detected frames (Blend's `redetected`) of frames begin..end where the point
// sits on its twin's track: both passes finding the other foot (identical shoes, the same place
// in both searches) is how agreeing re-detections went wrong on the walk (other look-alikes are
// kept out by fusion.redetect_residual_ratio). Positions are compared at full resolution, within
// fusion.agreement_fraction of the point's anchor segment.
void DropRedetectionsOnTwins(const MatchSetup& setup,
                             const std::vector<std::vector<char>>& redetected,
                             int begin,
                             int end,
                             const TemplateTrackerOptions& options,
                             PointTracks* result) {
  std::vector<std::pair<size_t, int>> dropped;  // (point, frame index), applied after all checks
  for (size_t p = 0; p < result->tracks.size(); ++p) {
    const std::optional<TrackedPoint> twin = TwinPoint(result->tracks[p].point);
    const auto q = std::find_if(result->tracks.begin(), result->tracks.end(), [&](const auto& t) {
      return twin && t.point == *twin;
    });
    if (q == result->tracks.end()) continue;
    const int twin_level = setup.levels[q - result->tracks.begin()];
    for (int i = begin; i <= end; ++i) {
      if (!redetected[p][i] || q->state[i] == TrackState::kLost) continue;
      const Eigen::Vector2d mine = FromLevel(result->tracks[p].position[i], setup.levels[p]);
      const Eigen::Vector2d theirs = FromLevel(q->position[i], twin_level);
      if ((mine - theirs).norm() <=
          options.fusion.agreement_fraction * setup.full_seeds[p][0].length)
        dropped.emplace_back(p, i);
    }
  }
  for (const auto& [p, i] : dropped) {
    result->tracks[p].state[i] = TrackState::kLost;
    result->tracks[p].confidence[i] = 0;
  }
}

}  // namespace vmocap::track_internal
