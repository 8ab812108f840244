// The spatio-temporal gradient method (METHOD.md equations 1-3, section "Drift correction"):
// refines an initial trajectory against the video so the posed body model agrees with the images.
//
// One frame step (GradientTracker::Track). The model carries an appearance: for each surface point,
// the intensity it had in a reference image where its pose is known (a keyframe, or the previous
// tracked frame). For the pose P of the target image, every pixel the model covers (rasteriser at
// the current estimate) gives one residual r = E_target(pixel) - appearance(surface point),
// linearised in the increment x as
//   r + grad(E) * d(projection)/dP * J(P) * x = 0                       (METHOD.md eq. 3)
// Solved by robustly weighted least squares (Huber or Tukey, scale from the residuals' MAD) with a
// weak prior toward a given pose (so unobservable DOFs stay put), iterated Gauss-Newton style
// (re-rasterise and re-sample at every iteration) and coarse-to-fine over an image pyramid. The
// result is then re-aligned on the finest levels against a fixed anchor appearance (the pass's
// keyframe), which removes the drift that frame-to-frame appearance accumulates.
//
// Structure. A part's rigid motion is a twist (v, w) and every pose parameter acting on the part is
// a fixed twist (translation: (e_a, 0); rotation about axis a at joint o: (o x e_a, e_a)). A
// pixel's equation is therefore s . twist with the 6-vector s = (g, P x g), g = J_projection^T
// grad(E). Pixels accumulate only the 6x6 sum of s s^T of their part; each part is scattered into
// the normal equations once per iteration.
//
// Drift correction (RefineTrajectory): between consecutive keyframes the interval is tracked
// forward from the start keyframe and backward from the end keyframe and the two are blended, so
// the result passes exactly through every keyframe pose.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/image/pyramid.h"
#include "vmocap/render/rasterizer.h"

