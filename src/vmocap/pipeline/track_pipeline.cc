#include "vmocap/pipeline/track_pipeline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "vmocap/core/error.h"
#include "vmocap/refine/refine_trajectory.h"
#include "vmocap/render/rasterizer.h"
#include "vmocap/trajectory/interpolation.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

// The template tracks as IK targets: lost samples become gaps.
TrackedTarget TargetFromTrack(const PointTracks& tracks, const PointTrack& track) {
  const PointAnchor anchor = AnchorOf(track.point);
  TrackedTarget target{anchor.from, anchor.to, anchor.fraction, tracks.first_frame, {}, {}};
  for (size_t i = 0; i < track.position.size(); ++i) {
    if (track.state[i] == TrackState::kLost) {
      target.pixel.push_back(std::nullopt);
      target.angle_rad.push_back(std::nullopt);
    } else {
      target.pixel.push_back(track.position[i]);
      target.angle_rad.push_back(track.angle_rad[i]);
    }
  }
  return target;
}

// Splits tracks into the head target and the limb-end targets of template-ik.
void TargetsFromTracks(const PointTracks& tracks,
                       std::optional<TrackedTarget>* head,
                       std::vector<TrackedTarget>* limb_ends) {
  head->reset();
  limb_ends->clear();
  for (const PointTrack& track : tracks.tracks) {
    if (track.point == TrackedPoint::kHead) {
      *head = TargetFromTrack(tracks, track);
    } else {
      limb_ends->push_back(TargetFromTrack(tracks, track));
    }
  }
}

// Where `trajectory` puts each of `points` in every frame: the anchor and the segment's angle from
// the projected landmarks, and the share of the part's pixels that the other parts leave
// uncovered (the part rasterised alone against the whole model).
std::vector<std::array<PointGuide, kNumTrackedPoints>> GuidesFromTrajectory(
    const BodyModel& model,
    const PinholeCamera& camera,
    const Trajectory& trajectory,
    const std::vector<TrackedPoint>& points) {
  std::vector<std::array<PointGuide, kNumTrackedPoints>> guides(trajectory.poses.size());
  BodyKinematics k;
  Rasterizer rasterizer;
  PartRaster whole, alone;
  // Pixels per part id of `raster` (only its bounds hold parts).
  const auto count = [](const PartRaster& raster) {
    std::array<int, kNumParts> n{};
    for (int y = raster.bounds.y; y < raster.bounds.y + raster.bounds.height; ++y) {
      const signed char* row = raster.part.ptr<signed char>(y);
      for (int x = raster.bounds.x; x < raster.bounds.x + raster.bounds.width; ++x)
        if (row[x] >= 0) ++n[row[x]];
    }
    return n;
  };
  for (size_t i = 0; i < trajectory.poses.size(); ++i) {
    ForwardKinematics(model, trajectory.poses[i], &k);
    std::array<Eigen::Vector2d, kNumLandmarks> pixels;
    const Landmarks3d p = LandmarkPositions(model, k);
    for (int l = 0; l < kNumLandmarks; ++l) pixels[l] = camera.Project(p[l]);
    rasterizer.Render(model, k, camera, &whole);
    const std::array<int, kNumParts> visible = count(whole);
    for (TrackedPoint point : points) {
      PointGuide& guide = guides[i][static_cast<int>(point)];
      guide.position = AnchorPosition(point, pixels);
      guide.angle_rad = AnchorAngle(point, pixels);
      const Part part = PartOf(point);
      rasterizer.Render(model, k, camera, &alone, 1u << Index(part));
      const int total = count(alone)[Index(part)];
      guide.visible_fraction = total > 0 ? double(visible[Index(part)]) / total : 0.0;
    }
  }
  return guides;
}

// The largest width or height (pixels) of the fitted body's landmarks over all keyframes.
double LargestKeyframeExtentPx(const KeyframeFit& fit) {
  double extent = 0;
  for (const FittedKeyframe& kf : fit.keyframes) {
    Eigen::Vector2d low = kf.pixel[0], high = kf.pixel[0];
    for (const Eigen::Vector2d& p : kf.pixel) low = low.cwiseMin(p), high = high.cwiseMax(p);
    extent = std::max(extent, (high - low).maxCoeff());
  }
  return extent;
}

}  // namespace

