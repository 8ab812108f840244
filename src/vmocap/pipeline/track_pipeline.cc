// RunTrack: the track job's stages (track_stages.h) chained, with TrackOptions' checks, the
// refinement's pyramid and result.json's frames.
#include "vmocap/pipeline/track_pipeline.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>

#include "vmocap/core/error.h"
#include "vmocap/pipeline/track_stages.h"
#include "vmocap/render/rasterizer.h"
#include "vmocap/video/video_io.h"

namespace vmocap {

void TrackOptions::Check() const {
  // The fields the optionals below stand for: RunTrack sets them, so a value here would be lost.
  VMOCAP_CHECK(fit.mode == KeyframeFitOptions{}.mode)
      << "fit.mode " << static_cast<int>(fit.mode) << ": set TrackOptions::mode instead";
  VMOCAP_CHECK(refinement.pyramid.levels == RefineOptions{}.pyramid.levels)
      << "refinement.pyramid.levels " << refinement.pyramid.levels
      << ": set TrackOptions::pyramid_levels instead";
  VMOCAP_CHECK(refinement.pyramid.finest_level == RefineOptions{}.pyramid.finest_level)
      << "refinement.pyramid.finest_level " << refinement.pyramid.finest_level
      << ": set TrackOptions::finest_level instead";
  VMOCAP_CHECK(refinement.constant_velocity_weight == RefineOptions{}.constant_velocity_weight)
      << "refinement.constant_velocity_weight " << refinement.constant_velocity_weight
      << ": set TrackOptions::constant_velocity_weight instead";
  VMOCAP_CHECK(!horizontal_fov_deg || (*horizontal_fov_deg > 0 && *horizontal_fov_deg < 180))
      << "horizontal_fov_deg " << *horizontal_fov_deg;
  VMOCAP_CHECK(!pyramid_levels || (*pyramid_levels >= 1 && *pyramid_levels <= kMaxPyramidLevels))
      << "pyramid_levels " << *pyramid_levels;
  VMOCAP_CHECK(!finest_level ||
               (*finest_level >= 0 && *finest_level < pyramid_levels.value_or(kMaxPyramidLevels)))
      << "finest_level " << *finest_level << " with pyramid_levels "
      << pyramid_levels.value_or(kMaxPyramidLevels);
  VMOCAP_CHECK(!constant_velocity_weight ||
               (*constant_velocity_weight >= 0 && *constant_velocity_weight <= 1))
      << "constant_velocity_weight " << *constant_velocity_weight;
  VMOCAP_CHECK(!given_tracks || init == InitialTrajectoryKind::kTemplateIk)
      << "given_tracks replace template matching: template-ik only";
  VMOCAP_CHECK((detections.empty() && !detections_later) ==
               (init != InitialTrajectoryKind::kDetector))
      << "detections are the detector initial trajectory's input, and only its";
  VMOCAP_CHECK(detections.empty() || !detections_later) << "detections or detections_later";
  detector.Check();
  if (detector_smoothing) detector_smoothing->Check();
  world.Check();
  if (smoothing) smoothing->Check();
  VMOCAP_CHECK(!output_frames || !output_frames->first || !output_frames->last ||
               *output_frames->first <= *output_frames->last)
      << "output_frames " << *output_frames->first << ".." << *output_frames->last;
}

const char* InitialTrajectoryName(InitialTrajectoryKind kind) {
  switch (kind) {
    case InitialTrajectoryKind::kLinear:
      return "linear";
    case InitialTrajectoryKind::kTemplateIk:
      return "template-ik";
    case InitialTrajectoryKind::kDetector:
      return "detector";
  }
  return "?";
}

MotionFile MotionFromTrajectory(
    const BodyModel& model,
    const PinholeCamera& camera,
    const Trajectory& trajectory,
    const std::string& video_name,
    double fps,
    const std::vector<double>& residual,
    const std::vector<double>& confidence,
    const std::vector<std::array<double, kNumLandmarks>>& landmark_confidence) {
  const size_t n = trajectory.poses.size();
  VMOCAP_CHECK(residual.empty() || residual.size() == n) << residual.size() << " vs " << n;
  VMOCAP_CHECK(confidence.empty() || confidence.size() == n) << confidence.size() << " vs " << n;
  VMOCAP_CHECK(landmark_confidence.empty() || landmark_confidence.size() == n)
      << landmark_confidence.size() << " vs " << n;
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
    if (!landmark_confidence.empty()) frame.landmark_confidence = landmark_confidence[i];
    motion.frames.push_back(frame);
  }
  return motion;
}

