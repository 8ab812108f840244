// The stages RunTrack chains, each a function from explicit inputs to a value: fit keyframes ->
// match -> initial trajectory -> refine -> match again -> refine again -> output.
//
// RunTrack (track_pipeline.h) is the usual entry point; these are its steps for a caller that needs
// one of them, and its documentation. All images and positions are pixels of the video, poses in
// the camera frame (PinholeCamera). Functions taking a VideoReader read frames from it (in frame
// order within a call); none keeps it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/pipeline/track_pipeline.h"
#include "vmocap/refine/refine_trajectory.h"
#include "vmocap/track/template_tracker.h"
#include "vmocap/trajectory/keyframe_fit.h"
#include "vmocap/trajectory/template_ik.h"
#include "vmocap/video/video_io.h"

namespace vmocap {

// Stage kFit's output: the person fitted to the keyframes.
struct FittedBody {
  KeyframeFit fit;  // per-keyframe poses, facing, reprojection error; the fitted dimensions
  BodyModel model;  // built from fit.dimensions
  // The last frame tracked: the last keyframe, or with one keyframe the video's last frame.
  int last_frame = 0;
};

// Returns KeyframeFitOptions for RunTrack: options.fit in options.mode.
KeyframeFitOptions FitOptionsFor(const TrackOptions& options);

// Fits the body model to `keys` seen by `camera` (FitKeyframes; errors name `keys_path`), for a
// video of `num_frames` frames.
FittedBody FitBody(const KeysFile& keys,
                   const PinholeCamera& camera,
                   const std::string& keys_path,
                   int num_frames,
                   const KeyframeFitOptions& options);

// The tracked points as inverse-kinematics targets (TemplateIkTrajectory's inputs).
struct IkTargets {
  std::optional<TrackedTarget> head;
  std::vector<TrackedTarget> limb_ends;  // hands and feet, any subset
};

// Stage kMatch's (and kRematch's) output.
struct MatchedPoints {
  // The points matched: DefaultPoints(keys) less those no keyframe gives (the far hand of a side
  // view has no template; its limb keeps the interpolated pose).
  std::vector<TrackedPoint> points;
  std::optional<PointTracks> tracks;  // the template tracks; nullopt for given tracks
  IkTargets targets;                  // `tracks` (or the given ones) as targets; lost: gaps
};

// Template-matches head, hands and feet through `video` from `keys` (TrackPoints with `tracker`),
// or, when options.given_tracks is set, reads them from it for frames first keyframe ..
// body.last_frame. `rematch_follows`: a matching along the refined model will replace these
// tracks, so they are matched without agreeing re-detections (TrackOptions::tracker).
MatchedPoints MatchPoints(VideoReader& video,
                          const KeysFile& keys,
                          const std::string& keys_path,
                          const FittedBody& body,
                          const TrackOptions& options,
                          bool rematch_follows);

// Stage kRematch: matches `appearance.points` again near where `refined` (a trajectory of
// `body.model`) puts each point in each frame, lost where the model says other parts cover it
// (TrackPointsAlongGuide with `tracker`). Where appearance.tracks had the point tracked is offered
// as an alternative: the refined model may be off where its start was poor. appearance.tracks must
// be set and cover refined's frames.
MatchedPoints MatchAlongModel(VideoReader& video,
                              const KeysFile& keys,
                              const std::string& keys_path,
                              const FittedBody& body,
                              const PinholeCamera& camera,
                              const MatchedPoints& appearance,
                              const Trajectory& refined,
                              const TemplateTrackerOptions& tracker);

// Stage kInitial's output: the trajectory the refinement starts from.
struct InitialTrajectory {
  Trajectory trajectory;  // frames first keyframe .. FittedBody::last_frame
  // Per keyframe interval, the limbs that follow their tracked twin there (TwinFollowers; empty
  // for the linear trajectory). The refinement of this trajectory makes them follow again.
  std::vector<std::vector<Part>> twin_followers;
  // The detector trajectory's statistics (DetectorInitialTrajectory only).
  std::optional<DetectorTrajectoryStats> detector;
};

// The keyframe poses interpolated (InterpolateKeyframes); one keyframe: its pose held.
InitialTrajectory LinearInitialTrajectory(const FittedBody& body);

// Template + IK (TemplateIkTrajectory in `mode`) from `targets`; limbs with a part in `exclude`
// keep the interpolated pose.
InitialTrajectory TemplateIkInitialTrajectory(const FittedBody& body,
                                              const PinholeCamera& camera,
                                              const IkTargets& targets,
                                              const std::vector<Part>& exclude,
                                              MotionMode mode);

// The detector's landmarks options.detections lifted onto the model (DetectorTrajectory with
// options.detector in options.mode), then smoothed as options.detector_smoothing says (`fps`: the
// video's; keyframes exact); limbs with a part in `exclude` keep the interpolated pose.
InitialTrajectory DetectorInitialTrajectory(const FittedBody& body,
                                            const PinholeCamera& camera,
                                            const std::vector<Part>& exclude,
                                            double fps,
                                            const TrackOptions& options);

// What every refinement pass of a clip uses.
struct RefinementSetup {
  DofMask mask;                // the mode's DOFs; excluded parts frozen
  std::vector<int> keyframes;  // the fitted keyframes' frames
  RefineOptions options;       // TrackOptions::refinement with the derived fields filled in
};

// Returns the refinement's setup for `body`: the optional fields of `options` (pyramid_levels,
// finest_level, constant_velocity_weight) as given, or derived as TrackOptions says.
RefinementSetup SetupRefinement(const FittedBody& body,
                                const std::vector<Part>& exclude,
                                const TrackOptions& options);

// Stage kRefine's output (and the output stage's input).
struct TrackedMotion {
  Trajectory trajectory;
  std::vector<double> residual;    // per frame, gray levels (RefinedTrajectory); empty: not refined
  std::vector<double> confidence;  // per frame, 0..1; empty: neither refined nor the detector's
  // per frame, 0..1 per landmark: the detector trajectory's (DetectorTrajectoryStats); else empty
  std::vector<std::array<double, kNumLandmarks>> landmark_confidence;
  bool refined = false;
};

// Refines `start` against `video` (RefineTrajectory with `setup`), then turns start's twin
// followers with their twins' refinement (FollowTwinsAfterRefinement): the refinement hardly sees
// a far limb behind its twin (docs/experiments/pipeline.md#P6). A detector trajectory's
// refinement is held near it (HoldRefinementNearStart); the residual and confidence stay the
// refinement's, also in the frames held back.
TrackedMotion Refine(VideoReader& video,
                     const FittedBody& body,
                     const PinholeCamera& camera,
                     const RefinementSetup& setup,
                     const InitialTrajectory& start,
                     const RefineProgress& progress = {});

// Blends `refined` back into `start` (the same frames) where the refinement moved a frame's 12
// limb joints' projections (kLimbJoints) further than 1.5% of `body_px` (the body's size in the
// image, > 0): linearly back to `start` at 3%, and the frames within 2 of such a frame at least as
// far; the head, hands, feet and depth are not looked at. Refine applies it
// to a detector trajectory's refinement: on real video the gradients drift off a limb by more than
// the detector is off, on clean renders they correct it by less
// (docs/experiments/refinement.md#R27).
void HoldRefinementNearStart(const BodyModel& model,
                             const PinholeCamera& camera,
                             const Trajectory& start,
                             double body_px,
                             Trajectory* refined);

// Stage kOutput: the track job's result from its stages' outputs; `video_name` and `fps` go into
// result.json (in 3D mode with the fitted dimensions). As `options` say: the trajectory smoothed
// (keyframes kept), the motion put on a level floor (MakeWorldMotion; `world.tilt` as given there),
// the output frames trimmed. `detector`: the detector trajectory's stats, if it made the initial
// trajectory (its keyframes' side doubts go into result.json).
TrackResult MakeTrackResult(const std::string& video_name,
                            double fps,
                            FittedBody body,
                            const PinholeCamera& camera,
                            TrackedMotion motion,
                            std::optional<PointTracks> tracks,
                            std::optional<DetectorTrajectoryStats> detector,
                            const TrackOptions& options);

// Returns `range` with its unset ends set to `first` / `last`; throws InputError ("command line",
// "--frames") unless it lies within first..last.
FrameRange CheckOutputFrames(const FrameRange& range, int first, int last);

}  // namespace vmocap
