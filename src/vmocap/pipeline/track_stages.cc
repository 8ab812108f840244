// The track job's stages (track_stages.h): fit, match, initial trajectory, refine, match along the
// refined model, output.
#include "vmocap/pipeline/track_stages.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "vmocap/core/error.h"
#include "vmocap/render/rasterizer.h"
#include "vmocap/trajectory/interpolation.h"

namespace vmocap {
namespace {

// The frames of the fitted keyframes.
std::vector<int> KeyframeFrames(const KeyframeFit& fit) {
  std::vector<int> frames;
  for (const FittedKeyframe& kf : fit.keyframes) frames.push_back(kf.frame);
  return frames;
}

// The frame rate the motion's speeds are measured at: a file without a usable rate is taken at 30.
double MotionFps(double fps) { return fps > 0 && std::isfinite(fps) ? fps : 30.0; }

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
IkTargets TargetsFromTracks(const PointTracks& tracks) {
  IkTargets targets;
  for (const PointTrack& track : tracks.tracks) {
    if (track.point == TrackedPoint::kHead) {
      targets.head = TargetFromTrack(tracks, track);
    } else {
      targets.limb_ends.push_back(TargetFromTrack(tracks, track));
    }
  }
  return targets;
}

// The IK targets of `points` read from `given` for frames first_frame..last_frame.
IkTargets TargetsFromGiven(const GivenTracks& given,
                           const std::vector<TrackedPoint>& points,
                           int first_frame,
                           int last_frame) {
  IkTargets targets;
  for (TrackedPoint point : points) {
    const PointAnchor anchor = AnchorOf(point);
    TrackedTarget target{anchor.from, anchor.to, anchor.fraction, first_frame, {}, {}};
    for (int f = first_frame; f <= last_frame; ++f) {
      const std::optional<GivenTrackSample> sample = given(point, f);
      target.pixel.push_back(sample ? std::optional(sample->position) : std::nullopt);
      target.angle_rad.push_back(sample ? std::optional(sample->angle_rad) : std::nullopt);
    }
    (point == TrackedPoint::kHead ? targets.head.emplace() : targets.limb_ends.emplace_back()) =
        std::move(target);
  }
  return targets;
}

// DefaultPoints(keys) less the points that no keyframe gives.
std::vector<TrackedPoint> PointsWithATemplate(const KeysFile& keys) {
  std::vector<TrackedPoint> points;
  for (TrackedPoint point : DefaultPoints(keys)) {
    for (const Keyframe& kf : keys.keyframes) {
      if (AnchorPosition(point, kf.joints)) {
        points.push_back(point);
        break;
      }
    }
  }
  return points;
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

// The refinement of a detector trajectory holds its segments' depths (from the keyframes and the
// detector's 3D) this firmly (RefineOptions::Solve::depth_hold_weight; refinement.md#R25).
constexpr double kDetectorDepthHold = 1e5;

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

// HoldRefinementNearStart's trusted move (of the body's size), and how many frames either side of
// a frame held back are held as far.
constexpr double kRefineTrustFraction = 0.015;
constexpr int kRefineTrustFrames = 2;

// The largest distance (pixels) between the 12 limb joints' (kLimbJoints) projections of two poses.
double LimbJointsApartPx(const BodyModel& model,
                         const PinholeCamera& camera,
                         const BodyPose& a,
                         const BodyPose& b) {
  const std::array<double, kNumLandmarks> d = LandmarkDistancesPx(model, camera, a, b);
  double apart = 0;
  for (Landmark l : kLimbJoints) apart = std::max(apart, d[Index(l)]);
  return apart;
}

}  // namespace

void HoldRefinementNearStart(const BodyModel& model,
                             const PinholeCamera& camera,
                             const Trajectory& start,
                             double body_px,
                             Trajectory* refined) {
  VMOCAP_CHECK(start.first_frame == refined->first_frame &&
               start.poses.size() == refined->poses.size() && body_px > 0)
      << "frames " << start.first_frame << "+" << start.poses.size() << " vs "
      << refined->first_frame << "+" << refined->poses.size() << ", body " << body_px;
  const int n = static_cast<int>(refined->poses.size());
  const double trusted = kRefineTrustFraction * body_px;
  std::vector<double> apart(n), weight(n);
  for (int i = 0; i < n; ++i) {
    apart[i] = LimbJointsApartPx(model, camera, start.poses[i], refined->poses[i]);
    // 1 up to trusted, 0 from twice it (and where the distance is not a number).
    weight[i] = apart[i] <= 2 * trusted ? std::clamp(2 - apart[i] / trusted, 0.0, 1.0) : 0.0;
  }
  for (int i = 0; i < n; ++i) {
    if (apart[i] == 0) continue;  // nothing to blend (a keyframe stays bit-exact)
    double w = 1;
    for (int j = std::max(0, i - kRefineTrustFrames); j <= std::min(n - 1, i + kRefineTrustFrames);
         ++j)
      w = std::min(w, weight[j]);
    if (w < 1) refined->poses[i] = InterpolatePoses(start.poses[i], refined->poses[i], w);
  }
}

KeyframeFitOptions FitOptionsFor(const TrackOptions& options) {
  KeyframeFitOptions fit = options.fit;
  fit.mode = options.mode;
  return fit;
}

FittedBody FitBody(const KeysFile& keys,
                   const PinholeCamera& camera,
                   const std::string& keys_path,
                   int num_frames,
                   const KeyframeFitOptions& options) {
  KeyframeFit fit = FitKeyframes(keys, camera, keys_path, options);
  const BodyModel model(fit.dimensions);
  // One keyframe: track forward from it to the end of the video.
  const int last_frame = keys.keyframes.size() == 1 ? num_frames - 1 : keys.keyframes.back().frame;
  return FittedBody{std::move(fit), model, last_frame};
}

MatchedPoints MatchPoints(VideoReader& video,
                          const KeysFile& keys,
                          const std::string& keys_path,
                          const FittedBody& body,
                          const TrackOptions& options,
                          bool rematch_follows) {
  MatchedPoints matched;
  matched.points = PointsWithATemplate(keys);
  if (options.given_tracks) {
    matched.targets = TargetsFromGiven(
        options.given_tracks, matched.points, keys.keyframes.front().frame, body.last_frame);
    return matched;
  }
  TemplateTrackerOptions tracker = options.tracker;
  if (rematch_follows) tracker.fusion.redetect_agreement_fraction = 0;
  matched.tracks = TrackPoints(video, keys, matched.points, tracker, keys_path);
  matched.targets = TargetsFromTracks(*matched.tracks);
  return matched;
}

MatchedPoints MatchAlongModel(VideoReader& video,
                              const KeysFile& keys,
                              const std::string& keys_path,
                              const FittedBody& body,
                              const PinholeCamera& camera,
                              const MatchedPoints& appearance,
                              const Trajectory& refined,
                              const TemplateTrackerOptions& tracker) {
  VMOCAP_CHECK(appearance.tracks.has_value());
  const PointTracks& tracks = *appearance.tracks;
  auto guides = GuidesFromTrajectory(body.model, camera, refined, appearance.points);
  for (const PointTrack& track : tracks.tracks) {
    for (size_t i = 0; i < track.state.size(); ++i) {
      if (track.state[i] != TrackState::kTracked) continue;
      PointGuide& g =
          guides[tracks.first_frame + i - refined.first_frame][static_cast<int>(track.point)];
      g.alternative_position = track.position[i];
      g.alternative_angle_rad = track.angle_rad[i];
    }
  }
  const PointGuideFunction guide = [&](TrackedPoint point, int frame) {
    return guides.at(frame - refined.first_frame)[static_cast<int>(point)];
  };
  MatchedPoints matched;
  matched.points = appearance.points;
  matched.tracks = TrackPointsAlongGuide(video, keys, matched.points, guide, tracker, keys_path);
  matched.targets = TargetsFromTracks(*matched.tracks);
  return matched;
}

InitialTrajectory LinearInitialTrajectory(const FittedBody& body) {
  return InitialTrajectory{InterpolateKeyframes(body.fit.keyframes, body.last_frame), {}, {}};
}

InitialTrajectory DetectorInitialTrajectory(const FittedBody& body,
                                            const PinholeCamera& camera,
                                            const std::vector<Part>& exclude,
                                            double fps,
                                            const TrackOptions& options) {
  DetectorTrajectoryOptions detector = options.detector;
  detector.mode = options.mode;
  detector.fps = MotionFps(fps);
  DetectorTrajectoryStats stats;
  const std::vector<LandmarkObservation> later =
      options.detections_later ? options.detections_later() : std::vector<LandmarkObservation>{};
  Trajectory trajectory = DetectorTrajectory(body.model,
                                             camera,
                                             body.fit.keyframes,
                                             body.last_frame,
                                             options.detections_later ? later : options.detections,
                                             exclude,
                                             detector,
                                             &stats);
  if (options.detector_smoothing) {
    trajectory = SmoothTrajectory(
        trajectory, KeyframeFrames(body.fit), MotionFps(fps), *options.detector_smoothing);
  }
  return InitialTrajectory{std::move(trajectory), {}, stats};
}

InitialTrajectory TemplateIkInitialTrajectory(const FittedBody& body,
                                              const PinholeCamera& camera,
                                              const IkTargets& targets,
                                              const std::vector<Part>& exclude,
                                              MotionMode mode) {
  TemplateIkOptions ik_options;
  ik_options.mode = mode;
  InitialTrajectory initial;
  initial.trajectory = TemplateIkTrajectory(body.model,
                                            camera,
                                            body.fit.keyframes,
                                            body.last_frame,
                                            targets.head,
                                            targets.limb_ends,
                                            exclude,
                                            ik_options,
                                            &initial.twin_followers);
  return initial;
}

RefinementSetup SetupRefinement(const FittedBody& body,
                                const std::vector<Part>& exclude,
                                const TrackOptions& options) {
  // 3D motion is refined with every rotation free from the start (docs/experiments/pipeline.md#P2).
  RefinementSetup setup{
      options.mode == MotionMode::kPlanar ? DofMask::Planar() : DofMask::Full3d(), {}, {}};
  for (Part part : exclude) setup.mask.Freeze(part);
  setup.keyframes = KeyframeFrames(body.fit);
  setup.options = options.refinement;
  const RefinementPyramid pyramid = RefinementLevels(LargestKeyframeExtentPx(body.fit),
                                                     kCoarsestLevelBodyPx,
                                                     kFinestLevelBodyPx,
                                                     kMinRefinementLevels,
                                                     options.pyramid_levels,
                                                     options.finest_level);
  setup.options.pyramid.levels = pyramid.levels;
  setup.options.pyramid.finest_level = pyramid.finest_level;
  if (options.constant_velocity_weight) {
    setup.options.constant_velocity_weight = *options.constant_velocity_weight;
  } else if (options.init == InitialTrajectoryKind::kLinear) {
    setup.options.constant_velocity_weight = 1.0;
  }
  return setup;
}

TrackedMotion Refine(VideoReader& video,
                     const FittedBody& body,
                     const PinholeCamera& camera,
                     const RefinementSetup& setup,
                     const InitialTrajectory& start,
                     const RefineProgress& progress) {
  // The detector trajectory's landmarks stay in the refinement as soft observations.
  const FrameObservations* observations =
      start.detector && !start.detector->targets.empty() ? &start.detector->targets : nullptr;
  RefineOptions refine = setup.options;
  if (observations && refine.solve.depth_hold_weight == 0)
    refine.solve.depth_hold_weight = kDetectorDepthHold;
  RefinedTrajectory result = RefineTrajectory(video,
                                              body.model,
                                              camera,
                                              setup.mask,
                                              start.trajectory,
                                              setup.keyframes,
                                              refine,
                                              progress,
                                              observations);
  FollowTwinsAfterRefinement(
      body.fit.keyframes, start.twin_followers, start.trajectory, &result.trajectory);
  if (observations) {
    HoldRefinementNearStart(body.model,
                            camera,
                            start.trajectory,
                            LargestKeyframeExtentPx(body.fit),
                            &result.trajectory);
  }
  return TrackedMotion{std::move(result.trajectory),
                       std::move(result.residual),
                       std::move(result.confidence),
                       {},
                       true};
}

FrameRange CheckOutputFrames(const FrameRange& range, int first, int last) {
  const FrameRange resolved{range.first.value_or(first), range.last.value_or(last)};
  if (*resolved.first < first || *resolved.last > last || *resolved.first > *resolved.last) {
    throw InputError("command line",
                     "--frames",
                     std::to_string(*resolved.first) + ":" + std::to_string(*resolved.last) +
                         " is not within the frames tracked, " + std::to_string(first) + ":" +
                         std::to_string(last) + " (the first to the last keyframe)");
  }
  return resolved;
}

TrackResult MakeTrackResult(const std::string& video_name,
                            double fps,
                            FittedBody body,
                            const PinholeCamera& camera,
                            TrackedMotion motion,
                            std::optional<PointTracks> tracks,
                            std::optional<DetectorTrajectoryStats> detector,
                            const TrackOptions& options) {
  const std::vector<int> keyframes = KeyframeFrames(body.fit);
  const double motion_fps = MotionFps(fps);
  if (options.smoothing) {
    motion.trajectory =
        SmoothTrajectory(motion.trajectory, keyframes, motion_fps, *options.smoothing);
  }
  WorldMotion world =
      MakeWorldMotion(body.model, motion.trajectory, keyframes, motion_fps, options.world);
  const int tracked_first = motion.trajectory.first_frame;
  const int tracked_last = motion.trajectory.last_frame();
  if (options.output_frames) {
    const FrameRange range = CheckOutputFrames(*options.output_frames, tracked_first, tracked_last);
    const int begin = *range.first - tracked_first, end = *range.last - tracked_first + 1;
    auto trim = [&](auto& values) {
      if (values.empty()) return;
      values.erase(values.begin() + end, values.end());
      values.erase(values.begin(), values.begin() + begin);
    };
    trim(motion.trajectory.poses);
    trim(motion.residual);
    trim(motion.confidence);
    trim(motion.landmark_confidence);
    motion.trajectory.first_frame = *range.first;
    world = TrimWorldMotion(world, *range.first, *range.last);
  }
  MotionFile file = MotionFromTrajectory(body.model,
                                         camera,
                                         motion.trajectory,
                                         video_name,
                                         fps,
                                         motion.residual,
                                         motion.confidence,
                                         motion.landmark_confidence);
  AddWorldFields(body.model, world, &file);
  // What result.json says of the keyframes in the output's frames.
  const auto output = [&](int frame) {
    return frame >= motion.trajectory.first_frame && frame <= motion.trajectory.last_frame();
  };
  // The fitted lengths; in 3D mode only, so that planar results stay as they were.
  if (options.mode == MotionMode::k3d) {
    file.dimensions = body.fit.dimensions.Named();
    // The depth side chosen per keyframe and part, for the editor's depth buttons.
    for (const FittedKeyframe& k : body.fit.keyframes) {
      if (output(k.frame))
        file.keyframe_depth.push_back({k.frame, k.depth, k.depth_margin, k.depth_guess});
    }
  }
  if (detector) {
    for (const KeyframeSideDoubt& d : detector->side_doubts)
      if (output(d.frame)) file.keyframe_side_doubts.push_back(d);
  }
  char summary[256];
  std::snprintf(summary,
                sizeof summary,
                "frames %d..%d, %zu keyframes fitted to %.2f px RMS, initial %s, %s",
                tracked_first,
                tracked_last,
                body.fit.keyframes.size(),
                body.fit.rms_px,
                InitialTrajectoryName(options.init),
                motion.refined ? "refined" : "not refined");
  return TrackResult{std::move(file),
                     std::move(motion.trajectory),
                     std::move(body.model),
                     camera,
                     std::move(body.fit),
                     motion.refined,
                     std::move(tracks),
                     std::move(world),
                     std::move(detector),
                     summary,
                     FitQuality{},    // RunTrack assesses the fit against the keys
                     TrackTiming{}};  // and times the run
}

}  // namespace vmocap
