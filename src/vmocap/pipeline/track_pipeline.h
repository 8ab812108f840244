// The whole track job as a library function (the `vmocap track` command and the web editor use it):
// fit the body model to the keyframes, build the initial trajectory (linear interpolation, or
// template matching + IK), refine it with the spatio-temporal gradient method, and express the
// result as the contract's result.json (../shared/docs/CONTRACT.md). The video is streamed, never
// held whole.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/refine/refine_trajectory.h"
#include "vmocap/track/template_tracker.h"
#include "vmocap/trajectory/keyframe_fit.h"
#include "vmocap/trajectory/template_ik.h"

namespace vmocap {

// The initial trajectory the refinement starts from.
enum class InitialTrajectoryKind {
  kLinear,      // keyframe poses interpolated (paper 2.2); one keyframe: its pose held
  kTemplateIk,  // template tracks of head, hands and feet + inverse kinematics (paper 3)
};

// One sample of a given (not tracked) point: TrackOptions::given_tracks.
struct GivenTrackSample {
  Eigen::Vector2d position;  // pixels
  double angle_rad = 0;      // image angle of the anchor segment, atan2(dy, dx), y down
};

// Returns the kind named "linear" or "template-ik"; throws InputError (place `place`) otherwise.
InitialTrajectoryKind ParseInitialTrajectory(const std::string& name,
                                             const std::string& place = "--init");
// Returns the motion mode named "planar" or "3d"; throws InputError (place `place`) otherwise.
MotionMode ParseMotionMode(const std::string& name, const std::string& place = "--mode");

// Options of RunTrack.
struct TrackOptions {
  InitialTrajectoryKind init = InitialTrajectoryKind::kTemplateIk;
  bool refine = true;                     // run the gradient refinement
  MotionMode mode = MotionMode::kPlanar;  // the paper's planar motion, or general 3D (IK and
                                          // refinement; keyframes are fitted planar either way)
  KeyframeFitOptions fit;
  TemplateTrackerOptions tracker;  // template matching of head, hands and feet (template-ik)
  // The gradient refinement; with the linear initial trajectory its constant_velocity_weight is
  // always 1.
  RefineOptions refinement;
  // The refinement's pyramid gets more levels than refinement.pyramid.levels where needed for the
  // body (its largest extent over the fitted keyframes) to be at most this tall on the coarsest
  // level, pixels: a large image moves the body by more pixels a frame (RefinementLevels).
  double coarsest_level_body_px = 64;
  // The refinement stops at the coarsest level where the body is still at least this tall, pixels
  // (level 0, full resolution, for a smaller body): finer levels of a large body add pixels, time
  // and memory but no accuracy (RefinementLevels; measured in track_pipeline.cc).
  double finest_level_body_px = 400;
  // Replaces template matching (template-ik only) when set: where `point`'s anchor is in `frame`
  // (pixels) and its segment's image angle (radians, as PointTrack::angle_rad), or nullopt where
  // unknown. For reference experiments with a perfect tracker (e.g. the ground truth's anchors);
  // empty: the video is tracked.
  std::function<std::optional<GivenTrackSample>(TrackedPoint point, int frame)> given_tracks;
  // template-ik with refinement: match the templates again along the refined model
  // (TrackPointsAlongGuide: near where the model puts each point, lost where the model says other
  // parts cover it) and rebuild the initial trajectory and the refinement from those tracks.
  bool retrack = true;
};

// The most threads the track job uses: the forward and backward passes of the template matching and
// of the refinement run at once.
inline constexpr int kMaxTrackThreads = 2;
// Sets `options` to use `threads` threads (1: every pass one after the other; the results are the
// same either way). `threads` is 1..kMaxTrackThreads (VMOCAP_CHECK).
void UseThreads(int threads, TrackOptions* options);

// The pyramid levels the gradient refinement solves on.
struct RefinementPyramid {
  int levels = 1;        // RefineOptions::Pyramid::levels (level 0 is full resolution)
  int finest_level = 0;  // RefineOptions::Pyramid::finest_level
};

// Returns the refinement's levels for a body `body_px` pixels tall (its largest extent): the finest
// is the coarsest level on which the body is still at least `finest_body_px` tall (0 when it is
// smaller at full resolution), never finer than `min_finest_level`; at least `min_levels` levels
// are solved from there, and enough halvings are made that the body is at most `coarsest_body_px`
// tall on the coarsest level (all within kMaxPyramidLevels).
RefinementPyramid RefinementLevels(double body_px,
                                   double coarsest_body_px,
                                   double finest_body_px,
                                   int min_levels,
                                   int min_finest_level = 0);

// Progress of RunTrack: `stage` ("fit", "track", "initial", "refine", "output"; "retrack" between
// the two refinement passes of template-ik with TrackOptions::retrack, whose frames "refine"
// counts as one run) and its steps done
// of total (frames for the per-frame stages). A callback may throw to cancel the job.
using TrackProgress = std::function<void(const std::string& stage, int done, int total)>;

// What RunTrack produces.
struct TrackResult {
  MotionFile motion;      // result.json: frames first..last keyframe (to the video's end with one)
  Trajectory trajectory;  // camera-frame poses of those frames
  BodyModel model{BodyDimensions::ForHeight(1.7)};  // the person, fitted to the keyframes
  PinholeCamera camera;                             // CameraFor(keys, video size)
  KeyframeFit fit;       // per-keyframe fit (facing, measured landmarks, reprojection error)
  bool refined = false;  // the gradient refinement ran
  // The template tracks (template-ik, video tracked): with TrackOptions::retrack, matched along
  // the final refined model (the second refinement started from those along the first); else the
  // appearance-only tracks the initial trajectory was built from.
  std::optional<PointTracks> tracks;
  std::string summary;  // one line for the user
};

// Runs the track job on `video` with keyframes `keys` (read from `keys_path`, named in errors).
// Throws InputError: unreadable video, a keyframe at or beyond the video's end, a keyframe with too
// few landmarks to fit, a tracked point whose landmarks no keyframe gives.
TrackResult RunTrack(const std::filesystem::path& video,
                     const KeysFile& keys,
                     const std::string& keys_path,
                     const TrackOptions& options = {},
                     const TrackProgress& progress = {});

// Returns the result.json content for `trajectory` of `model` seen by `camera`: all 20 landmarks in
// pixels and in the camera frame per frame, with `residual` and `confidence` per frame where given
// (same length as the trajectory, or empty).
MotionFile MotionFromTrajectory(const BodyModel& model,
                                const PinholeCamera& camera,
                                const Trajectory& trajectory,
                                const std::string& video_name,
                                double fps,
                                const std::vector<double>& residual = {},
                                const std::vector<double>& confidence = {});

}  // namespace vmocap
