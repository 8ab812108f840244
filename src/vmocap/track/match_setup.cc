// A tracking run's set-up and finish: keyframe seeds, match levels, frame pyramids, filled tracks.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "vmocap/core/angles.h"
#include "vmocap/core/error.h"
#include "vmocap/core/gaps.h"
#include "vmocap/image/gray.h"
#include "vmocap/track/template_tracker_internal.h"

namespace vmocap::track_internal {
namespace {

// The shortest anchor segment matched, pixels (at the match level): shorter outlines hold too few
// pixels to locate.
constexpr double kMinSegmentPx = 4.0;

// Matching runs on a level of a 2x2 box-average pyramid (level l+1's pixel i averages pixels 2i and
// 2i+1 of level l, as in image/pyramid.h), chosen per point so that its anchor segment stays at
// least templates.match_segment_px long there: cost grows with the square of a part's size in
// pixels, while locating it needs only a dozen or so pixels of it.
int MatchLevel(double length_px, const TemplateTrackerOptions& options) {
  int level = 0;
  while (level < 4 && length_px / (1 << (level + 1)) >= options.templates.match_segment_px) ++level;
  return level;
}

// `seed` as seen at `level`: its position and length scaled, its outline rebuilt for that length.
Seed SeedAtLevel(const Seed& seed,
                 TrackedPoint point,
                 int level,
                 const TemplateTrackerOptions& options) {
  Seed out = seed;
  out.point = ToLevel(seed.point, level);
  out.length = std::max(seed.length / (1 << level), kMinSegmentPx);
  out.outline = OutlineOf(point, out.length, options);
  return out;
}

// Below this share of its outline inside the image a keyframe's template cannot be matched.
constexpr double kMinInsideShare = 0.5;

// The seeds of `point`: one per keyframe that gives both anchor landmarks. Throws InputError when
// none does, or when a keyframe's outline is mostly outside the image.
std::vector<Seed> SeedsOf(TrackedPoint point,
                          const KeysFile& keys,
                          int width,
                          int height,
                          const TemplateTrackerOptions& options,
                          const std::string& keys_path) {
  const PointAnchor anchor = AnchorOf(point);
  std::vector<Seed> seeds;
  for (size_t k = 0; k < keys.keyframes.size(); ++k) {
    const Landmarks2d& joints = keys.keyframes[k].joints;
    const auto position = AnchorPosition(point, joints);
    if (!position) continue;
    const Eigen::Vector2d axis = *joints[Index(anchor.to)] - *joints[Index(anchor.from)];
    // A segment keyed shorter than 4 px (a slip of the mouse) still gets a matchable outline.
    const double length = std::max(axis.norm(), kMinSegmentPx);
    Seed seed{keys.keyframes[k].frame,
              *position,
              axis.norm() > 0 ? std::atan2(axis.y(), axis.x()) : 0.0,
              length,
              OutlineOf(point, length, options)};
    // Share of the outline inside the image (sampled on a pixel grid).
    const int extent = static_cast<int>(std::ceil(seed.outline.Extent()));
    const double c = std::cos(seed.angle), s = std::sin(seed.angle);
    int total = 0, inside = 0;
    for (int y = -extent; y <= extent; ++y) {
      for (int x = -extent; x <= extent; ++x) {
        const Eigen::Vector2d part(c * x + s * y, -s * x + c * y);
        if (!seed.outline.Contains(part)) continue;
        ++total;
        const Eigen::Vector2d p = *position + Eigen::Vector2d(x, y);
        inside += p.x() >= 0 && p.y() >= 0 && p.x() <= width - 1 && p.y() <= height - 1;
      }
    }
    if (inside < kMinInsideShare * total) {
      char where[96];
      std::snprintf(where, sizeof(where), "(%.1f, %.1f)", position->x(), position->y());
      throw InputError(keys_path,
                       "keyframes[" + std::to_string(k) + "].joints." + LandmarkName(anchor.from),
                       "the template of " + TrackedPointName(point) + " around " + where +
                           " falls mostly outside the " + std::to_string(width) + "x" +
                           std::to_string(height) + " image (expected at least half of it inside)");
    }
    seeds.push_back(seed);
  }
  if (seeds.empty()) {
    throw InputError(keys_path,
                     "keyframes[*].joints",
                     "no keyframe gives both " + LandmarkName(anchor.from) + " and " +
                         LandmarkName(anchor.to) + ", which tracking " + TrackedPointName(point) +
                         " needs (expected them in at least one keyframe, or drop the point / "
                         "exclude " +
                         PartName(PartOf(point)) + ")");
  }
  return seeds;
}

// Fills lost frames' positions and angles by linear interpolation between the nearest measured
// frames (held constant beyond the first and last; a track lost throughout is left as it is).
void InterpolateLost(PointTrack* track) {
  struct Sample {
    Eigen::Vector2d position;
    double angle;
  };
  std::vector<std::optional<Sample>> samples(track->state.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    if (track->state[i] != TrackState::kLost)
      samples[i] = Sample{track->position[i], track->angle_rad[i]};
  }
  const std::vector<std::optional<Sample>> filled =
      FillGaps(samples, [](const Sample& a, const Sample& b, double w) {
        return Sample{(1 - w) * a.position + w * b.position,
                      WrapAngle(a.angle + w * WrapAngle(b.angle - a.angle))};
      });
  for (size_t i = 0; i < filled.size(); ++i) {
    if (!filled[i]) continue;
    track->position[i] = filled[i]->position;
    track->angle_rad[i] = filled[i]->angle;
  }
}

}  // namespace

Eigen::Vector2d FromLevel(const Eigen::Vector2d& p, int level) {
  const double scale = 1 << level;
  return scale * p + Eigen::Vector2d::Constant(0.5 * (scale - 1));
}

Eigen::Vector2d ToLevel(const Eigen::Vector2d& p, int level) {
  const double scale = 1 << level;
  return (p - Eigen::Vector2d::Constant(0.5 * (scale - 1))) / scale;
}

void DecodePyramid8(const cv::Mat& bgr, int levels, std::vector<cv::Mat>* pyramid) {
  pyramid->resize(levels);
  ToGray8(bgr, &(*pyramid)[0]);
  for (int l = 1; l < levels; ++l) {
    const cv::Mat& fine = (*pyramid)[l - 1];
    const cv::Mat even = fine(cv::Rect(0, 0, fine.cols & ~1, fine.rows & ~1));
    cv::resize(even, (*pyramid)[l], cv::Size(even.cols / 2, even.rows / 2), 0, 0, cv::INTER_AREA);
  }
}

PointTracks StartTracks(const VideoReader& video,
                        const KeysFile& keys,
                        const std::vector<TrackedPoint>& points,
                        const TemplateTrackerOptions& options,
                        const std::string& keys_path,
                        MatchSetup* setup) {
  VMOCAP_CHECK(!keys.keyframes.empty());
  CheckKeysForVideo(keys, video.num_frames(), video.width(), video.height(), keys_path);
  PointTracks result;
  result.first_frame = keys.keyframes.front().frame;
  result.last_frame =
      keys.keyframes.size() > 1 ? keys.keyframes.back().frame : video.num_frames() - 1;
  // Validate every point against the keys before decoding anything.
  for (TrackedPoint point : points) {
    setup->full_seeds.push_back(
        SeedsOf(point, keys, video.width(), video.height(), options, keys_path));
  }
  setup->seeds.resize(points.size());
  for (size_t p = 0; p < points.size(); ++p) {
    const std::vector<Seed>& full = setup->full_seeds[p];
    double shortest = full[0].length;
    for (const Seed& seed : full) shortest = std::min(shortest, seed.length);
    setup->levels.push_back(MatchLevel(shortest, options));
    setup->num_levels = std::max(setup->num_levels, setup->levels.back() + 1);
    for (const Seed& seed : full)
      setup->seeds[p].push_back(SeedAtLevel(seed, points[p], setup->levels.back(), options));

    PointTrack track;
    track.point = points[p];
    track.template_size = 2 * TemplateHalf(full[0].outline) + 1;
    track.position.assign(result.num_frames(), Eigen::Vector2d::Zero());
    track.angle_rad.assign(result.num_frames(), 0.0);
    track.confidence.assign(result.num_frames(), 0.0);
    track.state.assign(result.num_frames(), TrackState::kLost);
    result.tracks.push_back(std::move(track));
  }
  return result;
}

void FinishTracks(const MatchSetup& setup, PointTracks* result) {
  for (size_t p = 0; p < result->tracks.size(); ++p) {
    PointTrack& track = result->tracks[p];
    for (size_t i = 0; i < track.position.size(); ++i) {
      if (track.state[i] != TrackState::kLost)
        track.position[i] = FromLevel(track.position[i], setup.levels[p]);
    }
    for (const Seed& seed : setup.full_seeds[p]) {
      const int i = seed.frame - result->first_frame;
      if (i < 0 || i >= result->num_frames()) continue;
      track.position[i] = seed.point;
      track.angle_rad[i] = seed.angle;
      track.confidence[i] = 1.0;
      track.state[i] = TrackState::kKeyframe;
    }
    InterpolateLost(&track);
  }
}

}  // namespace vmocap::track_internal
