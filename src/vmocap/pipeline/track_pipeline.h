// The whole track job as one library function, RunTrack (used by `vmocap track`, `vmocap points`,
// the benches and the web editor), its options and its result.
//
// RunTrack fits the body model to the keyframes, builds the initial trajectory (linear
// interpolation, or template matching + IK), refines it with the spatio-temporal gradient method
// and expresses the result as the contract's result.json (../shared/docs/CONTRACT.md). Its stages,
// each a function of explicit inputs, are declared in track_stages.h; their names and the progress
// callback in track_stage.h. The video is streamed, never held whole.
//
// Options: every field RunTrack would derive from the clip is a std::optional here; unset, it is
// derived as its comment says, set, it is used as given. RunTrack never changes a field its caller
// set. History of the choices: docs/experiments/pipeline.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/pipeline/track_stage.h"
#include "vmocap/refine/refine_trajectory.h"
#include "vmocap/track/template_tracker.h"
#include "vmocap/trajectory/detector_trajectory.h"
#include "vmocap/trajectory/fit_quality.h"
#include "vmocap/trajectory/keyframe_fit.h"
#include "vmocap/trajectory/template_ik.h"
#include "vmocap/video/video_io.h"
#include "vmocap/world/smoothing.h"
#include "vmocap/world/world_motion.h"

namespace vmocap {

// The initial trajectory the refinement starts from.
enum class InitialTrajectoryKind {
  kLinear,      // keyframe poses interpolated (paper 2.2); one keyframe: its pose held
  kTemplateIk,  // template tracks of head, hands and feet + inverse kinematics (paper 3)
  kDetector,    // a learned detector's landmarks + inverse kinematics (TrackOptions::detections)
};

// Returns "linear", "template-ik" or "detector".
const char* InitialTrajectoryName(InitialTrajectoryKind kind);

// One sample of a given (not tracked) point: TrackOptions::given_tracks.
struct GivenTrackSample {
  Eigen::Vector2d position;  // pixels
  double angle_rad = 0;      // image angle of the anchor segment, atan2(dy, dx), y down
};

// Where `point`'s anchor is in `frame` and its segment's image angle, or nullopt where unknown.
using GivenTracks = std::function<std::optional<GivenTrackSample>(TrackedPoint point, int frame)>;

// The most threads the track job uses: the forward and backward passes of the template matching and
// of the refinement run at once (their parallel_passes; the results are the same either way).
inline constexpr int kMaxTrackThreads = 2;

// The derived refinement pyramid (RefinementLevels) solves at least this many levels from the
// finest one: the 640x480 clips' 145-310 px bodies get exactly these.
inline constexpr int kMinRefinementLevels = 4;
// The body (its largest extent over the fitted keyframes) is at most this tall on the coarsest
// derived level, pixels: the refinement reaches a few pixels there
// (docs/experiments/pipeline.md#P3).
inline constexpr double kCoarsestLevelBodyPx = 64;
// The derived finest level is the coarsest on which the body is still at least this tall, pixels:
// finer levels of a large body add time and memory, not accuracy (docs/experiments/pipeline.md#P4,
// P13).
inline constexpr double kFinestLevelBodyPx = 250;

// Video frames first..last, inclusive; an unset end is the first / last frame tracked.
struct FrameRange {
  std::optional<int> first;
  std::optional<int> last;
};

// Options of RunTrack.
struct TrackOptions {
  InitialTrajectoryKind init = InitialTrajectoryKind::kTemplateIk;
  bool refine = true;  // run the gradient refinement
  // The paper's planar motion, or general 3D (the keyframe fit, IK and refinement).
  MotionMode mode = MotionMode::kPlanar;
  // The keyframe fit, used as given (its nominal_height_m is --height); its mode must keep its
  // default (RunTrack sets it from `mode`).
  KeyframeFitOptions fit;
  // Template matching of head, hands and feet (template-ik). Before a rematch the first matching
  // runs with fusion.redetect_agreement_fraction 0 (docs/experiments/pipeline.md#P7).
  TemplateTrackerOptions tracker;
  // The gradient refinement, used as given; its pyramid_levels, finest_level and
  // constant_velocity_weight must keep their defaults (set the optionals below instead).
  RefineOptions refinement;

