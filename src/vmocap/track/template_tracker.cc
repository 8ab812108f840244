// TrackPoints: template matching of the head, hands and feet, swept over the keyframe intervals.
#include "vmocap/track/template_tracker.h"

#include <algorithm>
#include <optional>

#include "vmocap/core/error.h"
#include "vmocap/core/progress.h"
#include "vmocap/track/template_tracker_internal.h"
#include "vmocap/video/keyframe_sweep.h"

namespace vmocap {
namespace {

using track_internal::Blend;
using track_internal::CutTemplates;
using track_internal::DecodePyramid8;
using track_internal::DropRedetectionsOnTwins;
using track_internal::FinishTracks;
using track_internal::MatchSetup;
using track_internal::Pass;
using track_internal::PointPass;
using track_internal::Seed;
using track_internal::StartTracks;
using track_internal::StepPasses;

// Returns `head`, `hand` or `foot`, whichever kind of point `point` is.
double ByKind(TrackedPoint point, double head, double hand, double foot) {
  switch (point) {
    case TrackedPoint::kHead:
      return head;
    case TrackedPoint::kLHand:
    case TrackedPoint::kRHand:
      return hand;
    case TrackedPoint::kLFoot:
    case TrackedPoint::kRFoot:
      return foot;
  }
  return 0;
}

// TrackPoints for exactly `points`, swept over the keyframe intervals (video/keyframe_sweep.h).
PointTracks TrackPointsAsAsked(VideoReader& video,
                               const KeysFile& keys,
                               const std::vector<TrackedPoint>& points,
                               const TemplateTrackerOptions& options,
                               const std::string& keys_path) {
  MatchSetup setup;
  PointTracks result = StartTracks(video, keys, points, options, keys_path, &setup);
  if (points.empty()) return result;
  const int first = result.first_frame, num_frames = result.num_frames();
  const std::vector<std::vector<Seed>>& seeds = setup.seeds;
  const std::vector<int>& levels = setup.levels;
  const int num_levels = setup.num_levels;

  const auto seed_at = [&](size_t p, int frame) -> const Seed* {
    for (const Seed& seed : seeds[p]) {
      if (seed.frame == frame) return &seed;
    }
    return nullptr;
  };
  // Each direction's observations over the whole range. A point's forward pass starts at each
  // keyframe that gives the point and otherwise runs on across it; a backward pass starts at an
  // interval's end keyframe when that gives its point and ends with the interval.
  std::vector<Pass> forward(points.size(), Pass(num_frames)),
      backward(points.size(), Pass(num_frames));
  std::vector<std::optional<PointPass>> ahead(points.size()), behind(points.size());
  // The head, when tracked, tells how the body moves: lost points are carried along with it.
  const auto head_it = std::find(points.begin(), points.end(), TrackedPoint::kHead);
  const int head = head_it == points.end() ? -1 : static_cast<int>(head_it - points.begin());
  const auto record_seed = [&](size_t p, const Seed& seed, std::vector<Pass>* passes) {
    (*passes)[p].Record(seed.frame - first, {true, seed.point, seed.angle, 0.0}, seed.frame);
  };
  // Starts the pass of one direction of each point seeded at keyframe `frame` (pyramid
  // `keyframe`).
  const auto start_passes = [&](int frame,
                                const std::vector<cv::Mat>& keyframe,
                                std::vector<std::optional<PointPass>>* running,
                                std::vector<Pass>* passes) {
    for (size_t p = 0; p < points.size(); ++p) {
      const Seed* seed = seed_at(p, frame);
      if (!seed) continue;
      (*running)[p].emplace(
          points[p],
          CutTemplates(keyframe[levels[p]], seed->point, seed->angle, seed->outline, options),
          seed->outline,
          seed->point,
          seed->angle,
          seed->length,
          options);
      record_seed(p, *seed, passes);
    }
  };
  // Blends the passes over frame indices [begin, end].
  const auto blend = [&](int begin, int end) {
    std::vector<std::vector<char>> redetected(points.size(), std::vector<char>(num_frames, 0));
    for (size_t p = 0; p < points.size(); ++p) {
      Blend(forward[p],
            backward[p],
            first,
            begin,
            end,
            seeds[p][0].length,
            options,
            &result.tracks[p],
            &redetected[p]);
    }
    DropRedetectionsOnTwins(setup, redetected, begin, end, options, &result);
  };

  std::vector<int> keyframes;
  for (const Keyframe& k : keys.keyframes) keyframes.push_back(k.frame);
  // Both ways between keyframes; forward only after the last one when the range goes on to the
  // video's end (one keyframe).
  const std::vector<SweepInterval> intervals =
      KeyframeIntervals(first, result.last_frame, keyframes, /*skip_adjacent=*/false);
  if (intervals.empty()) {
    // One keyframe, at the video's last frame: the range is that frame, nothing to match.
    for (size_t p = 0; p < points.size(); ++p) {
      if (const Seed* seed = seed_at(p, first)) record_seed(p, *seed, &forward);
    }
    blend(0, 0);
  } else {
    SweepPasses<std::vector<cv::Mat>> passes;
    passes.decode = [num_levels](const cv::Mat& bgr, std::vector<cv::Mat>* pyramid) {
      DecodePyramid8(bgr, num_levels, pyramid);
    };
    passes.start_forward = [&](const SweepInterval& s, const std::vector<cv::Mat>& keyframe) {
      start_passes(s.begin, keyframe, &ahead, &forward);
    };
    passes.step_forward = [&](int f, const std::vector<cv::Mat>& frame) {
      StepPasses(frame, levels, f - first, f - first - 1, head, &ahead, &forward);
    };
    passes.start_backward = [&](const SweepInterval& s, const std::vector<cv::Mat>& keyframe) {
      behind = std::vector<std::optional<PointPass>>(points.size());
      start_passes(s.end, keyframe, &behind, &backward);
    };
    passes.step_backward = [&](int f, const std::vector<cv::Mat>& frame) {
      StepPasses(frame, levels, f - first, f - first + 1, head, &behind, &backward);
    };
    passes.finish = [&](const SweepInterval& s) { blend(s.begin - first, s.end - first); };
    ProgressReporter progress("points", SweepSteps(intervals));
    SweepIntervals(video, intervals, passes, options.parallel_passes, [&](int done, int) {
      progress.Update(done);
    });
  }

  FinishTracks(setup, &result);
  return result;
}

}  // namespace

double TemplateTrackerOptions::MotionPrior::Of(TrackedPoint point) const {
  return ByKind(point, head, hand, foot);
}

double TemplateTrackerOptions::Guided::WideSearch::FractionOf(TrackedPoint point) const {
  return ByKind(point, head, hand, foot);
}

void TemplateTrackerOptions::Check() const {
  VMOCAP_CHECK(templates.match_segment_px > 0) << templates.match_segment_px;
  VMOCAP_CHECK(templates.edge_margin_px >= 0) << templates.edge_margin_px;
  VMOCAP_CHECK(templates.angle_step_deg > 0 && templates.angle_step_deg <= 90)
      << templates.angle_step_deg;
  VMOCAP_CHECK(search.radius_fraction >= 0 && search.velocity_allowance >= 0 &&
               search.min_radius_px >= 1)
      << search.radius_fraction << ", " << search.velocity_allowance << ", "
      << search.min_radius_px;
  VMOCAP_CHECK(search.angle_steps >= 0) << search.angle_steps;
  VMOCAP_CHECK(search.lost_growth_fraction >= 0 && search.lost_max_fraction >= 0)
      << search.lost_growth_fraction << ", " << search.lost_max_fraction;
  VMOCAP_CHECK(motion_prior.head >= 0 && motion_prior.hand >= 0 && motion_prior.foot >= 0)
      << motion_prior.head << ", " << motion_prior.hand << ", " << motion_prior.foot;
  VMOCAP_CHECK(residual.texture_shift_fraction > 0) << residual.texture_shift_fraction;
  VMOCAP_CHECK(residual.recover_ratio > 0 && residual.recover_ratio <= residual.lost_ratio)
      << residual.recover_ratio << " vs " << residual.lost_ratio;
  VMOCAP_CHECK(fusion.agreement_fraction > 0) << fusion.agreement_fraction;
  VMOCAP_CHECK(fusion.clearly_better_fraction >= 0 && fusion.clearly_better_fraction <= 1)
      << fusion.clearly_better_fraction;
  VMOCAP_CHECK(fusion.clearly_better_margin >= 0) << fusion.clearly_better_margin;
  VMOCAP_CHECK(fusion.redetect_residual_ratio > 0 &&
               fusion.redetect_residual_ratio <= residual.lost_ratio)
      << fusion.redetect_residual_ratio << " vs " << residual.lost_ratio;
  VMOCAP_CHECK(fusion.redetect_agreement_fraction >= 0 &&
               fusion.redetect_agreement_fraction <= fusion.agreement_fraction)
      << fusion.redetect_agreement_fraction << " vs " << fusion.agreement_fraction;
  VMOCAP_CHECK(refresh.update_residual_ratio > 0) << refresh.update_residual_ratio;
  VMOCAP_CHECK(guided.search_fraction >= 0 && guided.motion_prior >= 0 &&
               guided.min_visible_fraction >= 0 && guided.min_visible_fraction <= 1)
      << guided.search_fraction << ", " << guided.motion_prior << ", "
      << guided.min_visible_fraction;
  VMOCAP_CHECK(guided.lost_residual_ratio > 0 &&
               guided.update_residual_ratio <= guided.lost_residual_ratio)
      << guided.lost_residual_ratio << ", " << guided.update_residual_ratio;
  VMOCAP_CHECK(guided.wide.head >= 0 && guided.wide.hand >= 0 && guided.wide.foot >= 0 &&
               guided.wide.lost_residual_ratio >= 0 &&
               guided.wide.lost_residual_ratio <= guided.lost_residual_ratio)
      << guided.wide.head << ", " << guided.wide.hand << ", " << guided.wide.foot << ", "
      << guided.wide.lost_residual_ratio;
}

PointTracks TrackPoints(VideoReader& video,
                        const KeysFile& keys,
                        const std::vector<TrackedPoint>& points,
                        const TemplateTrackerOptions& options,
                        const std::string& keys_path) {
  options.Check();
  // The head's track carries lost points along with the body: track it even when not asked for (a
  // subset of points then gets the same tracks as the full set), unless the keys cannot give it.
  const auto has = [](const std::vector<TrackedPoint>& list, TrackedPoint point) {
    return std::find(list.begin(), list.end(), point) != list.end();
  };
  if (!points.empty() && !has(points, TrackedPoint::kHead) &&
      has(DefaultPoints(keys), TrackedPoint::kHead)) {
    std::vector<TrackedPoint> with_head = {TrackedPoint::kHead};
    with_head.insert(with_head.end(), points.begin(), points.end());
    std::optional<PointTracks> tracks;
    try {
      tracks = TrackPointsAsAsked(video, keys, with_head, options, keys_path);
    } catch (const InputError&) {
      // The head's template is unusable (e.g. mostly outside the image): the keys are checked
      // before any frame is decoded, so tracking without it below costs nothing extra and reports
      // the asked points' own errors.
    }
    if (tracks) {
      tracks->tracks.erase(tracks->tracks.begin());
      return *std::move(tracks);
    }
  }
  return TrackPointsAsAsked(video, keys, points, options, keys_path);
}

}  // namespace vmocap
