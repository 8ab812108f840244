// RefineTrajectory: drift correction over keyframe intervals (METHOD.md "Drift correction with
// keyframes") with GradientTracker's frame steps on the keyframe-interval sweep; BlendPasses and
// RefineOptions::Check.
#include "vmocap/refine/refine_trajectory.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <utility>

#include "vmocap/core/error.h"
#include "vmocap/image/gray.h"
#include "vmocap/refine/gradient_tracker.h"
#include "vmocap/video/keyframe_sweep.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

// The result of tracking one pass from a keyframe: poses and step outcomes for each frame after it.
struct Pass {
  std::vector<BodyPose> poses;  // poses[i]: frame at offset i from the start, in the pass's order
  std::vector<StepSummary> steps;  // steps[i] for poses[i]; steps[0] is the keyframe (default)
};

// Mean image distance (pixels) between the landmarks of two poses.
double LandmarkDistancePx(const BodyModel& model,
                          const PinholeCamera& camera,
                          const BodyPose& a,
                          const BodyPose& b) {
  const std::array<double, kNumLandmarks> d = LandmarkDistancesPx(model, camera, a, b);
  return std::accumulate(d.begin(), d.end(), 0.0) / kNumLandmarks;
}

// Tracks one pass at a time from a keyframe, frame step by frame step, into a Pass.
class IntervalRefiner {
 public:
  IntervalRefiner(const BodyModel& model,
                  const PinholeCamera& camera,
                  const DofMask& mask,
                  const Trajectory& initial,
                  const RefineOptions& options,
                  const FrameObservations* observations)
      : model_(model),
        initial_(initial),
        options_(options),
        observations_(observations),
        tracker_(model, camera, mask, options) {}

  // Starts a pass into `*pass` at keyframe `frame` (gray image `image`), from its initial pose.
  void Start(int frame, const cv::Mat& image, Pass* pass) {
    pass_ = pass;
    *pass = Pass();
    pass->poses.push_back(initial_.at(frame));
    pass->steps.emplace_back();
    BuildPyramid(image, &reference_);
    tracker_.SetReference(reference_, pass->poses[0]);
    if (options_.anchor.levels > 0) {
      BuildPyramid(image, &anchor_);  // its own buffers: reference_ and target_ are rebuilt
      tracker_.SetAnchor(anchor_, pass->poses[0]);
    }
    previous_frame_ = frame;
  }

  // Tracks the pass into frame `frame` (gray image `image`), the next in the pass's order.
  void Step(int frame, const cv::Mat& image) {
    Pass& pass = *pass_;
    const size_t i = pass.poses.size();
    BuildPyramid(image, &target_);
    const BodyPose& initial_previous = initial_.at(previous_frame_);
    const BodyPose& initial_here = initial_.at(frame);
    // Predict: the initial trajectory's motion and the last tracked step's, weighted.
    const PoseParameterization& param = tracker_.parameterization();
    Eigen::VectorXd motion = PoseOffset(param, model_, initial_previous, initial_here);
    const double w = options_.constant_velocity_weight;
    if (i >= 2 && w > 0) {
      motion =
          w * PoseOffset(param, model_, pass.poses[i - 2], pass.poses[i - 1]) + (1 - w) * motion;
    }
    BodyPose pose = param.Apply(pass.poses.back(), motion);
    const std::vector<PixelTarget>* seen =
        observations_ ? &(*observations_)[frame - initial_.first_frame] : nullptr;
    pass.steps.push_back(tracker_.Track(target_, initial_here, &pose, seen));
    pass.poses.push_back(pose);
    // The appearance is the frame just tracked (R2).
    std::swap(reference_, target_);
    tracker_.SetReference(reference_, pose);
    previous_frame_ = frame;
  }

  const TrackerTimes& times() const { return tracker_.times(); }

 private:
  void BuildPyramid(const cv::Mat& gray, ImagePyramid* pyramid) {
    const double start = ThreadCpuSeconds();
    pyramid->Build(gray, options_.pyramid.levels);
    tracker_.mutable_times()->pyramid_s += ThreadCpuSeconds() - start;
  }

  const BodyModel& model_;
  const Trajectory& initial_;
  RefineOptions options_;
  const FrameObservations* observations_;
  GradientTracker tracker_;
  ImagePyramid reference_, target_, anchor_;
  Pass* pass_ = nullptr;
  int previous_frame_ = 0;
};

}  // namespace

void RefineOptions::Pyramid::Check() const {
  VMOCAP_CHECK(levels >= 1 && levels <= kMaxPyramidLevels)
      << "pyramid.levels " << levels << " (expected 1.." << kMaxPyramidLevels << ")";
  VMOCAP_CHECK(finest_level >= 0 && finest_level < levels)
      << "pyramid.finest_level " << finest_level
      << " (expected 0..pyramid.levels-1 = " << levels - 1 << ")";
}