RefinementPyramid RefinementLevels(double body_px,
                                   double coarsest_body_px,
                                   double finest_body_px,
                                   int min_levels,
                                   std::optional<int> levels,
                                   std::optional<int> finest_level) {
  VMOCAP_CHECK(coarsest_body_px > 0 && finest_body_px > 0 && min_levels >= 1)
      << coarsest_body_px << ", " << finest_body_px << ", " << min_levels;
  VMOCAP_CHECK(!levels || (*levels >= 1 && *levels <= kMaxPyramidLevels)) << *levels;
  VMOCAP_CHECK(!finest_level ||
               (*finest_level >= 0 && *finest_level < levels.value_or(kMaxPyramidLevels)))
      << *finest_level;
  RefinementPyramid pyramid;
  if (finest_level) {
    pyramid.finest_level = *finest_level;
  } else {
    const int coarsest = levels.value_or(kMaxPyramidLevels) - 1;
    while (pyramid.finest_level < coarsest &&
           body_px >= finest_body_px * (1 << (pyramid.finest_level + 1)))
      ++pyramid.finest_level;
  }
  if (levels) {
    pyramid.levels = *levels;
  } else {
    int n = 1;
    while (n < kMaxPyramidLevels && body_px > coarsest_body_px * (1 << (n - 1))) ++n;
    pyramid.levels = std::min(kMaxPyramidLevels, std::max(n, pyramid.finest_level + min_levels));
  }
  return pyramid;
}

PinholeCamera CameraFor(const KeysFile& keys,
                        int width,
                        int height,
                        std::optional<double> horizontal_fov_deg) {
  PinholeCamera camera = CameraFor(keys, width, height);
  if (!keys.camera && horizontal_fov_deg) {
    camera.fx = camera.fy =
        0.5 * width / std::tan(0.5 * *horizontal_fov_deg * std::numbers::pi / 180);
  }
  return camera;
}

