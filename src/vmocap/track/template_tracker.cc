// TrackPoints: template matching of the head, hands and feet, swept over the keyframe intervals.
#include "vmocap/track/template_tracker.h"

#include <algorithm>
#include <optional>

#include "vmocap/core/error.h"
#include "vmocap/core/parallel.h"
#include "vmocap/core/progress.h"
#include "vmocap/track/template_tracker_internal.h"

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

// TrackPoints for exactly `points`. The whole keyframe-interval sweep (chunks, pass start and
// stepping, one or two threads, frame holding, blending per chunk) is this one function, so that a
// sweep shared with the refinement can take its place.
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

  // One chunk per keyframe interval (with one keyframe: the whole range). Forward passes need no
  // old frames: they step as frames are decoded and run on across a keyframe that does not give
  // their point. A backward pass starts at the chunk's end keyframe when that gives its point, so
  // only a chunk ending in a keyframe keeps its frames: memory grows with the interval between
  // keyframes, not with the video.
  const auto seed_at = [&](size_t p, int frame) -> const Seed* {
    for (const Seed& seed : seeds[p]) {
      if (seed.frame == frame) return &seed;
    }
    return nullptr;
  };
  std::vector<int> boundaries;
  for (const Keyframe& k : keys.keyframes) boundaries.push_back(k.frame);
  const bool ends_on_keyframe = boundaries.back() == result.last_frame;
  if (!ends_on_keyframe) boundaries.push_back(result.last_frame);
  std::vector<Pass> forward(points.size(), Pass(num_frames)),
      backward(points.size(), Pass(num_frames));
  std::vector<std::optional<PointPass>> ahead(points.size());
  // The head, when tracked, tells how the body moves: lost points are carried along with it.
  const auto head_it = std::find(points.begin(), points.end(), TrackedPoint::kHead);
  const int head = head_it == points.end() ? -1 : static_cast<int>(head_it - points.begin());
  // Starts point p's pass of one direction at its keyframe `seed` (image `keyframe_gray`).
  const auto start_pass = [&](size_t p,
                              const Seed& seed,
                              const cv::Mat& keyframe_gray,
                              std::vector<std::optional<PointPass>>* running,
                              std::vector<Pass>* passes) {
    (*running)[p].emplace(
        points[p],
        CutTemplates(keyframe_gray, seed.point, seed.angle, seed.outline, options),
        seed.outline,
        seed.point,
        seed.angle,
        seed.length,
        options);
    (*passes)[p].Record(seed.frame - first, {true, seed.point, seed.angle, 0.0}, seed.frame);
  };
  ProgressReporter progress("points", num_frames);
  cv::Mat bgr;
  std::vector<cv::Mat> pyramid;
  video.Read(first, &bgr);
  DecodePyramid8(bgr, num_levels, &pyramid);
  // The current chunk's frames (pyramids), when it keeps them.
  std::vector<std::vector<cv::Mat>> gray = {pyramid};
  pyramid = {};  // the kept frame owns those buffers now
  for (size_t c = 0; c + 1 < boundaries.size() || c == 0; ++c) {
    const int chunk_begin = boundaries[c];
    const int chunk_end = c + 1 < boundaries.size() ? boundaries[c + 1] : chunk_begin;
    const bool keep_frames = c + 1 < boundaries.size() - (ends_on_keyframe ? 0 : 1);
    for (size_t p = 0; p < points.size(); ++p) {
      if (const Seed* seed = seed_at(p, chunk_begin))
        start_pass(p, *seed, gray.front()[levels[p]], &ahead, &forward);
    }
    // With a backward pass and two threads, the chunk is decoded first and the passes then run at
    // once; otherwise the forward passes step as the frames are decoded.
    const bool at_once = keep_frames && options.parallel_passes;
    const auto step_forward = [&](int f, const std::vector<cv::Mat>& frame) {
      StepPasses(frame, levels, f - first, f - first - 1, head, &ahead, &forward);
      progress.Update(f - first + 1);
    };
    for (int f = chunk_begin + 1; f <= chunk_end; ++f) {
      video.Read(f, &bgr);
      DecodePyramid8(bgr, num_levels, &pyramid);
      if (!at_once) step_forward(f, pyramid);
      if (keep_frames || f == chunk_end) {
        gray.push_back(pyramid);
        pyramid = {};  // the kept frame owns those buffers now
      }
    }
    if (keep_frames) {
      std::vector<std::optional<PointPass>> behind(points.size());
      for (size_t p = 0; p < points.size(); ++p) {
        if (const Seed* seed = seed_at(p, chunk_end))
          start_pass(p, *seed, gray.back()[levels[p]], &behind, &backward);
      }
      const auto step_backward = [&] {
        for (int f = chunk_end - 1; f >= chunk_begin; --f)
          StepPasses(
              gray[f - chunk_begin], levels, f - first, f - first + 1, head, &behind, &backward);
      };
      if (!at_once) {
        step_backward();
      } else {
        // The forward and backward passes share only the kept frames (read-only) and the
        // options: the backward ones run on a second thread, with the same result as one after
        // the other.
        RunAtOnce(
            [&] {
              for (int f = chunk_begin + 1; f <= chunk_end; ++f)
                step_forward(f, gray[f - chunk_begin]);
            },
            step_backward);
      }
    }
    std::vector<std::vector<char>> redetected(points.size(), std::vector<char>(num_frames, 0));
    for (size_t p = 0; p < points.size(); ++p) {
      Blend(forward[p],
            backward[p],
            first,
            chunk_begin - first,
            chunk_end - first,
            seeds[p][0].length,
            options,
            &result.tracks[p],
            &redetected[p]);
    }
    DropRedetectionsOnTwins(
        setup, redetected, chunk_begin - first, chunk_end - first, options, &result);
    // The chunk's end frame starts the next chunk.
    gray.erase(gray.begin(), gray.end() - 1);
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
