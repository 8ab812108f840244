// Internal to vmocap/refine (its tests and bench/refine_bench.cc use it too): GradientTracker, one
// frame step of the spatio-temporal gradient method, and what a step reports.
//
// One frame step (GradientTracker::Track). The model carries an appearance: for each surface point,
// the intensity it had in a reference image where its pose is known (the previous tracked frame).
// For the pose P of the target image, every pixel the model covers (rasteriser at the current
// estimate) gives one residual r = E_target(pixel) - appearance(surface point), linearised in the
// increment x as
//   r + grad(E) * d(projection)/dP * J(P) * x = 0                       (METHOD.md eq. 3)
// Solved by Huber-weighted least squares (scale from the residuals' MAD) with a weak prior toward a
// given pose (so unobservable DOFs stay put), iterated Gauss-Newton style and coarse-to-fine over
// an image pyramid; each level rasterises once and moves its surface points with the pose on later
// iterations. The result is then re-aligned on the finest levels against a fixed anchor appearance
// (the pass's keyframe), and optionally the limb angle search restarts it (RefineOptions::
// LimbSearch).
//
// Structure. A part's rigid motion is a twist (v, w) and every pose parameter acting on the part is
// a fixed twist (translation: (e_a, 0); rotation about axis a at joint o: (o x e_a, e_a)). A
// pixel's equation is therefore s . twist with the 6-vector s = (g, P x g), g = J_projection^T
// grad(E). Pixels accumulate only the 6x6 sum of s s^T of their part; each part is scattered into
// the normal equations once per iteration.
//
// Files: gradient_tracker.cc (the step: references, anchor, restart), pixel_equations.cc (the
// per-pixel equations), level_solver.cc (the Gauss-Newton levels), limb_search.cc.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/image/pyramid.h"
#include "vmocap/refine/refine_trajectory.h"
#include "vmocap/render/rasterizer.h"

namespace vmocap {

// Outcome of one frame step (an algorithm outcome, not an error).
struct StepSummary {
  int iterations = 0;          // Gauss-Newton iterations over all levels
  bool converged = false;      // the finest level met solve.convergence_px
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
  // `model`, `camera` (full-resolution intrinsics) and `options` (Check()ed) are copied; parts
  // whose rotation is fully frozen in `mask` (excluded, not measured) are neither rasterised nor
  // used.
  GradientTracker(const BodyModel& model,
                  const PinholeCamera& camera,
                  const DofMask& mask,
                  const RefineOptions& options);

  // Sets the appearance: the model posed as `pose` (camera frame) in the image of `pyramid` (built
  // with at least options.pyramid.levels levels; shared, not copied: keep it unchanged while it is
  // the reference).
  void SetReference(const ImagePyramid& pyramid, const BodyPose& pose);

  // Sets the anchor appearance (options.anchor): the model posed as `pose` in `pyramid` (shared,
  // not copied: keep it unchanged while it is the anchor), e.g. the pass's keyframe.
  void SetAnchor(const ImagePyramid& pyramid, const BodyPose& pose);

  // Estimates the pose in `target` starting from `*pose` (the prediction), pulled weakly toward
  // `prior`, then re-aligns it against the anchor (when set and options.anchor.levels > 0), then
  // tries the limb angle search's restart (options.limb_search.range_deg > 0). With
  // `observations` (the target frame's; kept only during the call) every solve also pulls toward
  // them (Solve::observation_weight; the limb search's restart is still judged by the pixels
  // alone). Writes the estimate to `*pose`; the summary describes the final alignment (the
  // anchor's when kept).
  StepSummary Track(const ImagePyramid& target,
                    const BodyPose& prior,
                    BodyPose* pose,
                    const std::vector<PixelTarget>* observations = nullptr);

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
  // s-vector (pixel_equations.cc).
  void CollectPixels(const ImagePyramid& target, int level, const BodyKinematics& kinematics);
  // Moves the collected surface points to `kinematics` and re-samples the target there (bilinear)
  // without rasterising; drops points that leave the image (pixel_equations.cc).
  void UpdatePixels(const ImagePyramid& target, int level, const BodyKinematics& kinematics);
  // Writes the per-part residuals of the current pixels to `summary` (pixel_equations.cc).
  void SummarizeParts(StepSummary* summary) const;
  int EffectiveLevels(const ImagePyramid& target) const;
  // Adds the equations of `observations` at `kinematics` to the per-part sums of SolveLevels
  // (level_solver.cc); sets has_terms for the parts they fall on.
  void AddObservations(const std::vector<PixelTarget>& observations,
                       const BodyKinematics& kinematics,
                       double level_scale,
                       std::array<Eigen::Matrix<double, 6, 6>, kNumParts>* S,
                       std::array<Eigen::Matrix<double, 6, 1>, kNumParts>* bs,
                       std::array<bool, kNumParts>* has_terms) const;
  // Part `part`'s segment, camera frame, metres: its joint to its end point.
  Eigen::Vector3d Segment(const BodyKinematics& kinematics, int part) const;
  // Each part's segment depth, metres: how far its end lies behind its start (camera z).
  std::array<double, kNumParts> SegmentDepths(const BodyKinematics& kinematics) const;
  // Adds the depth hold's equations (Solve::depth_hold_weight) toward `prior_depth`
  // (SegmentDepths of the prior): each rasterised part's but the waist's (level_solver.cc).
  void AddDepthHold(const BodyKinematics& kinematics,
                    const std::array<double, kNumParts>& prior_depth,
                    double level_scale,
                    std::array<Eigen::Matrix<double, 6, 6>, kNumParts>* S,
                    std::array<Eigen::Matrix<double, 6, 1>, kNumParts>* bs,
                    std::array<bool, kNumParts>* has_terms) const;
  // One coarse-to-fine solve from `*pose` and the anchor re-alignment (Track without the limb
  // angle search).
  StepSummary TrackOnce(const ImagePyramid& target,
                        const BodyPose& prior,
                        const std::vector<PixelTarget>* observations,
                        BodyPose* pose);
  // Turns each limb part of `*pose` to the angle about the optical axis its subtree's pixels fit
  // best at `level` (options.limb_search); returns whether any part turned (limb_search.cc).
  bool SearchLimbAngles(const ImagePyramid& target, int level, BodyPose* pose);
  // Exchanges the reference and the anchor (both stored alike).
  void SwapReferenceAndAnchor();
  // Coarse-to-fine Gauss-Newton from `top_level` down to `bottom_level` against the reference,
  // with `observations` when given (level_solver.cc).
  void SolveLevels(const ImagePyramid& target,
                   const BodyPose& prior,
                   const std::vector<PixelTarget>* observations,
                   int top_level,
                   int bottom_level,
                   BodyPose* pose,
                   StepSummary* summary);

  BodyModel model_;
  PinholeCamera camera_;
  PoseParameterization param_;
  RefineOptions options_;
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

// Blends one frame's forward-pass pose `f` and backward-pass pose `b` (camera frame) at share `t`
// (0 at the forward pass's keyframe, 1 at the backward's), part by part: each pass's weight (1 - t,
// t) times its mean residual over the part's subtree (StepSummary::part_residual) to the power
// -blend.residual_power; subtrees with too few pixels in either pass, and t = 0 or 1, keep the
// plain share (refine_trajectory.cc).
BodyPose BlendPasses(const BodyPose& f,
                     const BodyPose& b,
                     const StepSummary& f_step,
                     const StepSummary& b_step,
                     double t,
                     const RefineOptions::Blend& blend);

}  // namespace vmocap