namespace vmocap {

class VideoReader;

// Robust loss of the intensity residuals. Huber is the default: on the same measurements as
// AppearanceSource, Tukey gave 1.01 / 0.63 px against Huber's 0.79 / 0.45 px (it drops pixels that
// are merely far off on the coarse levels, before the motion is caught).
enum class RobustLoss {
  kHuber,  // quadratic within 1.345 sigma, linear beyond
  kTukey,  // biweight, zero weight beyond 4.685 sigma (rejects background and occluders completely)
};

// Where a frame step takes the model's appearance from. Measured on the synthetic 640x480 side
// views (perturbed-truth initial trajectory, 1.95 px walk / 3.84 px shelf mean landmark error):
// previous frame 0.79 / 0.45 px mean, 1.82 / 1.43 px p95; keyframe 0.71 / 0.51 px mean but 2.17
// / 2.82 px p95 (shading and self-occlusion of a swinging limb change too much over a pass), so
// kPreviousFrame is the default. Intensities are gray: colour would triple the per-pixel work; it
// was not measured.
enum class AppearanceSource {
  kPreviousFrame,  // the frame just tracked (refreshed every step; follows shading and deformation)
  kKeyframe,  // the keyframe the pass started from (never drifts, but ages with the pose change)
};

// The limb angle search's range when it is asked for (GradientTrackerOptions::limb_search_deg),
// degrees either side of the solved angle.
inline constexpr double kLimbSearchDeg = 30.0;

// The most pyramid levels the gradient tracker solves on: a 128-fold reduction.
inline constexpr int kMaxPyramidLevels = 8;

// Settings of the gradient tracker.
struct GradientTrackerOptions {
  // Coarse-to-fine levels, 1..kMaxPyramidLevels; level 0 is full resolution.
  int pyramid_levels = 4;
  // Finest level solved (1 = stop at half resolution).
  int finest_level = 0;
  // Gauss-Newton iterations per level, at most.
  int max_iterations = 10;
  // A level stops when no DOF moves the image by more than this, pixels of that level.
  double convergence_px = 0.02;
  RobustLoss loss = RobustLoss::kHuber;
  // Lower bound of the residual scale sigma, gray levels.
  double min_robust_scale = 2.0;
  // Prior toward the given pose per squared full-resolution pixel of departure, gray levels squared
  // (one model pixel with a 10 gray/px gradient weighs 100 per squared pixel of motion). With the
  // anchor stage, measured on bench paper's oracle rows, walk / shelf mean 2D error: 1000 -> 1.09 /
  // 6.97 px, 300 -> 0.82 / 6.87, 100 -> 0.74 / 7.08, 30 -> 0.76 / 6.90, 0 -> 1.05 / 7.63; linear +
  // refine walk / shelf 6.36 / 26.1 px at 1000, 6.15 / 20.6 at 100. Without the anchor a weak
  // prior let the steps drift (100: walk 1.92 px, p95 9.7) and a strong one held the shelf's trunk
  // at the initial trajectory's wrong bend (10000: shelf 11.1 px); the anchor bounds the drift, so
  // the prior only has to keep unobservable DOFs put. Trusting the template-ik start more where it
  // was measured (the limb's prior x10 / x100 in frames where its hand or foot was tracked) was
  // tried: tik + refine, start and end keys, jumping jacks 9.00 -> 8.91 / 8.65 px, but the shelf
  // 2.40 -> 3.01 / 6.51 and builtin:wave 0.34 -> 1.69 / 1.59 (a tracked point pins only the limb's
  // end; the IK's elbow and wrist are held with it).
  double prior_weight = 100.0;
  // A part's rotation is solved on the levels where its subtree covers at least this many pixels.
  int min_part_pixels = 40;
  // Rasterise on every iteration (true) or once per level, moving that level's surface points with
  // the pose on later iterations (false: far cheaper; occlusion changes are picked up on the next
  // level).
  bool rasterise_every_iteration = false;
  // Gaussian blur of level 0 before building the pyramid, pixels (0: none).
  double smoothing_sigma_px = 0.0;
  // A point is visible in the reference when nothing is nearer there by more than this, metres.
  double visibility_tolerance_m = 0.03;
  AppearanceSource appearance = AppearanceSource::kPreviousFrame;
  // RefineTrajectory predicts each step's starting pose from the tracked previous frame by
  // w * (the last tracked step's motion: constant velocity) + (1 - w) * (the initial trajectory's
  // motion between the two frames); the first step of a pass uses the initial trajectory's. By
  // measurement (bench paper, 640x480, mean 2D error), w = 0 / 0.5 / 0.75 / 1:
  //   template-ik + refine, walk 4.52 / 1.96 / 2.09 / 1.71 px, shelf 6.93 / 7.14 / 10.0 / 12.6 px;
  //   the same from true tracks, walk 0.78 / 1.06 / 2.49 / 0.98 px, shelf 7.03 / 6.72 / 7.56 /
  //   13.2 px; linear + refine walk 5.59 / 4.64 / - / 1.72 px.
  // Constant velocity overshoots where the shelf's hand accelerates; the initial trajectory's
  // motion carries the template tracks' errors (a foot track that jumps) into every step. Measured
  // again with the retracking and the joint-angle gap interpolation (template-ik + refine, start
  // and end keys, mean px), w = 0.25 / 0.5 / 0.6 / 0.75 / 0.9 / 1: bench paper shelf 2.36 / 2.40 /
  // 2.34 / 2.34 / 5.31 / 5.72, walk 1.23 / 0.79 / 0.76 / 0.75 / 0.82 / 0.82; jumping jacks 6.66 /
  // 5.96 / 5.99 / 5.74 / 5.55 / 5.54 (3D mode, 0.5 / 0.6 / 0.75: 9.88 / 9.40 / 13.00); builtin:wave
  // 0.84 / 0.56 / 0.41 / 0.37 / 0.34 / 0.46; CMU 131_01 walk 16.26 / 15.58 / 15.67 / 15.96 / 16.62
  // / 16.02; rendered at 1920x1440, 0.5 / 0.6 / 0.75, the shelf 7.51 / 7.08 / 7.65 and the walk
  // 2.65 / 2.50 / 1.89. But on the real 12 fps dribble 0.6 sent the right arm (frame 6) and the
  // right leg (frame 11) off into empty space again (examples/real/run.sh; mean residual 17.64 ->
  // 17.77), so 0.5 stays the default. RunTrack uses 1 with the linear initial trajectory, whose
  // motion says nothing of the limbs' swing. Choosing per step the candidate with the lower mean
  // residual did not work (walk linear 3.8-4.7 px, walk true tracks 0.76-2.1 px): the trunk
  // dominates the residual. A weight of its own for a limb in the frames where the template
  // matching lost its hand or foot (the initial trajectory's motion there is interpolated), 0.6 /
  // 0.75 / 0.85 / 1 with 0.5 elsewhere: bench paper walk 1.00 / 0.79 / 0.96 / 0.99, shelf 2.40
  // throughout, builtin:wave 0.39 / 0.37 / 0.36 / 0.42, CMU walk 15.46 / 14.71 / 15.11 / 15.42,
  // jumping jacks 5.02 / 4.87 / 5.05 / 6.76 (the jacks' points at 0.75: 2.61 px / 22.5% wrongly
  // lost). Not kept: no setting helps everywhere, and the walk's swing between neighbouring
  // settings says the 0.75 figures are luck.
  double constant_velocity_weight = 0.5;
  // Levels, finest first, re-solved against the anchor appearance (SetAnchor: RefineTrajectory's
  // pass keyframe) after each step; 0: none. Measured with bench paper's oracle rows (initial
  // trajectory from true tracks, 640x480, prior_weight 1000), mean 2D error walk / shelf: none
  // 2.26 / 7.49 px, 1 level 1.16 / 7.39, 2 levels 1.14 / 7.06, 3 levels 1.39 / 7.05, 4 levels
  // 1.53 / 7.14 (the anchor's aged appearance misleads the coarse levels).
  int anchor_levels = 2;
  // The anchor's result is kept when its inlier fraction is at least this times the step's
  // (walk / shelf, 2 levels: 1.0 -> 1.14 / 7.06 px, 0.9 -> 1.09 / 6.97 px, 0.8 and 0 the same as
  // 0.9: a rejection is rarely needed, and only where the anchor is badly aged).
  double anchor_min_inlier_ratio = 0.9;
  // Forward/backward disagreement that halves a frame's confidence, as a share of the body's
  // standing height in the image (0.01: 3 px for the 300 px tall body of a 640x480 synthetic
  // clip, 10 px for a 1000 px tall person in a 1080x1920 phone video, where a fixed 3 px put
  // every frame of both real clips at 0.02-0.04).
  double agreement_scale_body_fraction = 0.01;
  // RefineTrajectory blends the forward and backward passes part by part: each pass's weight (the
  // distance-to-keyframe share, see refine_trajectory.cc) is multiplied by its mean residual over
  // the part's subtree to the power -blend_residual_power, so the pass whose limb fits the image
  // better carries it (0: distance weights only). Subtrees covering less than
  // blend_min_subtree_fraction of the body's model pixels in either pass (a hand; a limb hidden
  // behind the body) keep the distance weights: too few pixels to tell the passes apart.
  // Measured (vmocap bench paper, 640x480, mean 2D error; template-ik with tracked angles), walk
  // template-ik + refine / linear + refine / shelf template-ik + refine, and the 320x240
  // front-view wave (template-ik + refine): power 0 1.26 / 1.72 / 2.38 / 0.36 px, 2 0.91 / 1.18 /
  // 2.41 / 0.38, 4 0.81 / 1.02 / 2.40 / 0.34, 8 0.94 / 1.01 / 2.37 / 0.34. Weighing each pass by
  // its residual against the previous frame's appearance instead (what the step minimised) made the
  // wave 0.30 -> 0.98 px: a drifted pass carries its drifted appearance along and fits it well.
  // Subtree thresholds 20 / 100 / 300 px at 640x480: shelf 2.83 / 2.37 / 2.42 (the far arm, behind
  // the body, was blended by its few pixels' residual), walk 0.81 / 0.76 / 0.96.
  double blend_residual_power = 4.0;
  double blend_min_subtree_fraction = 0.015;
  // Limb angle search (GradientTracker::Track; off at limb_search_deg 0, the default; `vmocap track
  // --limb-search` sets kLimbSearchDeg): after the coarse-to-fine solve, each limb's upper part and
  // then its lower part is turned about the optical axis at its joint by every multiple of
  // limb_search_step_deg up to +-limb_search_deg, on the level limb_search_level_offset above the
  // finest; an angle whose subtree pixels fit the reference appearance better than the solved one
  // by limb_search_min_gain (Tukey cost at a scale of at least limb_search_min_scale gray levels)
  // is a restart, solved again, and kept when the whole model then fits better. Gradient steps are
  // local: a limb that swings further between two frames than the prediction says ends in the
  // nearest basin, its pixels on the background. Measured (template-ik + refine, start and end
  // keys, mean px; bench paper walk / shelf, builtin:wave, CMU 131_01 walk, jumping jacks): off
  // 0.79 / 2.40 / 0.56 / 15.58 / 5.96; +-30 degrees in 3 degree steps at scale 8, level 1: 0.68 /
  // 2.34 / 0.35 / 15.14 / 5.65; the same at scale 16 0.76 / 2.34 / 0.36 / 16.68 / 4.81, at level 2
  // 0.93 / 2.37 / 0.56 / 16.30 / 5.89, +-60 degrees 0.68 / 2.41 / 0.35 / 16.48 / 5.69. Taking the
  // search's angle without the second solve and its check (the search alone decides) broke the
  // shelf's near arm (2.40 -> 5.55 px): over the striped shirt the striped sleeve fits several
  // angles nearly as well. Choosing limb by limb which solve to keep (by the limb's own residual)
  // instead of the whole model: 0.79 / 2.33 / 0.36 / 17.79 / 5.57. Off by default because of real
  // video: on the 12 fps dribble (examples/real/run.sh) it swung the right arm up into empty space
  // in frame 6 and the left arm out in frame 33 (mean residual 17.64 -> 17.66; requiring the
  // restart to fit 2% / 5% better kept both), and took balance 11.85 -> 12.06 and 51 -> 67 s of
  // CPU. With the wide hand search of the template matching (TemplateTrackerOptions::
  // WideSearchFractionOf) the clips above go off 0.79 / 2.40 / 0.56 / 15.94 / 5.06, on 0.68
  // / 2.34 / 0.35 / 15.67 / 4.94, and the dribble's right arm still swings up in frame 6. Keeping a
  // restart only where each limb it turned then fits within 1.5 / 2.5 times the trunk's residual
  // (so that a limb must fit as the body does, not merely better than before) gave 0.78 / 2.37 /
  // 0.63 / 16.02 / 5.54 and 0.67 / 2.42 / 0.63 / 15.35 / 5.40, and kept the dribble's frame 6 (1.5
  // also swung the left arm out in frame 33 and the right leg in frame 11). The search turns parts
  // about the optical axis only, the planar model's axis: in 3D mode (DofMask::Full3d) it made
  // things worse (jumping jacks 9.88 -> 10.31, CMU 131_01 walk 14.19 -> 15.17), so `vmocap track`
  // refuses --limb-search with --mode 3d. On in RunTrack's first refinement only (the guide of
  // the re-tracking, which the second refinement is rebuilt from): 0.83 / 2.36 / 0.35 / 15.39 /
  // 5.37, the jacks' points 2.70 px / 22.0% wrongly lost -> 2.87 / 21.6%.
  double limb_search_deg = 0.0;
  double limb_search_step_deg = 3.0;
  double limb_search_min_gain = 0.1;
  double limb_search_min_scale = 8.0;
  int limb_search_level_offset = 1;
  // RefineTrajectory runs a keyframe interval's forward and backward passes on two threads; false:
  // one after the other (the result is the same; bench/refine_bench.cc compares the times).
  bool parallel_passes = true;

