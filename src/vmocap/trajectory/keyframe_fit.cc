// FitKeyframes in named steps: check the landmarks, choose facings, fit together, scale (the 3D
// fit's own steps: keyframe_fit3d.cc).
#include "vmocap/trajectory/keyframe_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "vmocap/core/error.h"
#include "vmocap/trajectory/keyframe_costs_internal.h"
#include "vmocap/trajectory/keyframe_fit_internal.h"
#include "vmocap/trajectory/limb_symmetry.h"

namespace vmocap {
namespace keyframe_internal {
namespace {

// Landmarks that mark each part's segment in the image: joint landmark -> end landmark, used to
// initialise the in-plane angles. The neck has no end landmark; neck -> head_top stands for the
// neck and the head.
struct SegmentLandmarks {
  Part part;
  Landmark from, to;
};
constexpr SegmentLandmarks kSegments[] = {
    {Part::kWaist, Landmark::kPelvis, Landmark::kChest},
    {Part::kChest, Landmark::kChest, Landmark::kNeck},
    {Part::kNeck, Landmark::kNeck, Landmark::kHeadTop},
    {Part::kHead, Landmark::kNeck, Landmark::kHeadTop},
    {Part::kLUpperArm, Landmark::kLShoulder, Landmark::kLElbow},
    {Part::kLForearm, Landmark::kLElbow, Landmark::kLWrist},
    {Part::kLHand, Landmark::kLWrist, Landmark::kLHandTip},
    {Part::kRUpperArm, Landmark::kRShoulder, Landmark::kRElbow},
    {Part::kRForearm, Landmark::kRElbow, Landmark::kRWrist},
    {Part::kRHand, Landmark::kRWrist, Landmark::kRHandTip},
    {Part::kLThigh, Landmark::kLHip, Landmark::kLKnee},
    {Part::kLShin, Landmark::kLKnee, Landmark::kLAnkle},
    {Part::kLFoot, Landmark::kLAnkle, Landmark::kLToe},
    {Part::kRThigh, Landmark::kRHip, Landmark::kRKnee},
    {Part::kRShin, Landmark::kRKnee, Landmark::kRAnkle},
    {Part::kRFoot, Landmark::kRAnkle, Landmark::kRToe},
};

bool IsTrunk(Landmark l) {
  switch (l) {
    case Landmark::kHeadTop:
    case Landmark::kNeck:
    case Landmark::kChest:
    case Landmark::kPelvis:
    case Landmark::kLShoulder:
    case Landmark::kRShoulder:
    case Landmark::kLHip:
    case Landmark::kRHip:
      return true;
    default:
      return false;
  }
}

// Initial parameters of a keyframe for a facing: depth from the apparent segment lengths, the root
// under the pelvis (or the hips' or chest's mark), each part's in-plane angle from its marked
// segment.
KeyframeState InitialState(const BodyModel& model,
                           const PinholeCamera& camera,
                           const Keyframe& keyframe,
                           const Measured& measured,
                           Facing facing) {
  KeyframeState s;
  s.facing = facing;
  const Eigen::Matrix3d F = FacingRotation(facing);
  auto px = [&](Landmark l) -> std::optional<Eigen::Vector2d> {
    if (!measured[Index(l)]) return std::nullopt;
    return keyframe.joints[Index(l)];
  };
  BodyKinematics rest;
  ForwardKinematics(model, BodyPose{}, &rest);
  const Landmarks3d rest_landmarks = LandmarkPositions(model, rest);
  double sum_px = 0, sum_m = 0;
  for (const SegmentLandmarks& seg : kSegments) {
    if (seg.part == Part::kHead) continue;  // neck -> head_top counted once
    const auto a = px(seg.from), b = px(seg.to);
    if (!a || !b) continue;
    const Eigen::Vector3d rest_segment =
        rest_landmarks[Index(seg.to)] - rest_landmarks[Index(seg.from)];
    sum_px += (*b - *a).norm();
    sum_m += (F * rest_segment).head<2>().norm();
  }
  const double depth = sum_px > 1 ? 0.5 * (camera.fx + camera.fy) * sum_m / sum_px : 3.0;
  // Root: the pelvis mark, else the mean of the marked hips, else the first marked trunk landmark
  // shifted by its rest offset from the pelvis.
  std::optional<Eigen::Vector2d> root_px = px(Landmark::kPelvis);
  if (!root_px && px(Landmark::kLHip) && px(Landmark::kRHip)) {
    root_px = 0.5 * (*px(Landmark::kLHip) + *px(Landmark::kRHip));
  }
  Eigen::Vector3d root = Eigen::Vector3d(0, 0, depth);
  if (root_px) {
    root = camera.Unproject(*root_px, depth);
  } else {
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (IsTrunk(LandmarkAt(l)) && px(LandmarkAt(l))) {
        root = camera.Unproject(*px(LandmarkAt(l)), depth) -
               F * (rest_landmarks[l] - rest.joint_position[0]);
        break;
      }
    }
  }
  s.root = {root.x(), root.y(), root.z()};
  // Absolute in-plane angle of each part: observed segment direction minus the rest direction.
  std::array<std::optional<double>, kNumParts> alpha;
  for (const SegmentLandmarks& seg : kSegments) {
    const auto a = px(seg.from), b = px(seg.to);
    if (!a || !b || (*b - *a).norm() < 1e-6) continue;
    const Eigen::Vector2d rest_dir =
        (F * (rest_landmarks[Index(seg.to)] - rest_landmarks[Index(seg.from)])).head<2>();
    if (rest_dir.norm() < 1e-6) continue;
    const Eigen::Vector2d d = *b - *a;
    alpha[Index(seg.part)] = std::atan2(d.y(), d.x()) - std::atan2(rest_dir.y(), rest_dir.x());
  }
  std::array<double, kNumParts> absolute{};
  for (int i = 0; i < kNumParts; ++i) {
    const std::optional<Part> parent = ParentOf(PartAt(i));
    const double parent_alpha = parent ? absolute[Index(*parent)] : 0.0;
    absolute[i] = alpha[i].value_or(parent_alpha);
    s.rotation[3 * i + 2] = std::remainder(absolute[i] - parent_alpha, 2 * std::numbers::pi);
  }
  return s;
}

// How far a pose's joints are beyond anatomical limits, radians (0 within them): knees bend
// backwards, elbows forwards, hands and feet stay within ~70 degrees of the rest angle. Separates
// side-view facings, which the 2D landmarks alone cannot (a mirror image in depth fits equally
// well).
double AnatomicalViolation(const BodyPose& pose) {
  double violation = 0;
  auto beyond = [&](double value, double low, double high) {
    violation += std::max(0.0, low - value) + std::max(0.0, value - high);
  };
  for (Part shin : {Part::kLShin, Part::kRShin}) {
    const Eigen::AngleAxisd aa(pose.rotation[Index(shin)]);
    beyond((aa.angle() * aa.axis()).x(), -0.2, 2.7);  // flexion: rotation about the body's +x
  }
  for (Part forearm : {Part::kLForearm, Part::kRForearm}) {
    const Eigen::AngleAxisd aa(pose.rotation[Index(forearm)]);
    beyond(-(aa.angle() * aa.axis()).x(), -0.2, 2.8);  // flexion brings the hand forwards (-z)
  }
  for (Part end : {Part::kLHand, Part::kRHand, Part::kLFoot, Part::kRFoot}) {
    beyond(Eigen::AngleAxisd(pose.rotation[Index(end)]).angle(), 0, 1.2);
  }
  return violation;
}

}  // namespace

Reprojection Reproject(const BodyModel& model,
                       const PinholeCamera& camera,
                       const BodyPose& pose,
                       const Keyframe& keyframe,
                       const Measured& measured) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Landmarks3d p = LandmarkPositions(model, k);
  Reprojection out;
  for (int l = 0; l < kNumLandmarks; ++l) {
    out.pixel[l] = camera.Project(p[l]);
    if (!measured[l]) continue;
    out.sum_sq_px2 += (out.pixel[l] - *keyframe.joints[l]).squaredNorm();
    ++out.count;
  }
  return out;
}