InitialTrajectoryKind ParseInitialTrajectory(const std::string& name, const std::string& place) {
  if (name == "linear") return InitialTrajectoryKind::kLinear;
  if (name == "template-ik") return InitialTrajectoryKind::kTemplateIk;
  throw InputError("command line", place, "expected linear or template-ik, got \"" + name + "\"");
}

void UseThreads(int threads, TrackOptions* options) {
  VMOCAP_CHECK(threads >= 1 && threads <= kMaxTrackThreads) << threads;
  options->tracker.parallel_passes = threads > 1;
  options->refinement.parallel_passes = threads > 1;
}

MotionMode ParseMotionMode(const std::string& name, const std::string& place) {
  if (name == "planar") return MotionMode::kPlanar;
  if (name == "3d") return MotionMode::k3d;
  throw InputError("command line", place, "expected planar or 3d, got \"" + name + "\"");
}

MotionFile MotionFromTrajectory(const BodyModel& model,
                                const PinholeCamera& camera,
                                const Trajectory& trajectory,
                                const std::string& video_name,
                                double fps,
                                const std::vector<double>& residual,
                                const std::vector<double>& confidence) {
  const size_t n = trajectory.poses.size();
  VMOCAP_CHECK(residual.empty() || residual.size() == n) << residual.size() << " vs " << n;
  VMOCAP_CHECK(confidence.empty() || confidence.size() == n) << confidence.size() << " vs " << n;
  MotionFile motion;
  motion.video = video_name;
  motion.width = camera.width;
  motion.height = camera.height;
  motion.fps = fps;
  BodyKinematics k;
  Rasterizer rasterizer;
  PartRaster raster;
  for (size_t i = 0; i < n; ++i) {
    ForwardKinematics(model, trajectory.poses[i], &k);
    MotionFrame frame;
    frame.frame = trajectory.first_frame + static_cast<int>(i);
    const Landmarks3d p = LandmarkPositions(model, k);
    for (int l = 0; l < kNumLandmarks; ++l) frame.joints[l] = camera.Project(p[l]);
    frame.joints3d = p;
    // The model's own view of what the camera sees: a landmark it hides behind another part (the
    // far arm of a side view) or puts outside the image is a guess, not a measurement.
    rasterizer.Render(model, k, camera, &raster);
    frame.visible = LandmarkVisibility(model, k, camera, raster);
    if (!residual.empty()) frame.residual = residual[i];
    if (!confidence.empty()) frame.confidence = confidence[i];
    motion.frames.push_back(frame);
  }
  return motion;
}

RefinementPyramid RefinementLevels(double body_px,
                                   double coarsest_body_px,
                                   double finest_body_px,
                                   int min_levels,
                                   int min_finest_level) {
  VMOCAP_CHECK(coarsest_body_px > 0 && finest_body_px > 0 && min_levels >= 1 &&
               min_finest_level >= 0 && min_finest_level < kMaxPyramidLevels)
      << coarsest_body_px << ", " << finest_body_px << ", " << min_levels << ", "
      << min_finest_level;
  RefinementPyramid pyramid;
  pyramid.finest_level = min_finest_level;
  while (pyramid.finest_level + 1 < kMaxPyramidLevels &&
         body_px >= finest_body_px * (1 << (pyramid.finest_level + 1)))
    ++pyramid.finest_level;
  int levels = 1;
  while (levels < kMaxPyramidLevels && body_px > coarsest_body_px * (1 << (levels - 1))) ++levels;
  pyramid.levels = std::min(kMaxPyramidLevels, std::max(levels, pyramid.finest_level + min_levels));
  return pyramid;
}

