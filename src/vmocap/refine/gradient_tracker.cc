// GradientTracker's frame step: the reference and anchor appearances, the coarse-to-fine solve
// with the anchor re-alignment, and the limb search's checked restart.
#include "vmocap/refine/gradient_tracker.h"

#include <algorithm>
#include <ctime>

#include "vmocap/core/error.h"

namespace vmocap {

SubtreeFit SubtreeFitOf(const StepSummary& step) {
  SubtreeFit fit;
  for (int p = 0; p < kNumParts; ++p) {
    fit.residual[p] = step.part_residual[p] * step.part_pixels[p];
    fit.pixels[p] = step.part_pixels[p];
  }
  SumOverSubtrees(&fit.residual);
  SumOverSubtrees(&fit.pixels);
  for (int p = 0; p < kNumParts; ++p) {
    if (fit.pixels[p] > 0) fit.residual[p] /= fit.pixels[p];
  }
  return fit;
}

double ThreadCpuSeconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

GradientTracker::GradientTracker(const BodyModel& model,
                                 const PinholeCamera& camera,
                                 const DofMask& mask,
                                 const RefineOptions& options)
    : model_(model), camera_(camera), param_(mask), options_(options) {
  options.Check();
  VMOCAP_CHECK(camera.IsValid()) << "camera " << camera.width << "x" << camera.height;
  for (int i = 0; i < kNumParts; ++i) {
    const auto& r = mask.rotation[i];
    if (r[0] || r[1] || r[2] || (i == 0 && param_.num_parameters() > 0)) part_mask_ |= 1u << i;
  }
  rasters_.resize(options.pyramid.levels);
  reference_rasters_.resize(options.pyramid.levels);
  anchor_rasters_.resize(options.pyramid.levels);
}

int GradientTracker::EffectiveLevels(const ImagePyramid& target) const {
  return std::min(options_.pyramid.levels, target.num_levels());
}

void GradientTracker::SetReference(const ImagePyramid& pyramid, const BodyPose& pose) {
  reference_ = pyramid;
  reference_pose_ = pose;
  ForwardKinematics(model_, pose, &reference_kinematics_);
  const double start = ThreadCpuSeconds();
  const int levels = std::min(options_.pyramid.levels, pyramid.num_levels());
  for (int l = options_.pyramid.finest_level; l < levels; ++l) {
    rasterizer_.Render(
        model_, reference_kinematics_, LevelCamera(camera_, l), &reference_rasters_[l], part_mask_);
  }
  times_.rasterise_s += (ThreadCpuSeconds() - start);
}

void GradientTracker::SetAnchor(const ImagePyramid& pyramid, const BodyPose& pose) {
  SwapReferenceAndAnchor();
  SetReference(pyramid, pose);
  SwapReferenceAndAnchor();
}

void GradientTracker::SwapReferenceAndAnchor() {
  std::swap(reference_, anchor_);
  std::swap(reference_pose_, anchor_pose_);
  std::swap(reference_kinematics_, anchor_kinematics_);
  std::swap(reference_rasters_, anchor_rasters_);
}

StepSummary GradientTracker::Track(const ImagePyramid& target,
                                   const BodyPose& prior,
                                   BodyPose* pose,
                                   const std::vector<PixelTarget>* observations) {
  if (!observations || observations->empty() || options_.solve.observation_weight <= 0)
    observations = nullptr;
  const StepSummary first = TrackOnce(target, prior, observations, pose);
  if (options_.limb_search.range_deg <= 0 || first.iterations == 0) return first;
  // A limb the solve left in a wrong basin (a forearm swung 20 degrees past the prediction, its
  // pixels on the background) is turned to the angle its pixels fit best, and the step is solved
  // again from there; the second solve is kept when the whole model then fits the anchor (or the
  // reference) better. Deciding on the solved poses, not on the search's own cost: a striped
  // sleeve over a striped shirt fits many angles of the search about equally well (R19).
  const int levels = std::min(EffectiveLevels(target), reference_.num_levels());
  BodyPose restart = *pose;
  if (!SearchLimbAngles(
          target,
          std::min(levels - 1, options_.pyramid.finest_level + options_.limb_search.level_offset),
          &restart))
    return first;
  const StepSummary second = TrackOnce(target, prior, observations, &restart);
  constexpr int kWhole = Index(Part::kWaist);  // the root: its subtree is the whole model
  if (SubtreeFitOf(second).residual[kWhole] >= SubtreeFitOf(first).residual[kWhole]) return first;
  *pose = restart;
  return second;
}

StepSummary GradientTracker::TrackOnce(const ImagePyramid& target,
                                       const BodyPose& prior,
                                       const std::vector<PixelTarget>* observations,
                                       BodyPose* pose) {
  VMOCAP_CHECK(pose != nullptr);
  VMOCAP_CHECK(!reference_rasters_.empty() && reference_.num_levels() > 0) << "SetReference first";
  StepSummary summary;
  if (param_.num_parameters() == 0) return summary;
  const int levels = std::min(EffectiveLevels(target), reference_.num_levels());
  const int finest = options_.pyramid.finest_level;
  if (options_.anchor.levels == 0 || anchor_.num_levels() == 0) {
    SolveLevels(target, prior, observations, levels - 1, finest, pose, &summary);
    SummarizeParts(&summary);  // the finest level's last iteration
    return summary;
  }
  // Re-align against the anchor's appearance on the finest levels (the template update with drift
  // correction of Matthews, Ishikawa and Baker 2004): the previous frame's appearance follows
  // shading and deformation but lets the steps' errors accumulate; the anchor never drifts. The
  // first alignment stops at the anchor's coarsest level, so the full-resolution level is solved
  // once (R14). The anchor's result is kept when it fits the image about as well (inlier
  // fraction), so an aged anchor appearance (a limb turned or hidden since) is ignored.
  const int anchor_top = std::min(levels, finest + options_.anchor.levels) - 1;
  SolveLevels(target, prior, observations, levels - 1, anchor_top, pose, &summary);
  BodyPose anchored = *pose;
  StepSummary anchored_summary;
  SwapReferenceAndAnchor();
  SolveLevels(target, prior, observations, anchor_top, finest, &anchored, &anchored_summary);
  SwapReferenceAndAnchor();
  if (anchored_summary.inlier_fraction >=
      options_.anchor.min_inlier_ratio * summary.inlier_fraction) {
    *pose = anchored;
    anchored_summary.iterations += summary.iterations;
    summary = anchored_summary;
    SummarizeParts(&summary);  // the anchored finest level's last iteration
  } else {
    // The parts' fit to the anchor at the kept pose.
    BodyKinematics kinematics;
    ForwardKinematics(model_, *pose, &kinematics);
    SwapReferenceAndAnchor();
    CollectPixels(target, finest, kinematics);
    SwapReferenceAndAnchor();
    SummarizeParts(&summary);
  }
  return summary;
}

}  // namespace vmocap