void RefineOptions::Solve::Check() const {
  VMOCAP_CHECK(max_iterations >= 1) << "solve.max_iterations " << max_iterations;
  VMOCAP_CHECK(convergence_px > 0) << "solve.convergence_px " << convergence_px;
  VMOCAP_CHECK(min_robust_scale > 0) << "solve.min_robust_scale " << min_robust_scale;
  VMOCAP_CHECK(prior_weight >= 0) << "solve.prior_weight " << prior_weight;
  VMOCAP_CHECK(min_part_pixels >= 0) << "solve.min_part_pixels " << min_part_pixels;
  VMOCAP_CHECK(visibility_tolerance_m > 0)
      << "solve.visibility_tolerance_m " << visibility_tolerance_m;
  VMOCAP_CHECK(observation_weight >= 0) << "solve.observation_weight " << observation_weight;
  VMOCAP_CHECK(observation_huber_px > 0) << "solve.observation_huber_px " << observation_huber_px;
  VMOCAP_CHECK(depth_hold_weight >= 0) << "solve.depth_hold_weight " << depth_hold_weight;
}

void RefineOptions::Anchor::Check() const {
  VMOCAP_CHECK(levels >= 0) << "anchor.levels " << levels;
  VMOCAP_CHECK(min_inlier_ratio >= 0) << "anchor.min_inlier_ratio " << min_inlier_ratio;
}

void RefineOptions::LimbSearch::Check() const {
  VMOCAP_CHECK(range_deg >= 0) << "limb_search.range_deg " << range_deg;
  VMOCAP_CHECK(step_deg > 0) << "limb_search.step_deg " << step_deg;
  VMOCAP_CHECK(min_gain >= 0 && min_gain < 1) << "limb_search.min_gain " << min_gain;
  VMOCAP_CHECK(min_scale >= 0) << "limb_search.min_scale " << min_scale;
  VMOCAP_CHECK(level_offset >= 0) << "limb_search.level_offset " << level_offset;
}

void RefineOptions::Blend::Check() const {
  VMOCAP_CHECK(residual_power >= 0) << "blend.residual_power " << residual_power;
  VMOCAP_CHECK(min_subtree_fraction >= 0 && min_subtree_fraction <= 1)
      << "blend.min_subtree_fraction " << min_subtree_fraction;
}

void RefineOptions::Check() const {
  pyramid.Check();
  solve.Check();
  anchor.Check();
  VMOCAP_CHECK(anchor.levels <= pyramid.levels)
      << "anchor.levels " << anchor.levels
      << " (expected at most pyramid.levels = " << pyramid.levels << ")";
  limb_search.Check();
  blend.Check();
  VMOCAP_CHECK(constant_velocity_weight >= 0 && constant_velocity_weight <= 1)
      << "constant_velocity_weight " << constant_velocity_weight;
  VMOCAP_CHECK(agreement_scale_body_fraction > 0)
      << "agreement_scale_body_fraction " << agreement_scale_body_fraction;
}

BodyPose BlendPasses(const BodyPose& f,
                     const BodyPose& b,
                     const StepSummary& f_step,
                     const StepSummary& b_step,
                     double t,
                     const RefineOptions::Blend& blend) {
  blend.Check();
  if (blend.residual_power <= 0 || t <= 0 || t >= 1) return InterpolatePoses(f, b, t);
  const SubtreeFit ff = SubtreeFitOf(f_step), bf = SubtreeFitOf(b_step);
  const double min_pixels = blend.min_subtree_fraction * std::min(ff.pixels[0], bf.pixels[0]);
  std::array<double, kNumParts> share;
  for (int p = 0; p < kNumParts; ++p) {
    share[p] = t;
    if (ff.pixels[p] < min_pixels || bf.pixels[p] < min_pixels) continue;
    const double wf = (1 - t) * std::pow(std::max(ff.residual[p], 1e-6), -blend.residual_power);
    const double wb = t * std::pow(std::max(bf.residual[p], 1e-6), -blend.residual_power);
    share[p] = wb / (wf + wb);
  }
  return InterpolatePoses(f, b, share);
}