TrackResult RunTrack(const std::filesystem::path& video_path,
                     const KeysFile& keys,
                     const std::string& keys_path,
                     const TrackOptions& options,
                     const TrackProgress& progress) {
  auto report = [&](const std::string& stage, int done, int total) {
    if (progress) progress(stage, done, total);
  };
  VideoReader video(video_path);
  CheckKeyframesInVideo(keys, video.num_frames(), keys_path);
  const PinholeCamera camera = CameraFor(keys, video.width(), video.height());

  report("fit", 0, 1);
  KeyframeFitOptions fit_options = options.fit;
  // 3D motion starts from keyframes fitted in 3D; planar motion from the paper's planar fit (3D
  // keyframes under planar tracking: bench paper walk template-ik + refine 1.14 -> 1.53 px).
  if (options.mode == MotionMode::k3d) fit_options.out_of_plane_above_px = 0;
  KeyframeFit fit = FitKeyframes(keys, camera, keys_path, fit_options);
  report("fit", 1, 1);
  const BodyModel model(fit.dimensions);
  // One keyframe: track forward from it to the end of the video.
  const int last_frame =
      keys.keyframes.size() == 1 ? video.num_frames() - 1 : keys.keyframes.back().frame;

  // The limbs that follow their twin (TwinFollowers) in the last template-ik trajectory made.
  std::vector<std::vector<Part>> twin_followers;
  const auto template_ik = [&](const std::optional<TrackedTarget>& head,
                               const std::vector<TrackedTarget>& limb_ends) {
    TemplateIkOptions ik_options;
    ik_options.mode = options.mode;
    return TemplateIkTrajectory(model,
                                camera,
                                fit.keyframes,
                                last_frame,
                                head,
                                limb_ends,
                                keys.exclude,
                                ik_options,
                                &twin_followers);
  };
  // Template matching again along the refined model (TrackOptions::retrack): only when the video's
  // points were tracked, and then the refinement runs twice.
  const bool retrack = options.refine && options.retrack &&
                       options.init == InitialTrajectoryKind::kTemplateIk && !options.given_tracks;
  const int refine_passes = retrack ? 2 : 1;
  // 3D motion is refined with every rotation free from the start. Tried and not kept (template-ik
  // + refine --mode 3d, start and end keys, mean px; jumping jacks / builtin:wave / CMU 131_01 walk
  // / bench paper's walk, far arm excluded / shelf): as is 8.55 / 3.37 / 13.74 / 3.43 / 4.62;
  // each refinement run first with planar DOFs and then in 3D from that 5.47 / 6.88 / 14.48 / 2.41
  // / 3.62 (a planar step cannot undo the wave's 3D-interpolated arm turned out of the plane: the
  // planar pass alone puts its wrist 48-96 px off); the 3D run started from the planar pipeline's
  // final tracks 8.91 / 1.80 / 13.72 / 1.94 / 5.39; both 6.27 / 6.45 / 15.06 / 2.73 / 4.18. The
  // jacks' 3D medians are 1.0-1.3 px against planar's 2.74: the legs follow (ankles 3-5 px), the
  // fast arms are lost out of the plane (elbows 10-17 px). Holding the out-of-plane rotations
  // (about the camera's x and y) to the initial trajectory 10 / 100 / 1000 times as hard as the
  // in-plane one gave 7.87 / 8.17 / 9.11, 3.43 / 3.27 / 3.52, 14.34 / 13.40 / 15.33, 2.23 / 2.22 /
  // 3.37 and 4.33 / 4.02 / 4.02, but at 100 the real dribble's and balance's mean residuals went
  // 15.71 -> 18.23 and 12.00 -> 16.26: real limbs do turn out of the plane.
  DofMask mask = options.mode == MotionMode::kPlanar ? DofMask::Planar() : DofMask::Full3d();
  for (Part part : keys.exclude) mask.Freeze(part);
  std::vector<int> keyframe_frames;
  for (const FittedKeyframe& kf : fit.keyframes) keyframe_frames.push_back(kf.frame);
  RefineOptions refinement = options.refinement;
  // The refinement's reach is a few pixels on its coarsest level, so the pyramid deepens with the
  // body's size in the image (the 640x480 clips' 145-310 px bodies keep 4 levels). Rendered at
  // 1920x1440, template-ik + refine with 4 / 5 / 6 levels: the shelf reach (an 870 px body)
  // 15.1 / 9.2 / 7.9 px mean, the walk (436 px, the far arm excluded) 2.65 / 3.11 px; the walk's
  // legs move less per frame than the reaching arm. A body at most 64 px tall on the coarsest level
  // gives the walk 4 levels and the shelf 5.
  //
  // Below the finest level a large body gains nothing: rendered at 1920x1440, template-ik + refine
  // stopping at level 0 / 1 / 2 (pyramid 5 levels): the shelf reach (870 px) 9.16 / 7.51 / 7.27 px
  // mean, 21.3 / 9.6 / 6.7 s, 701 / 458 / 397 MB peak; the walk (436 px, 4 / 5 / 5 levels, the far
  // arm excluded) 2.65 / 3.00 / 4.14 px. A body at least 400 px tall on the finest level gives the
  // shelf level 1 and the walk level 0.
  const RefinementPyramid pyramid =
      RefinementLevels(LargestKeyframeExtentPx(fit),
                       options.coarsest_level_body_px,
                       options.finest_level_body_px,
                       std::max(1, refinement.pyramid.levels - refinement.pyramid.finest_level),
                       refinement.pyramid.finest_level);
  refinement.pyramid.levels = pyramid.levels;
  refinement.pyramid.finest_level = pyramid.finest_level;
  // A linear trajectory's motion says nothing of the limbs' swing: predict each step from the
  // tracked motion instead (bench paper, walk linear + refine: 5.59 -> 1.72 px mean).
  if (options.init == InitialTrajectoryKind::kLinear) refinement.constant_velocity_weight = 1.0;
  // Refinement `pass` (0-based) of refine_passes: progress runs once through "refine" over all.
  const auto refine = [&](const Trajectory& start,
                          int pass,
                          std::vector<double>* residual,
                          std::vector<double>* confidence) {
    RefinedTrajectory result = RefineTrajectory(
        video, model, camera, mask, start, keyframe_frames, refinement, [&](int done, int total) {
          report("refine", pass * total + done, refine_passes * total);
        });
    // The refinement hardly sees a far limb behind its twin; it follows the twin's refinement
    // (bench paper, shelf template-ik + refine: 4.56 -> 2.49 px mean, the far leg 8.9 / 17.4 / 21.9
    // -> 2.0 / 4.5 / 0.3 px at knee / ankle / toe).
    FollowTwinsAfterRefinement(fit.keyframes, twin_followers, start, &result.trajectory);
    *residual = std::move(result.residual);
    *confidence = std::move(result.confidence);
    return std::move(result.trajectory);
  };

  Trajectory initial;
  std::optional<PointTracks> tracks;
  std::vector<TrackedPoint> points;
  std::optional<TrackedTarget> head;
  std::vector<TrackedTarget> limb_ends;
  if (options.init == InitialTrajectoryKind::kLinear) {
    initial = InterpolateKeyframes(fit.keyframes, last_frame);
  } else {
    report("track", 0, 1);
    // Points hidden in every keyframe (e.g. the far hand in a side view) have no template: their
    // limbs keep the interpolated pose.
    for (TrackedPoint point : DefaultPoints(keys)) {
      for (const Keyframe& kf : keys.keyframes) {
        if (AnchorPosition(point, kf.joints)) {
          points.push_back(point);
          break;
        }
      }
    }
    if (options.given_tracks) {
      const int first_frame = keys.keyframes.front().frame;
      for (TrackedPoint point : points) {
        const PointAnchor anchor = AnchorOf(point);
        TrackedTarget target{anchor.from, anchor.to, anchor.fraction, first_frame, {}, {}};
        for (int f = first_frame; f <= last_frame; ++f) {
          const std::optional<GivenTrackSample> sample = options.given_tracks(point, f);
          target.pixel.push_back(sample ? std::optional(sample->position) : std::nullopt);
          target.angle_rad.push_back(sample ? std::optional(sample->angle_rad) : std::nullopt);
        }
        (point == TrackedPoint::kHead ? head.emplace() : limb_ends.emplace_back()) =
            std::move(target);
      }
    } else {
      // Before a re-tracking along the refined model, the tracks only start the first refinement,
      // which a wrong re-detection (a foot found on the other) pulls off further than a gap does:
      // bench paper, walk template-ik + refine 1.14 px without agreeing re-detections, 1.49-1.99
      // with them (re-detection ratios 0.8-0.9, agreement 0.05-0.25 L); the model-guided matching
      // re-detects instead.
      TemplateTrackerOptions first_tracker = options.tracker;
      if (retrack) first_tracker.redetect_agreement_fraction = 0;
      tracks = TrackPoints(video, keys, points, first_tracker, keys_path);
      TargetsFromTracks(*tracks, &head, &limb_ends);
    }
    report("track", 1, 1);
    initial = template_ik(head, limb_ends);
  }
  report("initial", 1, 1);

  std::vector<double> residual, confidence;
  bool refined = false;
  if (options.refine) {
    initial = refine(initial, 0, &residual, &confidence);
    refined = true;
    if (retrack) {
      // The refined model knows where each point is and what covers it; matching along it replaces
      // the appearance-only tracks (which lose a turning hand and cannot tell hidden from changed).
      // Where the appearance-only tracker had the point is worth a look too: the refined model may
      // be off where the start was poor.
      const PointTracks appearance = std::move(*tracks);
      const auto match_along = [&](const Trajectory& refined_trajectory) {
        auto guides = GuidesFromTrajectory(model, camera, refined_trajectory, points);
        for (const PointTrack& track : appearance.tracks) {
          for (size_t i = 0; i < track.state.size(); ++i) {
            if (track.state[i] != TrackState::kTracked) continue;
            PointGuide& g = guides[appearance.first_frame + i - refined_trajectory.first_frame]
                                  [static_cast<int>(track.point)];
            g.alternative_position = track.position[i];
            g.alternative_angle_rad = track.angle_rad[i];
          }
        }
        const PointGuideFunction guide = [&](TrackedPoint point, int frame) {
          return guides.at(frame - refined_trajectory.first_frame)[static_cast<int>(point)];
        };
        return TrackPointsAlongGuide(video, keys, points, guide, options.tracker, keys_path);
      };
      report("retrack", 0, 1);
      tracks = match_along(initial);
      TargetsFromTracks(*tracks, &head, &limb_ends);
      report("retrack", 1, 1);
      initial = refine(template_ik(head, limb_ends), 1, &residual, &confidence);
      // The tracks reported are matched along the final model: the first refinement can be far off
      // where its start was (a 1920x1440 shelf reach's hand 300-470 px off for 15 frames, matched
      // there to look-alikes, 84.5 px mean where tracked, while the second refinement found the
      // hand: 4.59 px along it). At 640x480 (`vmocap points --truth`, mean px where tracked /
      // wrongly lost / lost where hidden): walk 1.17 / 3.7% / 66.7% -> 1.15 / 4.3% / 100%, bench
      // paper's walk 1.14 / 4.1% -> 1.17 / 4.3%, jumping jacks 2.83 -> 2.81 / 28.2%, shelf 1.24 /
      // 0% either way. Refining once or twice more from the tracks along the last refinement did
      // not converge to anything better (bench paper template-ik + refine, mean px; shelf 2.40 ->
      // 2.39 / 2.37, walk 0.81 -> 0.83 / 0.78, jumping jacks 9.07 -> 10.46 / 9.64, the 1920x1440
      // shelf reach 7.51 -> 7.66 / 7.68).
      tracks = match_along(initial);
    }
  }

  MotionFile motion = MotionFromTrajectory(
      model, camera, initial, video_path.filename().string(), video.fps(), residual, confidence);
  char summary[256];
  std::snprintf(summary,
                sizeof summary,
                "frames %d..%d, %zu keyframes fitted to %.2f px RMS, initial %s, %s",
                initial.first_frame,
                initial.last_frame(),
                fit.keyframes.size(),
                fit.rms_px,
                options.init == InitialTrajectoryKind::kLinear ? "linear" : "template-ik",
                refined ? "refined" : "not refined");
  return TrackResult{std::move(motion),
                     std::move(initial),
                     model,
                     camera,
                     std::move(fit),
                     refined,
                     std::move(tracks),
                     summary};
}

}  // namespace vmocap