std::vector<Measured> CheckedMeasuredLandmarks(const KeysFile& keys, const std::string& keys_path) {
  const int n = static_cast<int>(keys.keyframes.size());
  std::vector<Measured> measured(n);
  for (int i = 0; i < n; ++i) {
    const Keyframe& kf = keys.keyframes[i];
    measured[i] = MeasuredLandmarks(kf, keys.exclude);
    int count = 0;
    std::vector<Eigen::Vector2d> trunk;
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (!measured[i][l]) continue;
      ++count;
      if (IsTrunk(LandmarkAt(l))) trunk.push_back(*kf.joints[l]);
    }
    double trunk_extent = 0;
    for (const auto& a : trunk) {
      for (const auto& b : trunk) trunk_extent = std::max(trunk_extent, (a - b).norm());
    }
    if (count < 3 || trunk_extent < 2.0) {
      throw InputError(
          keys_path,
          "keyframes[" + std::to_string(i) + "] (frame " + std::to_string(kf.frame) + ")",
          "too few landmarks to fit the body: need at least 3 measured landmarks, two of them on "
          "the "
          "trunk (head_top, neck, chest, pelvis, shoulders, hips) and at least 2 px apart; got " +
              std::to_string(count) + " measured, " + std::to_string(trunk.size()) +
              " on the trunk");
    }
  }
  return measured;
}

