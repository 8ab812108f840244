// TrackPointsAlongGuide: each frame matched near where a fitted body model puts the point.
#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "vmocap/core/progress.h"
#include "vmocap/track/template_tracker.h"
#include "vmocap/track/template_tracker_internal.h"

namespace vmocap {
namespace {

using track_internal::CutTemplates;
using track_internal::DecodePyramid8;
using track_internal::FinishTracks;
using track_internal::Locate;
using track_internal::Located;
using track_internal::MatchSetup;
using track_internal::ResidualConfidence;
using track_internal::Seed;
using track_internal::StartTracks;
using track_internal::TemplateSet;
using track_internal::ToLevel;

}  // namespace

PointTracks TrackPointsAlongGuide(VideoReader& video,
                                  const KeysFile& keys,
                                  const std::vector<TrackedPoint>& points,
                                  const PointGuideFunction& guide,
                                  const TemplateTrackerOptions& options,
                                  const std::string& keys_path) {
  options.Check();
  MatchSetup setup;
  PointTracks result = StartTracks(video, keys, points, options, keys_path, &setup);
  if (points.empty()) return result;
  const std::vector<std::vector<Seed>>& seeds = setup.seeds;
  const std::vector<int>& levels = setup.levels;
  // Every seed's templates, cut from its keyframe image up front (each keyframe decoded once).
  std::vector<std::vector<TemplateSet>> templates(points.size());
  cv::Mat bgr;
  std::vector<cv::Mat> pyramid;
  for (const Keyframe& keyframe : keys.keyframes) {
    bool decoded = false;
    for (size_t p = 0; p < points.size(); ++p) {
      for (const Seed& seed : seeds[p]) {
        if (seed.frame != keyframe.frame) continue;
        if (!decoded) {
          video.Read(keyframe.frame, &bgr);
          DecodePyramid8(bgr, setup.num_levels, &pyramid);
          decoded = true;
        }
        templates[p].push_back(
            CutTemplates(pyramid[levels[p]], seed.point, seed.angle, seed.outline, options));
      }
    }
  }
  std::vector<int> radius, wide_radius;  // per point, level pixels
  for (size_t p = 0; p < points.size(); ++p) {
    const double length = seeds[p][0].length;
    radius.push_back(
        std::max(options.search.min_radius_px,
                 static_cast<int>(std::ceil(options.guided.search_fraction * length))));
    wide_radius.push_back(
        static_cast<int>(std::ceil(options.guided.wide.FractionOf(points[p]) * length)));
  }
  // The last good match's templates: a hand or foot turns away from its keyframe look between
  // keyframes; the guide bounds the drift that following it frame to frame would otherwise bring.
  std::vector<std::optional<TemplateSet>> recent(points.size());
  ProgressReporter progress("points", result.num_frames());
  for (int f = result.first_frame; f <= result.last_frame; ++f) {
    video.Read(f, &bgr);
    DecodePyramid8(bgr, setup.num_levels, &pyramid);
    const int i = f - result.first_frame;
    for (size_t p = 0; p < points.size(); ++p) {
      const PointGuide where = guide(points[p], f);
      if (where.visible_fraction < options.guided.min_visible_fraction) continue;  // covered
      // Templates: the keyframes' on either side of f that give the point (one when f is beyond
      // them) and the last good match's. Centres: the guide's and its alternative.
      size_t after = 0;
      while (after < seeds[p].size() && seeds[p][after].frame < f) ++after;
      const size_t before = after == 0 ? 0 : after - 1;
      after = std::min(after, seeds[p].size() - 1);
      std::vector<const TemplateSet*> sets = {&templates[p][before]};
      if (after != before) sets.push_back(&templates[p][after]);
      if (recent[p]) sets.push_back(&*recent[p]);
      std::vector<std::pair<Eigen::Vector2d, double>> centres = {
          {ToLevel(where.position, levels[p]), where.angle_rad}};
      if (where.alternative_position) {
        centres.emplace_back(ToLevel(*where.alternative_position, levels[p]),
                             where.alternative_angle_rad);
      }
      const cv::Mat& gray = pyramid[levels[p]];
      // The best match of every template around every centre within `search_radius`.
      const auto best_within = [&](int search_radius) {
        Located best;
        for (const TemplateSet* set : sets) {
          for (const auto& [centre, angle] : centres) {
            const Located found = Locate(gray,
                                         *set,
                                         centre,
                                         angle,
                                         search_radius,
                                         options.search.angle_steps,
                                         options.guided.motion_prior);
            if (found.inside && found.residual_ratio < best.residual_ratio) best = found;
          }
        }
        return best;
      };
      const auto usable = [&](const Located& found, double max_ratio) {
        return found.inside && found.residual_ratio <= max_ratio;
      };
      Located best = best_within(radius[p]);
      if (!usable(best, options.guided.lost_residual_ratio) && wide_radius[p] > radius[p]) {
        const Located wide = best_within(wide_radius[p]);
        if (usable(wide, options.guided.wide.lost_residual_ratio)) best = wide;
      }
      if (!usable(best, options.guided.lost_residual_ratio)) {
        recent[p].reset();
        continue;
      }
      if (best.residual_ratio <= options.guided.update_residual_ratio) {
        recent[p] = CutTemplates(gray, best.point, best.angle, seeds[p][0].outline, options);
        // With its own texture, not the keyframe's: a part turned away has another texture
        // (docs/experiments/matching.md#M16).
      }
      PointTrack& track = result.tracks[p];
      track.position[i] = best.point;
      track.angle_rad[i] = best.angle;
      track.confidence[i] =
          ResidualConfidence(best.residual_ratio, options.guided.lost_residual_ratio);
      track.state[i] = TrackState::kTracked;
    }
    progress.Update(i + 1);
  }
  FinishTracks(setup, &result);
  return result;
}

}  // namespace vmocap