  // The camera's horizontal field of view, degrees (0..180), where keys.json gives no camera
  // (--fov). Unset: the contract's 60 degrees (CameraFor).
  std::optional<double> horizontal_fov_deg;
  // RefineOptions::pyramid.levels, 1..kMaxPyramidLevels. Unset: the body at most
  // kCoarsestLevelBodyPx tall on the coarsest level, at least kMinRefinementLevels solved
  // (RefinementLevels; pipeline.md#P3).
  std::optional<int> pyramid_levels;
  // RefineOptions::pyramid.finest_level, below pyramid_levels. Unset: the coarsest level where the
  // body is still at least kFinestLevelBodyPx tall, 0 for a smaller body (pipeline.md#P4).
  std::optional<int> finest_level;
  // RefineOptions::constant_velocity_weight, 0..1. Unset: 1 with the linear initial
  // trajectory (its motion says nothing of the limbs' swing), else the refinement's
  // (pipeline.md#P5).
  std::optional<double> constant_velocity_weight;

  // Replaces template matching (template-ik only) when set: where `point`'s anchor is in `frame`
  // (pixels) and its segment's image angle (radians, as PointTrack::angle_rad), or nullopt where
  // unknown. For reference runs with a perfect tracker (bench paper's oracle rows read the ground
  // truth's anchors); nothing is then matched again along the refined model. Empty: the video is
  // tracked.
  GivenTracks given_tracks;
  // Template-ik with the refinement: TrackResult::tracks matched once more along the final refined
  // model (vmocap points --tracker model writes them). Unset, that third matching is skipped (it
  // changes no pose) and the tracks are those the second refinement started from.
  bool final_tracks = false;

  // kDetector: the detector's landmarks per video frame (vmocap detect's detections.json), and how
  // they are lifted (`detector.mode` is set from `mode`, `detector.fps` from the video). The lifted
  // trajectory is smoothed with `detector_smoothing` (keyframes exact) before the refinement;
  // unset: not smoothed. Refined, the landmarks each frame's fit used stay in the refinement as
  // soft observations, and its segments' depths are held (RefineOptions::Solve::observation_weight;
  // depth_hold_weight, 1e5 where `refinement` leaves it 0).
  std::vector<LandmarkObservation> detections;
  // kDetector with `detections` empty: returns them, called once after the keyframe fit, so that a
  // caller can run the detector while the keyframes are fitted (vmocap track). Exceptions pass.
  std::function<std::vector<LandmarkObservation>()> detections_later;
  DetectorTrajectoryOptions detector;
  std::optional<SmoothingOptions> detector_smoothing = SmoothingOptions{};

  // The output stage: the motion on a level floor (world/world_motion.h). Its tilt unset:
  // keys.json's camera_tilt when given, else estimated from the feet.
  WorldOptions world;
  // Keyframe-preserving smoothing of the final trajectory before the outputs; unset: none.
  std::optional<SmoothingOptions> smoothing;
  // The frames output (result.json, trajectory, world motion); unset: every frame tracked. Must lie
  // within the tracked frames (RunTrack throws InputError naming "--frames" otherwise).
  std::optional<FrameRange> output_frames;

