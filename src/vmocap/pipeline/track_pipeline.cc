#include "vmocap/pipeline/track_pipeline.h"

#include <cstdio>

#include "vmocap/core/error.h"
#include "vmocap/refine/gradient_tracker.h"
#include "vmocap/trajectory/interpolation.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

// The template tracks as IK targets: lost samples become gaps.
TrackedTarget TargetFromTrack(const PointTracks& tracks, const PointTrack& track) {
  const PointAnchor anchor = AnchorOf(track.point);
  TrackedTarget target{anchor.from, anchor.to, anchor.fraction, tracks.first_frame, {}};
  for (size_t i = 0; i < track.position.size(); ++i) {
    if (track.state[i] == TrackState::kLost) {
      target.pixel.push_back(std::nullopt);
    } else {
      target.pixel.push_back(track.position[i]);
    }
  }
  return target;
}

}  // namespace

InitialTrajectoryKind ParseInitialTrajectory(const std::string& name, const std::string& place) {
  if (name == "linear") return InitialTrajectoryKind::kLinear;
  if (name == "template-ik") return InitialTrajectoryKind::kTemplateIk;
  throw InputError("command line", place, "expected linear or template-ik, got \"" + name + "\"");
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
  for (size_t i = 0; i < n; ++i) {
    ForwardKinematics(model, trajectory.poses[i], &k);
    MotionFrame frame;
    frame.frame = trajectory.first_frame + static_cast<int>(i);
    const Landmarks3d p = LandmarkPositions(model, k);
    for (int l = 0; l < kNumLandmarks; ++l) frame.joints[l] = camera.Project(p[l]);
    frame.joints3d = p;
    if (!residual.empty()) frame.residual = residual[i];
    if (!confidence.empty()) frame.confidence = confidence[i];
    motion.frames.push_back(frame);
  }
  return motion;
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
  KeyframeFit fit = FitKeyframes(keys, camera, keys_path, options.fit);
  report("fit", 1, 1);
  const BodyModel model(fit.dimensions);
  // One keyframe: track forward from it to the end of the video.
  const int last_frame =
      keys.keyframes.size() == 1 ? video.num_frames() - 1 : keys.keyframes.back().frame;

  Trajectory initial;
  std::vector<std::vector<Part>> twin_followers;  // template-ik: limbs that follow their twin
  if (options.init == InitialTrajectoryKind::kLinear) {
    initial = InterpolateKeyframes(fit.keyframes, last_frame);
  } else {
    report("track", 0, 1);
    // Points hidden in every keyframe (e.g. the far hand in a side view) have no template: their
    // limbs keep the interpolated pose.
    std::vector<TrackedPoint> points;
    for (TrackedPoint point : DefaultPoints(keys)) {
      for (const Keyframe& kf : keys.keyframes) {
        if (AnchorPosition(point, kf.joints)) {
          points.push_back(point);
          break;
        }
      }
    }
    std::optional<TrackedTarget> head;
    std::vector<TrackedTarget> limb_ends;
    if (options.given_tracks) {
      const int first_frame = keys.keyframes.front().frame;
      for (TrackedPoint point : points) {
        const PointAnchor anchor = AnchorOf(point);
        TrackedTarget target{anchor.from, anchor.to, anchor.fraction, first_frame, {}};
        for (int f = first_frame; f <= last_frame; ++f)
          target.pixel.push_back(options.given_tracks(point, f));
        (point == TrackedPoint::kHead ? head.emplace() : limb_ends.emplace_back()) =
            std::move(target);
      }
    } else {
      const PointTracks tracks = TrackPoints(video, keys, points, options.tracker, keys_path);
      for (const PointTrack& track : tracks.tracks) {
        if (track.point == TrackedPoint::kHead) {
          head = TargetFromTrack(tracks, track);
        } else {
          limb_ends.push_back(TargetFromTrack(tracks, track));
        }
      }
    }
    report("track", 1, 1);
    TemplateIkOptions ik_options;
    ik_options.mode = options.mode;
    initial = TemplateIkTrajectory(
        model, camera, fit.keyframes, last_frame, head, limb_ends, keys.exclude, ik_options);
    twin_followers = TwinFollowers(
        model, camera, fit.keyframes, last_frame, limb_ends, keys.exclude, ik_options);
  }
  report("initial", 1, 1);

  std::vector<double> residual, confidence;
  bool refined = false;
  if (options.refine) {
    DofMask mask = options.mode == MotionMode::kPlanar ? DofMask::Planar() : DofMask::Full3d();
    for (Part part : keys.exclude) mask.Freeze(part);
    std::vector<int> keyframe_frames;
    for (const FittedKeyframe& kf : fit.keyframes) keyframe_frames.push_back(kf.frame);
    GradientTrackerOptions refinement = options.refinement;
    // A linear trajectory's motion says nothing of the limbs' swing: predict each step from the
    // tracked motion instead (bench paper, walk linear + refine: 5.59 -> 1.72 px mean).
    if (options.init == InitialTrajectoryKind::kLinear) refinement.constant_velocity_weight = 1.0;
    const RefinedTrajectory result = RefineTrajectory(
        video, model, camera, mask, initial, keyframe_frames, refinement, [&](int done, int total) {
          report("refine", done, total);
        });
    Trajectory refined_trajectory = result.trajectory;
    // The refinement hardly sees a far limb behind its twin; it follows the twin's refinement
    // (bench paper, shelf template-ik + refine: 4.56 -> 2.49 px mean, the far leg 8.9 / 17.4 / 21.9
    // -> 2.0 / 4.5 / 0.3 px at knee / ankle / toe).
    FollowTwinsAfterRefinement(fit.keyframes, twin_followers, initial, &refined_trajectory);
    initial = std::move(refined_trajectory);
    residual = result.residual;
    confidence = result.confidence;
    refined = true;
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
  return TrackResult{
      std::move(motion), std::move(initial), model, camera, std::move(fit), refined, summary};
}

}  // namespace vmocap
