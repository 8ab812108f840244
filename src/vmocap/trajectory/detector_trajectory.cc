// The detector initial trajectory (detector_trajectory.h).
#include "vmocap/trajectory/detector_trajectory.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/trajectory/detector_landmarks_internal.h"
#include "vmocap/trajectory/interpolation.h"
#include "vmocap/trajectory/joint_limits.h"
#include "vmocap/trajectory/side_doubts.h"

namespace vmocap {

void DetectorTrajectoryOptions::Check() const {
  VMOCAP_CHECK(mode == MotionMode::kPlanar || mode == MotionMode::k3d) << "mode";
  VMOCAP_CHECK(min_score >= 0 && min_score <= 1) << "min_score " << min_score;
  VMOCAP_CHECK(min_landmarks >= 1) << "min_landmarks " << min_landmarks;
  VMOCAP_CHECK(outlier_factor > 1) << "outlier_factor " << outlier_factor;
  VMOCAP_CHECK(outlier_px >= 0) << "outlier_px " << outlier_px;
  VMOCAP_CHECK(swap_margin >= 0) << "swap_margin " << swap_margin;
  VMOCAP_CHECK(blend_frames >= 1) << "blend_frames " << blend_frames;
  VMOCAP_CHECK(head_fraction >= 0 && head_fraction <= 1) << "head_fraction " << head_fraction;
  VMOCAP_CHECK(depth_weight >= 0) << "depth_weight " << depth_weight;
  VMOCAP_CHECK(limit_px_per_rad >= 0) << "limit_px_per_rad " << limit_px_per_rad;
  VMOCAP_CHECK(restart_gain >= 0 && restart_gain <= 1) << "restart_gain " << restart_gain;
  VMOCAP_CHECK(restart_depth_weight >= 0) << "restart_depth_weight " << restart_depth_weight;
  VMOCAP_CHECK(shrunk_limb_max_s >= 0) << "shrunk_limb_max_s " << shrunk_limb_max_s;
  VMOCAP_CHECK(fps > 0 && std::isfinite(fps)) << "fps " << fps;
  VMOCAP_CHECK(agreement_fraction > 0) << "agreement_fraction " << agreement_fraction;
  VMOCAP_CHECK(hand_fraction >= 0 && hand_fraction <= 1) << "hand_fraction " << hand_fraction;
  for (int i = 0; i < kNumLandmarks; ++i)
    VMOCAP_CHECK(std::isfinite(along[i]) && along[i] > -1)
        << "along[" << LandmarkName(LandmarkAt(i)) << "] " << along[i];
  VMOCAP_CHECK(!nose_in_head || (nose_in_head->x() >= 0 && nose_in_head->x() <= 1 &&
                                 nose_in_head->y() >= 0 && nose_in_head->y() <= 1))
      << "nose_in_head " << nose_in_head->transpose();
  ik.Check();
}

namespace {

using detector_internal::AlongSegment;
using detector_internal::Consistency;
using detector_internal::DetectedHead;
using detector_internal::DetectedNose;
using detector_internal::DetectedPoint;
using detector_internal::IsKnuckles;
using detector_internal::kDepthSegments;
using detector_internal::kNumDepthSegments;
using detector_internal::LengthRatio;
using detector_internal::MedianLengths;
using detector_internal::Observed;
using detector_internal::PointOnModel;
using detector_internal::SegmentLengths;

bool Usable(const std::optional<ObservedLandmark>& j, const DetectorTrajectoryOptions& options) {
  return UsableLandmark(j, options.min_score);
}

// The depth targets of `joints` for a body posed as `kinematics`: each segment's end behind its
// start by the model's length times the depth component of the detector's 3D direction, taken
// over at least the segment's median length (a segment the detector draws short gets no steeper
// for it: docs/experiments/initial-trajectory.md#I20), weighted by depth_weight, the camera's
// pixels per metre at the body and the lower of the two scores.
std::vector<DepthTarget> DepthTargets(const BodyModel& model,
                                      const PinholeCamera& camera,
                                      const BodyKinematics& kinematics,
                                      const Observed& joints,
                                      const SegmentLengths& median,
                                      const DetectorTrajectoryOptions& options) {
  std::vector<DepthTarget> depths;
  if (options.mode != MotionMode::k3d || options.depth_weight <= 0) return depths;
  for (size_t s = 0; s < kNumDepthSegments; ++s) {
    const auto& [a, b] = kDepthSegments[s];
    const auto& ja = joints[Index(a)];
    const auto& jb = joints[Index(b)];
    if (!Usable(ja, options) || !Usable(jb, options) || !ja->world || !jb->world) continue;
    const double score = std::min(ja->score, jb->score);
    const Eigen::Vector3d seen = *jb->world - *ja->world;
    // A segment drawn with no length at all beside a usual one holds its segment in the plane.
    const double over = std::max(seen.norm(), median[s]);
    if (over < 1e-6) continue;
    const LandmarkAnchor& anchor_a = model.anchor(a);
    const LandmarkAnchor& anchor_b = model.anchor(b);
    const Eigen::Vector3d pa = kinematics.ToCamera(anchor_a.part, anchor_a.point_in_part);
    const Eigen::Vector3d pb = kinematics.ToCamera(anchor_b.part, anchor_b.point_in_part);
    const double px_per_m = camera.fx / std::max(0.1, (pa.z() + pb.z()) / 2);
    depths.push_back({anchor_a.part,
                      anchor_b.part,
                      anchor_a.point_in_part,
                      anchor_b.point_in_part,
                      (pb - pa).norm() * seen.z() / over,
                      options.depth_weight * px_per_m * score});
  }
  return depths;
}

// 3D: the joint limits as residuals of a frame's fit (none in planar mode or at weight 0).
PoseResiduals LimitPrior(const DetectorTrajectoryOptions& options) {
  if (options.mode != MotionMode::k3d || options.limit_px_per_rad <= 0) return {};
  return JointLimitResidualsPx(options.limit_px_per_rad);
}

// The landmarks that set the shift to the keyframes: scored at least this, and at most this
// fraction of the body's height from the keyframe's own (a farther one is a wrong detection).
constexpr double kShiftMinScore = 0.5;
constexpr double kShiftMaxFraction = 0.08;

// The longest run of frames the detector was not run on whose frames keep a confidence (vmocap
// track --detect-every up to 4); a longer gap is not measured and says so.
constexpr int kMaxSureGap = 3;

// The mean of the keyframes' landmark pixels minus the detector's at the same frames, over the
// used landmarks the keyframe measures that qualify (not the hand tips: the detector's are the
// knuckles); zero where none does.
Eigen::Vector2d ShiftToKeyframes(const std::vector<FittedKeyframe>& keyframes,
                                 const std::vector<std::optional<Observed>>& detected,
                                 int first,
                                 double body_px,
                                 const DetectorTrajectoryOptions& options) {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const FittedKeyframe& kf : keyframes) {
    const int f = kf.frame - first;
    if (f < 0 || f >= static_cast<int>(detected.size()) || !detected[f]) continue;
    for (int i = 0; i < kNumLandmarks; ++i) {
      const std::optional<ObservedLandmark>& j = (*detected[f])[i];
      if (IsKnuckles(LandmarkAt(i)) || !kf.measured[i] || !options.use[i]) continue;
      if (!Usable(j, options) || j->score < kShiftMinScore) continue;
      const Eigen::Vector2d d = kf.pixel[i] - j->pixel;
      if (!(d.norm() <= kShiftMaxFraction * body_px)) continue;  // NaN too
      sum += d;
      ++n;
    }
  }
  return n > 0 ? Eigen::Vector2d(sum / n) : Eigen::Vector2d::Zero();
}

// DetectorTrajectoryOptions::along from the keyframes (the landmarks AlongSegment places, twins
// together): a segment drawn shorter than kAlongMinFraction of the body's height at a keyframe does
// not show where along it a point lies; each estimate is clamped to +-kAlongLimit.
constexpr double kAlongMinFraction = 0.05;
constexpr int kAlongMinSamples = 2;
constexpr double kAlongLimit = 0.3;

// Returns `options.along` with each pair's entries the median, over the keyframes, of where the
// detector's landmark (`detected`, already shifted) lies along the keyframe's segment ending at it,
// as a fraction of that segment beyond its end: where the keyframe keys both ends, the segment is
// long enough and the detector scores the landmark at least kShiftMinScore within
// kShiftMaxFraction of the body's height of the keyframe's.
std::array<double, kNumLandmarks> AlongFromKeyframes(
    const std::vector<FittedKeyframe>& keyframes,
    const std::vector<std::optional<Observed>>& detected,
    int first,
    double body_px,
    const DetectorTrajectoryOptions& options) {
  std::array<double, kNumLandmarks> along = options.along;
  for (int i = 0; i < kNumLandmarks; ++i) {
    const Landmark twins[] = {LandmarkAt(i), MirrorLandmark(LandmarkAt(i))};
    if (!AlongSegment(twins[0]) || Index(twins[1]) < i) continue;  // each pair once
    std::vector<double> samples;
    for (const FittedKeyframe& kf : keyframes) {
      const int f = kf.frame - first;
      if (f < 0 || f >= static_cast<int>(detected.size()) || !detected[f]) continue;
      for (Landmark b : twins) {
        const Landmark a = *LandmarkAtPartJoint(*AlongSegment(b));  // the segment's start
        const std::optional<ObservedLandmark>& j = (*detected[f])[Index(b)];
        if (!kf.measured[Index(a)] || !kf.measured[Index(b)] || !Usable(j, options) ||
            j->score < kShiftMinScore)
          continue;
        const Eigen::Vector2d segment = kf.pixel[Index(b)] - kf.pixel[Index(a)];
        const Eigen::Vector2d off = j->pixel - kf.pixel[Index(b)];
        if (segment.norm() < kAlongMinFraction * body_px ||
            !(off.norm() <= kShiftMaxFraction * body_px))
          continue;
        samples.push_back(off.dot(segment) / segment.squaredNorm());
      }
    }
    if (static_cast<int>(samples.size()) < kAlongMinSamples) continue;
    std::sort(samples.begin(), samples.end());
    const size_t n = samples.size();
    const double median = n % 2 ? samples[n / 2] : (samples[n / 2 - 1] + samples[n / 2]) / 2;
    for (Landmark b : twins) along[Index(b)] = std::clamp(median, -kAlongLimit, kAlongLimit);
  }
  return along;
}

// The pose of one frame: `start` moved to fit the usable landmarks of `joints`.
struct FrameFit {
  BodyPose pose;
  bool held = true;  // too few landmarks: `start` unchanged
  double rms_px = 0;
  double mean_score = 0;  // of the landmarks the fit used
  std::vector<PixelTarget> used;
  // Of every usable landmark (the dropped outliers too): the weighted mean of the squared
  // distances, each clipped at the outlier distance, so that fits from two starts compare.
  double robust_cost = 0;
  // The mean squared residual of the depth targets per landmark weight, pixels squared.
  double depth_cost = 0;
};

FrameFit FitFrame(const BodyModel& model,
                  const PinholeCamera& camera,
                  const BodyPose& start,
                  const DofMask& mask,
                  const Observed& joints,
                  const SegmentLengths& median,
                  const std::optional<ObservedLandmark>& head,
                  const std::optional<ObservedLandmark>& nose,
                  const DetectorTrajectoryOptions& options,
                  const PoseResiduals& limits) {
  std::vector<PixelTarget> targets;
  for (int i = 0; i < kNumLandmarks; ++i) {
    const auto& joint = joints[i];
    if (!Usable(joint, options) || !options.use[i]) continue;
    const PointOnModel at = DetectedPoint(model, LandmarkAt(i), joints, options);
    targets.push_back({at.part, at.point_in_part, joint->pixel, joint->score});
  }
  if (static_cast<int>(targets.size()) < options.min_landmarks) return {start, true, 0, 0, {}};
  if (Usable(head, options)) {
    const PointOnModel at = DetectedHead(model, options);
    targets.push_back({at.part, at.point_in_part, head->pixel, head->score});
  }
  if (options.nose_in_head && Usable(nose, options)) {
    const PointOnModel at = DetectedNose(model, options);
    targets.push_back({at.part, at.point_in_part, nose->pixel, nose->score});
  }
  BodyKinematics kinematics;
  ForwardKinematics(model, start, &kinematics);
  const std::vector<DepthTarget> depths =
      DepthTargets(model, camera, kinematics, joints, median, options);
  BodyPose pose = SolveDampedLeastSquaresIk(
      model, camera, start, mask, targets, options.ik, nullptr, depths, &limits);

  // Each target's squared distance from its landmark at `fitted`.
  const auto squared_distances = [&](const BodyPose& fitted) {
    ForwardKinematics(model, fitted, &kinematics);
    std::vector<double> d2;
    for (const PixelTarget& t : targets)
      d2.push_back(
          (camera.Project(kinematics.ToCamera(t.part, t.point_in_part)) - t.pixel).squaredNorm());
    return d2;
  };
  // One round without the outliers (a landmark the detector put on the wrong limb or the
  // background), from the first fit.
  std::vector<double> d2 = squared_distances(pose);
  std::vector<double> sorted = d2;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double limit =
      std::max(options.outlier_factor * std::sqrt(sorted[sorted.size() / 2]), options.outlier_px);
  std::vector<bool> is_kept(targets.size());
  std::vector<PixelTarget> kept;
  for (size_t i = 0; i < targets.size(); ++i) {
    is_kept[i] = std::sqrt(d2[i]) <= limit;
    if (is_kept[i]) kept.push_back(targets[i]);
  }
  if (kept.size() < targets.size() && static_cast<int>(kept.size()) >= options.min_landmarks) {
    pose = SolveDampedLeastSquaresIk(
        model, camera, start, mask, kept, options.ik, nullptr, depths, &limits);
    d2 = squared_distances(pose);
  } else {
    kept = targets;
    is_kept.assign(targets.size(), true);
  }

  // The kept landmarks' RMS and mean score; every landmark's clipped cost.
  double sum = 0, weights = 0, robust = 0, all_weights = 0;
  for (size_t i = 0; i < targets.size(); ++i) {
    const double w = targets[i].weight;
    robust += w * std::pow(std::min(std::sqrt(d2[i]), limit), 2);
    all_weights += w;
    if (!is_kept[i]) continue;
    sum += w * d2[i];
    weights += w;
  }
  // `kinematics` holds `pose` (the last squared_distances).
  double depth = 0;
  for (const DepthTarget& d : depths) depth += std::pow(d.weight * DepthMiss(kinematics, d), 2);
  return {pose,
          false,
          std::sqrt(sum / weights),
          weights / kept.size(),
          std::move(kept),
          robust / all_weights,
          depth / all_weights};
}

// The limbs whose detector segments can shrink (kDepthSegments' upper and lower part, in order)
// and the parts they turn.
struct ShrinkingLimb {
  size_t upper, lower;  // indices in kDepthSegments
  Part parts[3];
};
constexpr ShrinkingLimb kShrinkingLimbs[] = {
    {0, 1, {Part::kLUpperArm, Part::kLForearm, Part::kLHand}},
    {2, 3, {Part::kRUpperArm, Part::kRForearm, Part::kRHand}},
    {4, 5, {Part::kLThigh, Part::kLShin, Part::kLFoot}},
    {6, 7, {Part::kRThigh, Part::kRShin, Part::kRFoot}}};
// A limb part the detector draws shorter than this share of its median is lost there (I20, I23).
constexpr double kShrunkRatio = 0.7;

// In each run of at most `max_frames` frames where the detector draws one of a limb's two parts
// shrunk, with a fitted frame on either side, that limb's parts turn between those two frames'
// (docs/experiments/initial-trajectory.md#I23): the fits there followed a detector that had lost
// the limb. Those frames' `targets` on the limb's parts are dropped (the refinement would pull
// the limb back to them).
void InterpolateShrunkLimbs(const std::vector<std::optional<Observed>>& detected,
                            const SegmentLengths& median,
                            const std::vector<bool>& fitted_frame,
                            const std::vector<bool>& keyframe,
                            int max_frames,
                            Trajectory* trajectory,
                            std::vector<std::vector<PixelTarget>>* targets) {
  const int n = static_cast<int>(detected.size());
  for (const ShrinkingLimb& limb : kShrinkingLimbs) {
    std::vector<bool> shrunk(n, false);
    for (int f = 0; f < n; ++f) {
      if (!detected[f] || !fitted_frame[f] || keyframe[f]) continue;
      for (size_t s : {limb.upper, limb.lower})
        if (const std::optional<double> r = LengthRatio(*detected[f], median, s))
          shrunk[f] = shrunk[f] || *r < kShrunkRatio;
    }
    for (int f = 0; f < n;) {
      if (!shrunk[f]) {
        ++f;
        continue;
      }
      int end = f;
      while (end < n && shrunk[end]) ++end;
      const int a = f - 1, b = end;
      if (a >= 0 && b < n && fitted_frame[a] && fitted_frame[b] && end - f <= max_frames) {
        for (int g = f; g < end; ++g) {
          std::erase_if((*targets)[g], [&](const PixelTarget& target) {
            return std::find(std::begin(limb.parts), std::end(limb.parts), target.part) !=
                   std::end(limb.parts);
          });
          const BodyPose between = InterpolatePoses(
              trajectory->poses[a], trajectory->poses[b], static_cast<double>(g - a) / (b - a));
          for (Part part : limb.parts)
            trajectory->poses[g].rotation[Index(part)] = between.rotation[Index(part)];
        }
      }
      f = end;
    }
  }
}

}  // namespace