KeyframeState FitFacing(const BodyDimensions& nominal,
                        const BodyModel& nominal_model,
                        const PinholeCamera& camera,
                        const Keyframe& keyframe,
                        const Measured& measured,
                        const std::vector<Part>& exclude,
                        int max_iterations) {
  constexpr double kViolationPxPerRad = 20.0;         // px of RMS per radian beyond the limits
  constexpr double kTieFraction = 0.1, kTiePx = 0.5;  // a tie: within 10% + 0.5 px of the best
  struct Candidate {
    KeyframeState state;
    double rms, violation;
  };
  std::vector<Candidate> candidates;
  for (Facing facing : {Facing::kCamera, Facing::kAway, Facing::kImageLeft, Facing::kImageRight}) {
    KeyframeState s = InitialState(nominal_model, camera, keyframe, measured, facing);
    LogFactors factors{};
    ceres::Problem problem;
    AddKeyframe(&problem,
                &nominal,
                &camera,
                keyframe,
                measured,
                exclude,
                factors.data(),
                &s,
                /*planar=*/true);
    problem.SetParameterBlockConstant(factors.data());
    ceres::Solver::Summary summary;
    ceres::Solve(SolverOptions(max_iterations), &problem, &summary);
    int num_measured = 0;
    for (bool m : measured) num_measured += m;
    const double rms = std::sqrt(2 * summary.final_cost / num_measured);
    const double violation = AnatomicalViolation(
        PoseFromParameters(s.root.data(), s.rotation.data(), FacingRotation(facing)));
    candidates.push_back({s, rms, violation});
  }
  double best_rms = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) best_rms = std::min(best_rms, c.rms);
  double best_score = std::numeric_limits<double>::infinity();
  KeyframeState best;
  for (const Candidate& c : candidates) {
    if (c.rms > best_rms * (1 + kTieFraction) + kTiePx) continue;
    const double score = c.rms + kViolationPxPerRad * c.violation;
    if (score < best_score) {
      best_score = score;
      best = c.state;
    }
  }
  return best;
}

namespace {

// Step 2: fits all keyframes together in the image plane from `states`, with the shared
// `log_factors` and the length prior. Sharing the lengths is what foreshortening breaks in a planar
// fit (docs/experiments/keyframes.md#K4).
void FitTogether(const BodyDimensions& nominal,
                 const PinholeCamera& camera,
                 const KeysFile& keys,
                 const std::vector<Measured>& measured,
                 int max_iterations,
                 LogFactors* log_factors,
                 std::vector<KeyframeState>* states) {
  ceres::Problem problem;
  for (size_t i = 0; i < states->size(); ++i) {
    AddKeyframe(&problem,
                &nominal,
                &camera,
                keys.keyframes[i],
                measured[i],
                keys.exclude,
                log_factors->data(),
                &(*states)[i],
                /*planar=*/true);
  }
  AddLengthPrior(&problem, log_factors->data());
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(max_iterations), &problem, &summary);
}

}  // namespace

BodyDimensions ScaledToHeight(BodyDimensions d, double height_m, double* scale) {
  *scale = height_m / d.Height();
  for (double* length : {&d.waist,
                         &d.chest,
                         &d.neck,
                         &d.head,
                         &d.shoulder_half_width,
                         &d.shoulder_drop,
                         &d.shoulder_back,
                         &d.hip_half_width,
                         &d.pelvis_rise,
                         &d.pelvis_back,
                         &d.upper_arm,
                         &d.forearm,
                         &d.hand,
                         &d.thigh,
                         &d.shin,
                         &d.foot_length,
                         &d.foot_drop}) {
    *length *= *scale;
  }
  return d;
}

FittedKeyframe FittedKeyframeOf(const BodyModel& model,
                                const PinholeCamera& camera,
                                const Keyframe& keyframe,
                                const Measured& measured,
                                const std::vector<Part>& exclude,
                                const KeyframeState& state,
                                double scale,
                                Reprojection* reprojection) {
  FittedKeyframe out;
  out.frame = keyframe.frame;
  out.facing = state.facing;
  out.measured = measured;
  out.pose =
      PoseFromParameters(state.root.data(), state.rotation.data(), FacingRotation(out.facing));
  out.pose.root_position *= scale;
  for (Part upper : LimbsWithUnseenTwins(measured, exclude)) CopyToTwinLimb(upper, &out.pose);
  *reprojection = Reproject(model, camera, out.pose, keyframe, measured);
  out.pixel = reprojection->pixel;
  out.rms_px = reprojection->rms_px();
  return out;
}

}  // namespace keyframe_internal