  // Returns true when the options are usable; otherwise writes the reason to `why` (may be null).
  bool Check(std::string* why) const;
};

// Outcome of one frame step (an algorithm outcome, not an error).
struct StepSummary {
  int iterations = 0;          // Gauss-Newton iterations over all levels
  bool converged = false;      // the finest level met convergence_px
  int num_pixels = 0;          // model pixels with an equation at the finest level
  double residual = 0;         // mean absolute intensity residual at the finest level, gray levels
  double inlier_fraction = 0;  // fraction of those pixels with robust weight >= 0.5
  // Mean absolute residual (gray levels) and pixel count of each part's own pixels (by Part
  // index) at the finest level, against the anchor's appearance when there is one (the final pose
  // measured against the pass's keyframe look, so that two passes compare fairly: the previous
  // frame's appearance follows a drifted pose and fits it well), else as `residual`.
  std::array<double, kNumParts> part_residual{};
  std::array<int, kNumParts> part_pixels{};
};

// Mean absolute residual (gray levels) and pixel count of each part's subtree in one step (the
// Waist's: the whole model).
struct SubtreeFit {
  std::array<double, kNumParts> residual{};
  std::array<int, kNumParts> pixels{};
};

// Returns the fit of every part's subtree from `step`'s per-part residuals and pixel counts.
SubtreeFit SubtreeFitOf(const StepSummary& step);

// CPU time of the calling thread spent in each stage, seconds (accumulated over calls). Thread CPU
// time, not wall time, so the split stays meaningful on a loaded machine.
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

// Returns the calling thread's CPU time, seconds (the clock of TrackerTimes).
double ThreadCpuSeconds();

// The linearised per-pixel equations at one pyramid level, for inspection and tests: residual[i] +
// jacobian.row(i) * x ~ 0 for pixel i (camera-frame surface point `points[i]` on part `parts[i]`).
struct PixelEquations {
  std::vector<Eigen::Vector3d> points;  // camera frame at the linearisation pose, metres
  std::vector<Part> parts;
  std::vector<Eigen::Vector2d>
      reference_pixels;      // where each point is seen in the reference, level pixels
  Eigen::VectorXd residual;  // gray levels
  Eigen::MatrixXd jacobian;  // gray levels per parameter unit (rad or m)
};

// One frame step of the gradient method between a reference image with a known pose and a target
// image. Holds per-level rasters and buffers (allocates nothing per iteration once sized). Not
// thread-safe.
class GradientTracker {
 public:
  // `model`, `camera` (full-resolution intrinsics) are copied; parts whose rotation is fully frozen
  // in `mask` (excluded, not measured) are neither rasterised nor used.
  GradientTracker(const BodyModel& model,
                  const PinholeCamera& camera,
                  const DofMask& mask,
                  const GradientTrackerOptions& options);

