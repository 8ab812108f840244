// The refinement's public header: RefineTrajectory refines an initial trajectory against the video
// with the spatio-temporal gradient method (METHOD.md equations 1-3, "Drift correction").
//
// Method. Between consecutive keyframes the interval is tracked forward from the start keyframe and
// backward from the end keyframe, one frame step at a time, and the two passes are blended, so the
// result passes exactly through every keyframe pose. A frame step moves the body model from its
// predicted pose until the image under its pixels matches the model's appearance in the previous
// frame (robust Gauss-Newton, coarse to fine over an image pyramid), then re-aligns it on the
// finest levels against the pass's keyframe (the anchor), which removes the drift that
// frame-to-frame appearance accumulates. The frame step itself is GradientTracker
// (gradient_tracker.h, internal to this module).
//
// Conventions. Poses are camera-frame BodyPoses (body/body_model.h); pixels are full-resolution
// image pixels unless a field says "level pixels"; intensities are gray levels 0..255. The measured
// reasons for the defaults are in docs/experiments/refinement.md (entries R1, R2, ...).
#pragma once

#include <functional>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/ik/dls_ik.h"

namespace vmocap {

class VideoReader;

// The most pyramid levels the refinement solves on: a 128-fold reduction.
inline constexpr int kMaxPyramidLevels = 8;

// The limb angle search's range when it is asked for (`vmocap track --limb-search`), degrees either
// side of the solved angle (docs/experiments/refinement.md#R19).
inline constexpr double kLimbSearchDeg = 30.0;

// Settings of RefineTrajectory. Check() throws through VMOCAP_CHECK (a programming error) naming
// the first unusable field and its value.
struct RefineOptions {
  // The image pyramid the frame steps solve on, coarse to fine.
  struct Pyramid {
    // Levels built, 1..kMaxPyramidLevels; level 0 is full resolution. RunTrack deepens the pyramid
    // with the body's size in the image (pipeline/track_pipeline.h, RefinementLevels).
    int levels = 4;
    // Finest level solved, 0..levels-1 (1: stop at half resolution).
    int finest_level = 0;
    void Check() const;
  };
  // The Gauss-Newton solve of one frame step.
  struct Solve {
    // Gauss-Newton iterations per level, at most.
    int max_iterations = 10;
    // A level stops when no parameter moves the image by more than this, pixels of that level.
    double convergence_px = 0.02;
    // Lower bound of the Huber loss's residual scale sigma, gray levels (R1).
    double min_robust_scale = 2.0;
    // Pull toward the initial trajectory's pose, gray levels squared per squared full-resolution
    // pixel of departure: weak, so it only keeps unobservable DOFs put (R5, R6, R7).
    double prior_weight = 100.0;
    // A part's rotation is solved on the levels where its subtree covers at least this many
    // pixels (held on coarser levels, where a few blurred pixels could throw it off).
    int min_part_pixels = 40;
    // A surface point is visible in the reference when nothing is nearer there by more than this,
    // metres (parts overlap at the joints, so the depth decides, not the part).
    double visibility_tolerance_m = 0.03;
    // Pull of a frame's observations (FrameObservations: a detector's landmarks), gray levels
    // squared per squared full-resolution pixel of an observation's error at weight 1; beyond
    // observation_huber_px the pull grows linearly (Huber), so a landmark on the wrong limb cannot
    // drag the model.
    double observation_weight = 1000.0;  // docs/experiments/refinement.md#R25
    double observation_huber_px = 30.0;
    // Pull of each part's segment toward the depth its end has behind its start in the prior
    // pose, gray levels squared per squared full-resolution pixel of depth difference (times f/z):
    // holds what the image gradients hardly see in 3D (0: off; R25).
    double depth_hold_weight = 0.0;
    void Check() const;
  };
  // Re-alignment of each step against the pass's keyframe appearance (the anchor), which bounds
  // the drift of frame-to-frame appearance (Matthews, Ishikawa and Baker 2004).
  struct Anchor {
    // Finest levels re-solved against the anchor after each step, 0..pyramid.levels; 0: none. Two:
    // an aged anchor appearance misleads the coarser levels (R12, R14).
    int levels = 2;
    // The anchored pose is kept when its inlier fraction is at least this times the step's, so an
    // aged anchor (a limb turned or hidden since) is ignored (R13).
    double min_inlier_ratio = 0.9;
    void Check() const;
  };
  // Limb angle search: after the solve each limb's upper, then lower part is turned about the
  // optical axis at its joint; a better-fitting angle restarts the solve, which is kept when the
  // whole model then fits better (gradient steps are local; a fast swing ends in the wrong basin).
  struct LimbSearch {
    // Degrees either side of the solved angle; 0: off, the default, because on real video it
    // swung arms into empty space (R19-R23). `vmocap track --limb-search` sets kLimbSearchDeg.
    double range_deg = 0.0;
    // Angle step of the search, degrees (> 0).
    double step_deg = 3.0;
    // A turned angle is a restart when its cost is below (1 - min_gain) times the solved angle's,
    // 0..1 exclusive.
    double min_gain = 0.1;
    // Lower bound of the search cost's residual scale, gray levels: at the solve's 2 gray-level
    // floor a limb a pixel off is all outliers and the search lands on stripe aliases (R19).
    double min_scale = 8.0;
    // The search runs this many levels above the finest solved level (>= 0; 1: half the finest
    // level's resolution, R19).
    int level_offset = 1;
    void Check() const;
  };
  // How the forward and backward passes of an interval are blended.
  struct Blend {
    // Each pass's distance-to-keyframe weight is multiplied, part by part, by its mean residual
    // over the part's subtree to this power, negated, so the pass whose limb fits the keyframe's
    // look better carries it (>= 0; 0: distance weights only; R16, R18).
    double residual_power = 4.0;
    // Subtrees covering less than this share of the body's model pixels in either pass (a hand, a
    // hidden limb) keep the distance weights: too few pixels to tell the passes apart (0..1, R17).
    double min_subtree_fraction = 0.015;
    void Check() const;
  };