  // Checks the options (VMOCAP_CHECK: a caller's mistake): the ranges above, the fields of `fit`
  // and `refinement` that the optionals stand for at their defaults, given_tracks only with
  // template-ik, detections only with and for kDetector, world, smoothing and output_frames (first
  // <= last where both are set).
  void Check() const;
};

// What RunTrack produces.
// Wall time of a run's stages (seconds; not part of the output, which does not depend on it).
struct TrackTiming {
  std::array<double, kNumTrackStages> stage_s{};  // by TrackStage; a stage that did not run: 0
  double decode_s = 0;  // decoding the video, counted inside the stages that read frames
  double total_s = 0;   // the whole of RunTrack
};

struct TrackResult {
  MotionFile motion;      // result.json: frames first..last keyframe (to the video's end with one)
  Trajectory trajectory;  // camera-frame poses of those frames
  BodyModel model{BodyDimensions::ForHeight(1.7)};  // the person, fitted to the keyframes
  PinholeCamera camera;                             // CameraFor(keys, video size)
  KeyframeFit fit;       // per-keyframe fit (facing, measured landmarks, reprojection error)
  bool refined = false;  // the gradient refinement ran
  // The template tracks (template-ik, video tracked): with the refinement, matched along the final
  // refined model with TrackOptions::final_tracks, else along the first (those the second
  // refinement started from); without it, the appearance-only tracks the initial trajectory was
  // built from.
  std::optional<PointTracks> tracks;
  // The output frames' motion on a level floor (result.json's world fields come from it).
  WorldMotion world;
  // kDetector: how the detector's landmarks were lifted onto the model.
  std::optional<DetectorTrajectoryStats> detector;
  std::string summary;     // one line for the user
  FitQuality fit_quality;  // the keyframe fit's RMS against the body's height, and its worst
  TrackTiming timing;
};

// Runs the track job on `video` with keyframes `keys` (read from `keys_path`, named in errors),
// reporting each stage to `progress` when given. Calls options.Check(). Throws InputError:
// unreadable video, a keyframe at or beyond the video's end, a keyframe with too few landmarks to
// fit, a tracked point whose landmarks no keyframe gives, output_frames outside the tracked frames
// (checked before any work).
TrackResult RunTrack(const VideoSource& video,
                     const KeysFile& keys,
                     const std::string& keys_path,
                     const TrackOptions& options = {},
                     const TrackProgress& progress = {});

// The pyramid levels the gradient refinement solves on.
struct RefinementPyramid {
  int levels = 1;        // RefineOptions::pyramid.levels (level 0 is full resolution)
  int finest_level = 0;  // RefineOptions::pyramid.finest_level
};

// Returns the refinement's levels for a body `body_px` pixels tall (its largest extent). The finest
// is `finest_level` when given, else the coarsest level on which the body is still at least
// `finest_body_px` tall (0 when it is smaller at full resolution), below `levels` when that is
// given. The levels are `levels` when given, else enough halvings that the body is at most
// `coarsest_body_px` tall on the coarsest level and at least `min_levels` solved from the finest.
// All within kMaxPyramidLevels.
RefinementPyramid RefinementLevels(double body_px,
                                   double coarsest_body_px,
                                   double finest_body_px,
                                   int min_levels,
                                   std::optional<int> levels = std::nullopt,
                                   std::optional<int> finest_level = std::nullopt);

// Returns CameraFor(keys, width, height), with a focal length for `horizontal_fov_deg` (degrees)
// where keys.json gives no camera and it is set.
PinholeCamera CameraFor(const KeysFile& keys,
                        int width,
                        int height,
                        std::optional<double> horizontal_fov_deg);

// Returns the result.json content for `trajectory` of `model` seen by `camera`: all 20 landmarks in
// pixels and in the camera frame per frame, with `residual`, `confidence` and
// `landmark_confidence` per frame where given (each the same length as the trajectory, or empty).
MotionFile MotionFromTrajectory(
    const BodyModel& model,
    const PinholeCamera& camera,
    const Trajectory& trajectory,
    const std::string& video_name,
    double fps,
    const std::vector<double>& residual = {},
    const std::vector<double>& confidence = {},
    const std::vector<std::array<double, kNumLandmarks>>& landmark_confidence = {});

}  // namespace vmocap