using keyframe_internal::CheckedMeasuredLandmarks;
using keyframe_internal::DimensionsFromFactors;
using keyframe_internal::FitFacing;
using keyframe_internal::FittedKeyframeOf;
using keyframe_internal::KeyframeState;
using keyframe_internal::Measured;
using keyframe_internal::Reprojection;
using keyframe_internal::ScaledToHeight;

void KeyframeFitOptions::Check() const {
  VMOCAP_CHECK(nominal_height_m > 0)
      << "KeyframeFitOptions::nominal_height_m = " << nominal_height_m;
  VMOCAP_CHECK(max_iterations >= 0) << "KeyframeFitOptions::max_iterations = " << max_iterations;
  VMOCAP_CHECK(mode == MotionMode::kPlanar || mode == MotionMode::k3d)
      << "KeyframeFitOptions::mode = " << static_cast<int>(mode);
}

const char* FacingName(Facing facing) {
  switch (facing) {
    case Facing::kCamera:
      return "camera";
    case Facing::kAway:
      return "away";
    case Facing::kImageLeft:
      return "image_left";
    case Facing::kImageRight:
      return "image_right";
  }
  return "?";
}

Eigen::Matrix3d FacingRotation(Facing facing) {
  // The subject faces body -z; R_y(theta) maps it to (-sin theta, 0, -cos theta).
  const double theta = facing == Facing::kCamera      ? 0.0
                       : facing == Facing::kAway      ? std::numbers::pi
                       : facing == Facing::kImageLeft ? std::numbers::pi / 2
                                                      : -std::numbers::pi / 2;
  return Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

std::array<bool, kNumLandmarks> MeasuredLandmarks(const Keyframe& keyframe,
                                                  const std::vector<Part>& exclude) {
  static const BodyModel kAnchors(
      BodyDimensions::ForHeight(1.7));  // anchors' parts do not depend on size
  std::array<bool, kNumLandmarks> measured{};
  for (int l = 0; l < kNumLandmarks; ++l) {
    const Part part = kAnchors.anchor(LandmarkAt(l)).part;
    measured[l] = keyframe.joints[l].has_value() &&
                  std::find(exclude.begin(), exclude.end(), part) == exclude.end();
  }
  return measured;
}

KeyframeFit FitKeyframes(const KeysFile& keys,
                         const PinholeCamera& camera,
                         const std::string& keys_path,
                         const KeyframeFitOptions& options) {
  options.Check();
  VMOCAP_CHECK(camera.IsValid()) << "camera";
  const BodyDimensions nominal = BodyDimensions::ForHeight(options.nominal_height_m);
  const BodyModel nominal_model(nominal);
  const std::vector<Measured> measured = CheckedMeasuredLandmarks(keys, keys_path);
  const int n = static_cast<int>(keys.keyframes.size());

  std::vector<KeyframeState> states(n);
  for (int i = 0; i < n; ++i) {
    states[i] = FitFacing(nominal,
                          nominal_model,
                          camera,
                          keys.keyframes[i],
                          measured[i],
                          keys.exclude,
                          options.max_iterations);
  }
  if (options.mode == MotionMode::k3d) {
    return keyframe_internal::FitKeyframes3d(keys, camera, measured, states, options);
  }
  keyframe_internal::LogFactors log_factors{};
  keyframe_internal::FitTogether(
      nominal, camera, keys, measured, options.max_iterations, &log_factors, &states);

  KeyframeFit fit;
  double scale = 1;
  fit.dimensions = ScaledToHeight(
      DimensionsFromFactors(nominal, log_factors.data()), options.nominal_height_m, &scale);
  const BodyModel model(fit.dimensions);
  double sum_sq = 0;
  int total = 0;
  for (int i = 0; i < n; ++i) {
    Reprojection reprojection;
    fit.keyframes.push_back(FittedKeyframeOf(model,
                                             camera,
                                             keys.keyframes[i],
                                             measured[i],
                                             keys.exclude,
                                             states[i],
                                             scale,
                                             &reprojection));
    sum_sq += reprojection.sum_sq_px2;
    total += reprojection.count;
  }
  fit.rms_px = std::sqrt(sum_sq / total);
  return fit;
}

}  // namespace vmocap