RefinedTrajectory RefineTrajectory(VideoReader& video,
                                   const BodyModel& model,
                                   const PinholeCamera& camera,
                                   const DofMask& mask,
                                   const Trajectory& initial,
                                   const std::vector<int>& keyframes,
                                   const RefineOptions& options,
                                   const RefineProgress& progress,
                                   const FrameObservations* observations) {
  options.Check();
  VMOCAP_CHECK(!initial.poses.empty());
  VMOCAP_CHECK(!observations || observations->size() == initial.poses.size())
      << observations->size() << " frames of observations for " << initial.poses.size();
  VMOCAP_CHECK(initial.first_frame >= 0 && initial.last_frame() < video.num_frames())
      << "frames " << initial.first_frame << ".." << initial.last_frame() << " of "
      << video.num_frames();
  const int first = initial.first_frame, last = initial.last_frame();
  const int num_frames = last - first + 1;

  RefinedTrajectory out;
  out.trajectory = initial;
  out.residual.assign(num_frames, 0.0);
  out.confidence.assign(num_frames, 1.0);
  out.disagreement_px.assign(num_frames, 0.0);

  const std::vector<int> keys = KeyframesInRange(first, last, keyframes);
  if (keys.empty()) {
    out.confidence.assign(num_frames, 0.0);
    out.mean_confidence = 0;
    return out;
  }
  // Runs of adjacent keyframes leave nothing to track between them.
  const std::vector<SweepInterval> intervals =
      KeyframeIntervals(first, last, keys, /*skip_adjacent=*/true);
  // The disagreement that halves a frame's confidence, in pixels: a share of the body's standing
  // height as seen at the first keyframe, so the same motion gets the same confidence at any
  // resolution or distance.
  const double root_depth_m = std::max(initial.at(keys.front()).root_position.z(), 1e-3);
  const double agreement_scale_px = std::max(
      1e-6, options.agreement_scale_body_fraction * model.height() * camera.fy / root_depth_m);

  // One refiner per direction when the forward and backward passes of an interval run at once
  // (each holds its pyramids and raster buffers); one for both otherwise.
  IntervalRefiner forward_refiner(model, camera, mask, initial, options, observations);
  std::optional<IntervalRefiner> second_refiner;
  if (options.parallel_passes)
    second_refiner.emplace(model, camera, mask, initial, options, observations);
  IntervalRefiner& backward_refiner = second_refiner ? *second_refiner : forward_refiner;
  Pass forward, backward;

  SweepPasses<cv::Mat> passes;
  passes.decode = [](const cv::Mat& bgr, cv::Mat* gray) { ToGray8(bgr, gray); };
  passes.start_forward = [&](const SweepInterval& s, const cv::Mat& image) {
    forward_refiner.Start(s.begin, image, &forward);
  };
  passes.step_forward = [&](int frame, const cv::Mat& image) {
    forward_refiner.Step(frame, image);
  };
  passes.start_backward = [&](const SweepInterval& s, const cv::Mat& image) {
    backward_refiner.Start(s.end, image, &backward);
  };
  passes.step_backward = [&](int frame, const cv::Mat& image) {
    backward_refiner.Step(frame, image);
  };
  passes.finish = [&](const SweepInterval& s) {
    const int n = s.end - s.begin + 1;
    for (int i = 0; i < n; ++i) {
      const int frame = s.begin + i;
      const bool is_key = std::binary_search(keys.begin(), keys.end(), frame);
      if (is_key) continue;  // keyframe poses are exact
      const int index = frame - first;
      if (s.forward && s.backward) {
        const BodyPose& f = forward.poses[i];
        const BodyPose& b = backward.poses[n - 1 - i];
        const StepSummary& fs = forward.steps[i];
        const StepSummary& bs = backward.steps[n - 1 - i];
        // Blend weight: linear in the distance to the two keyframes. Each pass drifts roughly in
        // proportion to the steps taken since its keyframe, so weighting by the distance to the
        // other keyframe gives the pass that has drifted less the larger share and reaches each
        // keyframe pose exactly (R18); BlendPasses gives a limb that one pass lost to the pass
        // that fits the keyframe appearance better (RefineOptions::Blend).
        const double t = static_cast<double>(i) / (n - 1);
        out.trajectory.at(frame) = BlendPasses(f, b, fs, bs, t, options.blend);
        out.residual[index] = (1 - t) * fs.residual + t * bs.residual;
        const double inliers = (1 - t) * fs.inlier_fraction + t * bs.inlier_fraction;
        out.disagreement_px[index] = LandmarkDistancePx(model, camera, f, b);
        out.confidence[index] = inliers / (1.0 + out.disagreement_px[index] / agreement_scale_px);
        out.steps += 2;
        out.steps_not_converged += !fs.converged + !bs.converged;
      } else {
        const int k = s.forward ? i : n - 1 - i;
        const Pass& pass = s.forward ? forward : backward;
        out.trajectory.at(frame) = pass.poses[k];
        out.residual[index] = pass.steps[k].residual;
        out.confidence[index] = pass.steps[k].inlier_fraction;
        out.steps += 1;
        out.steps_not_converged += !pass.steps[k].converged;
      }
    }
  };
  SweepIntervals(video, intervals, passes, options.parallel_passes, progress);

  out.times = forward_refiner.times();
  if (second_refiner) out.times += second_refiner->times();
  out.mean_residual = std::accumulate(out.residual.begin(), out.residual.end(), 0.0) / num_frames;
  out.mean_confidence =
      std::accumulate(out.confidence.begin(), out.confidence.end(), 0.0) / num_frames;
  return out;
}

}  // namespace vmocap