  // Sets the appearance: the model posed as `pose` (camera frame) in the image of `pyramid` (built
  // with at least options.pyramid_levels levels; shared, not copied: keep it unchanged while it is
  // the reference).
  void SetReference(const ImagePyramid& pyramid, const BodyPose& pose);

  // Sets the anchor appearance (options.anchor_levels): the model posed as `pose` in `pyramid`
  // (shared, not copied: keep it unchanged while it is the anchor), e.g. the pass's keyframe.
  void SetAnchor(const ImagePyramid& pyramid, const BodyPose& pose);

  // Estimates the pose in `target` starting from `*pose` (the prediction), pulled weakly toward
  // `prior`, then re-aligns it against the anchor (when set and options.anchor_levels > 0), then
  // tries the limb angle search's restart (options.limb_search_deg). Writes the estimate to
  // `*pose`; the summary describes the final alignment (the anchor's when kept).
  StepSummary Track(const ImagePyramid& target, const BodyPose& prior, BodyPose* pose);

  // Returns the equations of every usable model pixel at `level` for the target at `pose` (no
  // weights).
  PixelEquations Linearize(const ImagePyramid& target, int level, const BodyPose& pose);

  const PoseParameterization& parameterization() const { return param_; }
  const TrackerTimes& times() const { return times_; }
  TrackerTimes* mutable_times() { return &times_; }
  // Bit i set: part i is rasterised and used.
  std::uint32_t part_mask() const { return part_mask_; }