Trajectory DetectorTrajectory(const BodyModel& model,
                              const PinholeCamera& camera,
                              const std::vector<FittedKeyframe>& keyframes,
                              int last_frame,
                              const std::vector<LandmarkObservation>& observations,
                              const std::vector<Part>& exclude,
                              const DetectorTrajectoryOptions& given_options,
                              DetectorTrajectoryStats* stats) {
  given_options.Check();
  DetectorTrajectoryOptions options = given_options;  // `along` estimated below
  const Trajectory interpolated = InterpolateKeyframes(keyframes, last_frame);
  // The detections per trajectory frame (the last one given for a frame).
  const int first = interpolated.first_frame;
  std::vector<std::optional<Observed>> detected(interpolated.poses.size());
  std::vector<std::optional<ObservedLandmark>> heads(interpolated.poses.size());
  std::vector<std::optional<ObservedLandmark>> noses(interpolated.poses.size());
  for (const LandmarkObservation& o : observations)
    if (o.frame >= first && o.frame <= last_frame) {
      detected[o.frame - first] = o.joints;
      heads[o.frame - first] = o.head;
      noses[o.frame - first] = o.nose;
    }
  DofMask mask = options.mode == MotionMode::kPlanar ? DofMask::Planar() : DofMask::Full3d();
  std::vector<Part> held = exclude;
  if (options.hold_spine) held.insert(held.end(), {Part::kChest, Part::kNeck});
  for (Part part : held) mask.Freeze(part);

  // The body's height in the image: the largest vertical extent of a keyframe's landmarks.
  double body_px = 1;
  for (const FittedKeyframe& kf : keyframes) {
    double top = kf.pixel[0].y(), bottom = top;
    for (const Eigen::Vector2d& p : kf.pixel) {
      top = std::min(top, p.y());
      bottom = std::max(bottom, p.y());
    }
    body_px = std::max(body_px, bottom - top);
  }
  Trajectory fitted = interpolated;
  DetectorTrajectoryStats counts;
  counts.confidence.assign(interpolated.poses.size(), 1.0);
  counts.targets.resize(interpolated.poses.size());
  double rms_sum = 0;
  if (options.shift_to_keyframes) {
    counts.shifted = true;
    counts.shift_px = ShiftToKeyframes(keyframes, detected, first, body_px, options);
    for (std::optional<Observed>& joints : detected)
      if (joints)
        for (std::optional<ObservedLandmark>& j : *joints)
          if (j) j->pixel += counts.shift_px;
    for (auto* points : {&heads, &noses})
      for (std::optional<ObservedLandmark>& point : *points)
        if (point) point->pixel += counts.shift_px;
  }
  // Where the detector's wrists and ankles sit on the model, as the keyframes show (after the
  // shift, which takes the landmarks' mean offset).
  if (options.along_from_keyframes)
    options.along = AlongFromKeyframes(keyframes, detected, first, body_px, options);
  counts.along = options.along;
  counts.side_doubts = KeyframeSideDoubts(keyframes, detected, first, body_px, options.min_score);
  // The detector's sides, per keyframe interval between the keyframes' landmarks.
  for (size_t k = 0; k < keyframes.size(); ++k) {
    const int begin = keyframes[k].frame;
    const bool closed = k + 1 < keyframes.size();
    const int end = closed ? keyframes[k + 1].frame : last_frame + 1;
    std::vector<Observed*> frames;
    for (int f = begin + 1; f < end; ++f)
      frames.push_back(detected[f - first] ? &*detected[f - first] : nullptr);
    const std::array<Eigen::Vector2d, kNumLandmarks>* to =
        closed ? &keyframes[k + 1].pixel : nullptr;
    counts.arm_swaps +=
        MatchSides(LimbPair::kArms, &keyframes[k].pixel, to, body_px, options.swap_margin, frames);
    counts.leg_swaps +=
        MatchSides(LimbPair::kLegs, &keyframes[k].pixel, to, body_px, options.swap_margin, frames);
  }
  const PoseResiduals limits = LimitPrior(options);
  const SegmentLengths median = MedianLengths(detected);
  // Per trajectory frame: posed by its own fit (the keyframes count as fitted).
  std::vector<bool> fitted_frame(interpolated.poses.size(), false);
  for (const FittedKeyframe& kf : keyframes)
    if (kf.frame <= last_frame) fitted_frame[kf.frame - first] = true;
  const std::vector<bool> is_keyframe = fitted_frame;
  // Fits frames `from`, `from` + step, ... up to and including `to`, each from the previous one's
  // pose, the first from `start`; counts into `counts` when `count`.
  const auto sweep = [&](const BodyPose& start, int from, int to, int step, bool count) {
    std::vector<BodyPose> poses;
    BodyPose previous = start;
    for (int f = from; step > 0 ? f <= to : f >= to; f += step) {
      const std::optional<Observed>& joints = detected[f - first];
      // The held parts (excluded ones, the spine) turn as the keyframes' interpolation.
      for (Part part : held)
        previous.rotation[Index(part)] = interpolated.at(f).rotation[Index(part)];
      FrameFit fit = joints ? FitFrame(model,
                                       camera,
                                       previous,
                                       mask,
                                       *joints,
                                       median,
                                       heads[f - first],
                                       noses[f - first],
                                       options,
                                       limits)
                            : FrameFit{previous, true, 0, 0, {}};
      // What two fits of a frame are compared by: the landmarks' clipped cost and a share of the
      // depth targets' (a trunk turned over in depth can fit a bad detection as well).
      const auto cost = [&](const FrameFit& fit) {
        return fit.robust_cost + options.restart_depth_weight * fit.depth_cost;
      };
      if (joints && !fit.held && options.restart_gain > 0 && cost(fit) > 1) {
        // A second start from the keyframes' interpolation at this frame: the fit from the
        // previous frame can be caught in a wrong basin (the trunk turned, a leg across the other)
        // and would carry it on.
        FrameFit other = FitFrame(model,
                                  camera,
                                  interpolated.at(f),
                                  mask,
                                  *joints,
                                  median,
                                  heads[f - first],
                                  noses[f - first],
                                  options,
                                  limits);
        if (!other.held && cost(other) < options.restart_gain * cost(fit)) fit = std::move(other);
      }
      if (count) {
        ++counts.frames;
        fitted_frame[f - first] = !fit.held;
        if (!joints)
          ++counts.frames_undetected;
        else if (fit.held)
          ++counts.frames_held;
        else
          rms_sum += fit.rms_px;
        const double rms = fit.rms_px / (options.agreement_fraction * body_px);
        counts.confidence[f - first] =
            fit.held ? 0 : fit.mean_score / (1 + rms * rms) * Consistency(*joints, median);
        if (!fit.held) counts.targets[f - first] = fit.used;
      }
      poses.push_back(fit.pose);
      previous = fit.pose;
    }
    return poses;
  };
  // Each interval is swept forward from its first keyframe, and backward from its last over the
  // blend window before it, where the two are blended: exact at both keyframes. A longer blend
  // mixes two 3D solutions that each fit the landmarks into one that does not
  // (docs/experiments/initial-trajectory.md#I6). After the last keyframe (an open end): forward.
  for (size_t k = 0; k < keyframes.size(); ++k) {
    const int begin = keyframes[k].frame;
    const bool closed = k + 1 < keyframes.size();
    const int end = closed ? keyframes[k + 1].frame : last_frame + 1;
    if (end - begin < 2) continue;
    const std::vector<BodyPose> forward = sweep(keyframes[k].pose, begin + 1, end - 1, 1, true);
    if (!closed) {
      for (int f = begin + 1; f < end; ++f) fitted.at(f) = forward[f - begin - 1];
      continue;
    }
    const int window_begin = std::max(begin + 1, end - options.blend_frames);
    const std::vector<BodyPose> backward =
        sweep(keyframes[k + 1].pose, end - 1, window_begin, -1, false);
    for (int f = begin + 1; f < end; ++f) {
      // Smoothstep over the last blend_frames frames before the end keyframe.
      const int window = std::min(options.blend_frames, end - begin);
      const double u = std::clamp(static_cast<double>(f - (end - window)) / window, 0.0, 1.0);
      const double t = u * u * (3 - 2 * u);
      fitted.at(f) = f < window_begin
                         ? forward[f - begin - 1]
                         : InterpolatePoses(forward[f - begin - 1], backward[end - 1 - f], t);
    }
  }
  for (const FittedKeyframe& kf : keyframes)
    if (kf.frame <= last_frame) fitted.at(kf.frame) = kf.pose;
  // A frame without a fit (not detected, or too few landmarks) between two fitted ones is posed
  // between them; after the last fitted frame it keeps that pose (confidence 0). A frame the
  // detector was not run on (DetectOptions::every) is as sure as the less sure of the two, where
  // the gap holds no frame of too few landmarks and is at most kMaxSureGap frames long; else 0.
  struct Gap {
    int a, b;  // the fitted frames either side
    bool sure;
  };
  std::vector<Gap> gaps;
  for (int a = 0, n = static_cast<int>(fitted_frame.size()); a < n;) {
    int b = a + 1;
    while (b < n && !fitted_frame[b]) ++b;
    if (b == n) break;
    bool sure = b - a - 1 <= kMaxSureGap;
    for (int f = a + 1; f < b; ++f) sure = sure && !detected[f];
    for (int f = a + 1; f < b; ++f) {
      fitted.poses[f] =
          InterpolatePoses(fitted.poses[a], fitted.poses[b], static_cast<double>(f - a) / (b - a));
      if (!detected[f])
        counts.confidence[f] = sure ? std::min(counts.confidence[a], counts.confidence[b]) : 0;
    }
    if (b > a + 1) gaps.push_back({a, b, sure});
    a = b;
  }
  if (options.shrunk_limb_max_s > 0 && options.mode == MotionMode::k3d) {
    const int max_frames =
        std::max(1, static_cast<int>(std::lround(options.shrunk_limb_max_s * options.fps)));
    InterpolateShrunkLimbs(
        detected, median, fitted_frame, is_keyframe, max_frames, &fitted, &counts.targets);
  }
  // Each landmark's confidence at the final poses (blended, bridged); then the undetected frames'.
  counts.landmark_confidence.assign(fitted.poses.size(), {});
  for (size_t f = 0; f < fitted.poses.size(); ++f) {
    if (!fitted_frame[f] || !detected[f]) continue;
    counts.landmark_confidence[f] = detector_internal::LandmarkConfidence(model,
                                                                          camera,
                                                                          fitted.poses[f],
                                                                          *detected[f],
                                                                          heads[f],
                                                                          median,
                                                                          counts.confidence[f],
                                                                          body_px,
                                                                          options);
  }
  for (const FittedKeyframe& kf : keyframes) {
    if (kf.frame > last_frame) continue;
    std::array<double, kNumLandmarks>& sure = counts.landmark_confidence[kf.frame - first];
    for (int i = 0; i < kNumLandmarks; ++i)
      if (kf.measured[i]) sure[i] = 1;
    detector_internal::TrunkConfidence(kf.measured, &sure);
  }
  for (const Gap& gap : gaps)
    for (int f = gap.a + 1; f < gap.b; ++f)
      if (!detected[f] && gap.sure)
        for (int i = 0; i < kNumLandmarks; ++i)
          counts.landmark_confidence[f][i] =
              std::min(counts.landmark_confidence[gap.a][i], counts.landmark_confidence[gap.b][i]);
  counts.mean_rms_px =
      counts.frames > counts.frames_held + counts.frames_undetected
          ? rms_sum / (counts.frames - counts.frames_held - counts.frames_undetected)
          : 0;
  if (stats) *stats = counts;
  return fitted;
}

}  // namespace vmocap