  Pyramid pyramid;
  Solve solve;
  Anchor anchor;
  LimbSearch limb_search;
  Blend blend;
  // Each step starts from the previous tracked pose moved by w * (the last tracked step's motion)
  // + (1 - w) * (the initial trajectory's motion between the two frames), 0..1; a pass's first
  // step uses the initial trajectory's. RunTrack sets 1 for a linear initial trajectory (R8-R11).
  double constant_velocity_weight = 0.5;
  // Forward/backward disagreement that halves a frame's confidence, as a share of the body's
  // standing height in the image (> 0; 0.01: 3 px for a 300 px tall body, R15).
  double agreement_scale_body_fraction = 0.01;
  // Run an interval's forward and backward passes at once on two threads; false: one after the
  // other, with the same result and less memory (R24).
  bool parallel_passes = true;

  void Check() const;
};

// Per frame of a trajectory (index: frame - first_frame), that frame's soft 2D observations of
// model points, e.g. a detector's landmarks (ik/dls_ik.h's PixelTarget: full-resolution pixels,
// weight >= 0 such as the detector's score): each frame step pulls the points' projections toward
// them beside the image gradients (Solve::observation_weight times the weight).
using FrameObservations = std::vector<std::vector<PixelTarget>>;

// CPU time of the refinement's stages, seconds (accumulated over calls). Thread CPU time, not wall
// time, so the split stays meaningful on a loaded machine.
struct TrackerTimes {
  double pyramid_s = 0, rasterise_s = 0, accumulate_s = 0, solve_s = 0;
  double limb_search_s = 0;  // the limb angle search's own evaluations (its rasterising and the
                             // restart's solve count in the other stages)
  // Adds `other`'s times (e.g. the other thread's pass).
  TrackerTimes& operator+=(const TrackerTimes& other) {
    pyramid_s += other.pyramid_s;
    rasterise_s += other.rasterise_s;
    accumulate_s += other.accumulate_s;
    solve_s += other.solve_s;
    limb_search_s += other.limb_search_s;
    return *this;
  }
};

// A refined trajectory with per-frame quality.
struct RefinedTrajectory {
  Trajectory trajectory;         // camera-frame poses, same frames as the initial trajectory
  std::vector<double> residual;  // per frame: mean absolute intensity residual, gray levels
  std::vector<double>
      confidence;  // per frame, 0..1 (1 at keyframes); low where a keyframe would help
  std::vector<double>
      disagreement_px;  // per frame: forward vs backward pass, mean landmark distance, px
  int steps = 0, steps_not_converged = 0;
  double mean_residual = 0, mean_confidence = 0;
  TrackerTimes times;  // CPU time summed over both passes' threads (can exceed the wall time)
};

// Called after each tracked frame step with (steps done, steps total), one call at a time but not
// always from the caller's thread (the forward and backward passes run on two threads); it may
// throw to cancel the refinement.
using RefineProgress = std::function<void(int done, int total)>;

// Refines `initial` (camera-frame poses for frames first..last, keyframes included, keyframe poses
// exact) against `video` for `model` seen by `camera`, moving only the DOFs `mask` leaves free:
// each interval between consecutive `keyframes` is tracked forward and backward and blended;
// frames before the first or after the last keyframe are tracked from the nearest keyframe only.
// The result does not depend on options.parallel_passes. Frames are read once, in order, by the
// keyframe-interval sweep (video/keyframe_sweep.h): only the current interval's gray frames are
// held (one frame after the last keyframe). With no keyframe in range the initial trajectory is
// returned with confidence 0. With `observations` (one entry per frame of `initial`, VMOCAP_CHECK)
// each frame step also pulls toward that frame's. Throws what `video` throws for an undecodable
// frame.
RefinedTrajectory RefineTrajectory(VideoReader& video,
                                   const BodyModel& model,
                                   const PinholeCamera& camera,
                                   const DofMask& mask,
                                   const Trajectory& initial,
                                   const std::vector<int>& keyframes,
                                   const RefineOptions& options,
                                   const RefineProgress& progress = {},
                                   const FrameObservations* observations = nullptr);

}  // namespace vmocap