TrackResult RunTrack(const VideoSource& video_path,
                     const KeysFile& keys,
                     const std::string& keys_path,
                     const TrackOptions& options,
                     const TrackProgress& progress) {
  options.Check();
  using Clock = std::chrono::steady_clock;
  const Clock::time_point run_start = Clock::now();
  TrackTiming timing;
  // A stage's wall time runs from its report of 0 steps done to that of all (the refinement, whose
  // passes the matching along the model interleaves, is timed around each pass instead).
  std::array<Clock::time_point, kNumTrackStages> stage_start;
  const auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  const auto report = [&](TrackStage stage, int done, int total) {
    const int i = static_cast<int>(stage);
    if (stage != TrackStage::kRefine && done == 0) stage_start[i] = Clock::now();
    if (stage != TrackStage::kRefine && done == total)
      timing.stage_s[i] += seconds_since(stage_start[i]);
    if (progress) progress(stage, done, total);
  };
  VideoReader video(video_path);
  CheckKeysForVideo(keys, video.num_frames(), video.width(), video.height(), keys_path);
  if (options.output_frames) {
    const int last =
        keys.keyframes.size() > 1 ? keys.keyframes.back().frame : video.num_frames() - 1;
    CheckOutputFrames(*options.output_frames, keys.keyframes.front().frame, last);
  }
  TrackOptions output_options = options;
  if (!output_options.world.tilt && keys.camera_tilt) {
    constexpr double kRadPerDeg = std::numbers::pi / 180;
    output_options.world.tilt = CameraTilt{keys.camera_tilt->pitch_deg * kRadPerDeg,
                                           keys.camera_tilt->roll_deg * kRadPerDeg};
  }
  const PinholeCamera camera =
      CameraFor(keys, video.width(), video.height(), options.horizontal_fov_deg);
  const bool template_ik = options.init == InitialTrajectoryKind::kTemplateIk;
  // Template-ik with the refinement matches again along the refined model when the video's points
  // were tracked, and then refines twice (docs/experiments/pipeline.md#P8).
  const bool rematch = options.refine && template_ik && !options.given_tracks;
  const int refine_passes = rematch ? 2 : 1;
  // The refinement's progress runs once through kRefine over all its passes.
  const auto refine_progress = [&](int pass) -> RefineProgress {
    return [&report, pass, refine_passes](int done, int total) {
      report(TrackStage::kRefine, pass * total + done, refine_passes * total);
    };
  };

  report(TrackStage::kFit, 0, 1);
  FittedBody body = FitBody(keys, camera, keys_path, video.num_frames(), FitOptionsFor(options));
  report(TrackStage::kFit, 1, 1);

  std::optional<MatchedPoints> matched;
  InitialTrajectory initial;
  if (template_ik) {
    report(TrackStage::kMatch, 0, 1);
    matched = MatchPoints(video, keys, keys_path, body, options, rematch);
    report(TrackStage::kMatch, 1, 1);
  }
  report(TrackStage::kInitial, 0, 1);
  if (template_ik) {
    initial =
        TemplateIkInitialTrajectory(body, camera, matched->targets, keys.exclude, options.mode);
  } else if (options.init == InitialTrajectoryKind::kDetector) {
    initial = DetectorInitialTrajectory(body, camera, keys.exclude, video.fps(), options);
  } else {
    initial = LinearInitialTrajectory(body);
  }
  report(TrackStage::kInitial, 1, 1);

  TrackedMotion motion;
  std::optional<PointTracks> tracks;  // TrackResult::tracks
  if (!options.refine) {
    motion.trajectory = std::move(initial.trajectory);
    // The detector's agreement with the model ranks the frames for the keyframe suggestions.
    if (initial.detector) motion.confidence = initial.detector->confidence;
  } else {
    const RefinementSetup setup = SetupRefinement(body, keys.exclude, options);
    Clock::time_point refine_start = Clock::now();
    motion = Refine(video, body, camera, setup, initial, refine_progress(0));
    timing.stage_s[static_cast<int>(TrackStage::kRefine)] += seconds_since(refine_start);
    if (rematch) {
      // The refined model knows where each point is and what covers it; matching along it replaces
      // the appearance-only tracks (which lose a turning hand and cannot tell hidden from changed).
      // Both matchings along a model offer the appearance-only tracks as alternatives.
      report(TrackStage::kRematch, 0, 1);
      MatchedPoints along = MatchAlongModel(
          video, keys, keys_path, body, camera, *matched, motion.trajectory, options.tracker);
      report(TrackStage::kRematch, 1, 1);
      const InitialTrajectory again =
          TemplateIkInitialTrajectory(body, camera, along.targets, keys.exclude, options.mode);
      refine_start = Clock::now();
      motion = Refine(video, body, camera, setup, again, refine_progress(1));
      timing.stage_s[static_cast<int>(TrackStage::kRefine)] += seconds_since(refine_start);
      // The tracks reported: along the final model on request, since the first refinement can be
      // far off where its start was (docs/experiments/pipeline.md#P9).
      if (options.final_tracks) {
        report(TrackStage::kRematch, 0, 1);
        tracks =
            MatchAlongModel(
                video, keys, keys_path, body, camera, *matched, motion.trajectory, options.tracker)
                .tracks;
        report(TrackStage::kRematch, 1, 1);
      } else {
        tracks = std::move(along.tracks);
      }
    }
  }
  if (matched && !rematch) tracks = std::move(matched->tracks);
  // The refinement of a detector trajectory is held near it: the detector's per-landmark view
  // stands for both.
  if (initial.detector) motion.landmark_confidence = initial.detector->landmark_confidence;

  report(TrackStage::kOutput, 0, 1);
  TrackResult result = MakeTrackResult(video.name(),
                                       video.fps(),
                                       std::move(body),
                                       camera,
                                       std::move(motion),
                                       std::move(tracks),
                                       initial.detector,
                                       output_options);
  result.fit_quality = AssessFit(result.fit, keys, options.mode);
  report(TrackStage::kOutput, 1, 1);
  timing.decode_s = video.decode_seconds();
  timing.total_s = std::chrono::duration<double>(Clock::now() - run_start).count();
  result.timing = timing;
  return result;
}

}  // namespace vmocap