 private:
  // One usable model pixel: its part, residual (gray levels) and s-vector (g, P x g) of the file
  // comment.
  struct Pixel {
    std::int16_t x, y;  // level pixel where the point was rasterised
    int part;
    float local[3];    // the surface point in the part's frame, metres
    float appearance;  // its intensity in the reference, gray levels
    float residual;    // target intensity at the point's current projection minus appearance
    float s[6];
  };
  // Rasterises the model at `kinematics` on `level` and collects each usable pixel's residual and
  // s-vector.
  void CollectPixels(const ImagePyramid& target, int level, const BodyKinematics& kinematics);
  // Moves the collected surface points to `kinematics` and re-samples the target there (bilinear)
  // without rasterising; drops points that leave the image.
  void UpdatePixels(const ImagePyramid& target, int level, const BodyKinematics& kinematics);
  int EffectiveLevels(const ImagePyramid& target) const;
  // One coarse-to-fine solve from `*pose` and the anchor re-alignment (Track without the limb
  // angle search).
  StepSummary TrackOnce(const ImagePyramid& target, const BodyPose& prior, BodyPose* pose);
  // Turns each limb part of `*pose` to the angle about the optical axis its subtree's pixels fit
  // best at `level` (options.limb_search_*); returns whether any part turned.
  bool SearchLimbAngles(const ImagePyramid& target, int level, BodyPose* pose);
  // Exchanges the reference and the anchor (both stored alike).
  void SwapReferenceAndAnchor();
  // Writes the per-part residuals of the current pixels (CollectPixels) to `summary`.
  void SummarizeParts(StepSummary* summary) const;
  // Coarse-to-fine Gauss-Newton from `top_level` down to `bottom_level` against the reference.
  void SolveLevels(const ImagePyramid& target,
                   const BodyPose& prior,
                   int top_level,
                   int bottom_level,
                   BodyPose* pose,
                   StepSummary* summary);

  BodyModel model_;
  PinholeCamera camera_;
  PoseParameterization param_;
  GradientTrackerOptions options_;
  std::uint32_t part_mask_ = 0;
  Rasterizer rasterizer_;
  std::vector<PartRaster> rasters_, reference_rasters_;
  ImagePyramid reference_;
  BodyPose reference_pose_;
  BodyKinematics reference_kinematics_;
  // The anchor appearance (SetAnchor), stored like the reference.
  ImagePyramid anchor_;
  BodyPose anchor_pose_;
  BodyKinematics anchor_kinematics_;
  std::vector<PartRaster> anchor_rasters_;
  std::vector<Pixel> pixels_;
  std::vector<float> scratch_;
  TrackerTimes times_;
};

// Returns the parameter increment x (for `param`) with param.Apply(from, x) ~ to: exact for the
// root translation and for rotations whose axes are all active, the active components otherwise.
Eigen::VectorXd PoseOffset(const PoseParameterization& param,
                           const BodyModel& model,
                           const BodyPose& from,
                           const BodyPose& to);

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

// Blends one frame's forward-pass pose `f` and backward-pass pose `b` (camera frame) at share `t`
// (0 at the forward pass's keyframe, 1 at the backward's), part by part: each pass's weight (1 - t,
// t) times its mean residual over the part's subtree (StepSummary::part_residual) to the power
// -options.blend_residual_power; subtrees with too few pixels in either pass, and t = 0 or 1,
// keep the plain share.
BodyPose BlendPasses(const BodyPose& f,
                     const BodyPose& b,
                     const StepSummary& f_step,
                     const StepSummary& b_step,
                     double t,
                     const GradientTrackerOptions& options);

// Called after each tracked frame step with (steps done, steps total), one call at a time but not
// always from the caller's thread (the forward and backward passes run on two threads); it may
// throw to cancel the refinement.
using RefineProgress = std::function<void(int done, int total)>;

// Refines `initial` (camera-frame poses for frames first..last, keyframes included, keyframe poses
// exact) against `video`: each interval between consecutive `keyframes` is tracked forward and
// backward (each step predicted as options.constant_velocity_weight says) and blended; frames
// before the first or after the last keyframe are tracked from the nearest keyframe only. The two
// passes of an interval run on two threads (options.parallel_passes); the result does not depend
// on it. Frames are read once, in order; only the current interval's gray frames are held. With
// fewer than one keyframe in range the initial trajectory is returned.
RefinedTrajectory RefineTrajectory(VideoReader& video,
                                   const BodyModel& model,
                                   const PinholeCamera& camera,
                                   const DofMask& mask,
                                   const Trajectory& initial,
                                   const std::vector<int>& keyframes,
                                   const GradientTrackerOptions& options,
                                   const RefineProgress& progress = {});

}  // namespace vmocap
