#include "vmocap/trajectory/keyframe_fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>

#include "vmocap/core/error.h"

// Why Ceres with numeric differentiation: the joint problem (shared segment lengths + one pose per
// keyframe) needs derivatives with respect to the lengths, which the body module does not provide
// analytically; central differences of ForwardKinematics are accurate to ~1e-9 relative, far below
// the sub-pixel tolerance, the problem is small (tens of parameters per keyframe), and Ceres gives
// a robust Levenberg-Marquardt with manifolds (the planar constraint) and a solver summary.

namespace vmocap {
namespace {

constexpr double kPi = std::numbers::pi;

// Segment-length groups that are fitted (as log scale factors of the nominal proportions). Left and
// right share each factor.
enum LengthFactor : int {
  kWaistLength = 0,
  kChestLength,
  kNeckLength,
  kHeadLength,
  kShoulderWidth,
  kHipWidth,
  kUpperArmLength,
  kForearmLength,
  kHandLength,
  kThighLength,
  kShinLength,
  kFootLength,
  kNumLengthFactors,
};
constexpr int kNumRotationParameters = 3 * kNumParts;

// Weights of the priors, in pixels of residual per unit (log factor, radian). Small enough not to
// bias consistent landmarks measurably, large enough to fix what the landmarks leave free (the
// overall scale, unmeasured parts, lengths of segments never seen).
constexpr double kLengthPriorPxPerLog = 0.5;
constexpr double kPosePriorPxPerRad = 1e-3;
// Weight of the prior that a limb's part turns like its twin's, mirrored: ten times the pose prior,
// so that where the landmarks leave a limb's angles free (a side view's far leg keyed by its toe
// alone: three angles, one point) the twin's pose, not the rest pose, fills them. On the shelf
// reach's last keyframe (both knees bent 12 degrees, the far toe keyed) the far knee then lands
// where the near one does instead of 15 px off (vmocap bench paper).
constexpr double kTwinPriorPxPerRad = 1e-2;

BodyDimensions DimensionsFromFactors(const BodyDimensions& nominal, const double* log_factor) {
  BodyDimensions d = nominal;
  auto f = [&](int i) { return std::exp(log_factor[i]); };
  d.waist *= f(kWaistLength);
  d.chest *= f(kChestLength);
  d.neck *= f(kNeckLength);
  d.head *= f(kHeadLength);
  d.shoulder_half_width *= f(kShoulderWidth);
  d.shoulder_drop *= f(kShoulderWidth);
  d.hip_half_width *= f(kHipWidth);
  d.upper_arm *= f(kUpperArmLength);
  d.forearm *= f(kForearmLength);
  d.hand *= f(kHandLength);
  d.thigh *= f(kThighLength);
  d.shin *= f(kShinLength);
  d.foot_length *= f(kFootLength);
  d.foot_drop *= f(kFootLength);
  return d;
}

// Returns the rotation by rotation vector `v` (radians).
Eigen::Matrix3d Exp(const Eigen::Vector3d& v) {
  const double angle = v.norm();
  if (angle < 1e-300) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
}

// The pose of one keyframe from its parameters: camera_from_waist = Exp(v_0) F and, for the other
// parts, parent_from_part = F^T Exp(v_i) F, where F is the facing rotation. A planar pose has v_i =
// (0, 0, phi_i): every part frame is then R_z(alpha) F, rotated about the optical axis only.
BodyPose PoseFromParameters(const double* root,
                            const double* rotation,
                            const Eigen::Matrix3d& facing) {
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(root[0], root[1], root[2]);
  for (int i = 0; i < kNumParts; ++i) {
    const Eigen::Matrix3d r =
        Exp(Eigen::Vector3d(rotation[3 * i], rotation[3 * i + 1], rotation[3 * i + 2]));
    pose.rotation[i] =
        Eigen::Quaterniond(i == 0 ? Eigen::Matrix3d(r * facing) : facing.transpose() * r * facing);
  }
  return pose;
}

// Reprojection residuals (pixels) of one keyframe's measured landmarks.
struct KeyframeResidual {
  const BodyDimensions* nominal;
  const PinholeCamera* camera;
  Eigen::Matrix3d facing;
  std::vector<std::pair<Landmark, Eigen::Vector2d>> observed;

  bool operator()(const double* log_factor,
                  const double* root,
                  const double* rotation,
                  double* residual) const {
    if (!(root[2] > 1e-3)) return false;  // behind the camera: reject the step
    const BodyModel model(DimensionsFromFactors(*nominal, log_factor));
    BodyKinematics k;
    ForwardKinematics(model, PoseFromParameters(root, rotation, facing), &k);
    for (size_t i = 0; i < observed.size(); ++i) {
      const LandmarkAnchor& a = model.anchor(observed[i].first);
      const Eigen::Vector3d p = k.ToCamera(a.part, a.point_in_part);
      if (!(p.z() > 1e-3)) return false;
      const Eigen::Vector2d r = camera->Project(p) - observed[i].second;
      residual[2 * i] = r.x();
      residual[2 * i + 1] = r.y();
    }
    return true;
  }
};

// weight * (x - x0), for priors.
class WeightedDifference : public ceres::CostFunction {
 public:
  WeightedDifference(std::vector<double> x0, double weight) : x0_(std::move(x0)), weight_(weight) {
    set_num_residuals(static_cast<int>(x0_.size()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(x0_.size()));
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(x0_.size());
    for (int i = 0; i < n; ++i) residuals[i] = weight_ * (x[0][i] - x0_[i]);
    if (jacobians && jacobians[0]) {
      for (int i = 0; i < n * n; ++i) jacobians[0][i] = 0;
      for (int i = 0; i < n; ++i) jacobians[0][i * n + i] = weight_;
    }
    return true;
  }

 private:
  std::vector<double> x0_;
  double weight_;
};

// weight * (v_z(part) - mirror_sign * v_z(twin part)) for the three parts of each pair of twin
// limbs in `uppers` (left upper parts): the in-plane rotation parameters of a limb and of its twin,
// mirrored (mirror_sign: the mirror's effect on a rotation about the optical axis, +1 in side
// views, -1 in front views).
class MirroredLimbsPrior : public ceres::CostFunction {
 public:
  MirroredLimbsPrior(std::vector<Part> uppers, double mirror_sign, double weight)
      : uppers_(std::move(uppers)), mirror_sign_(mirror_sign), weight_(weight) {
    set_num_residuals(3 * static_cast<int>(uppers_.size()));
    mutable_parameter_block_sizes()->push_back(kNumRotationParameters);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    double* jacobian = jacobians ? jacobians[0] : nullptr;
    if (jacobian) std::fill(jacobian, jacobian + num_residuals() * kNumRotationParameters, 0.0);
    int r = 0;
    for (Part upper : uppers_) {
      for (int k = 0; k < 3; ++k, ++r) {
        const int limb = 3 * (Index(upper) + k) + 2, twin = 3 * (Index(TwinLimb(upper)) + k) + 2;
        residuals[r] = weight_ * (x[0][limb] - mirror_sign_ * x[0][twin]);
        if (jacobian) {
          jacobian[r * kNumRotationParameters + limb] = weight_;
          jacobian[r * kNumRotationParameters + twin] = -weight_ * mirror_sign_;
        }
      }
    }
    return true;
  }

 private:
  std::vector<Part> uppers_;
  double mirror_sign_, weight_;
};

// Parameters of one keyframe being fitted.
struct KeyframeState {
  Facing facing = Facing::kCamera;
  std::array<double, 3> root{0, 0, 3};
  std::array<double, kNumRotationParameters> rotation{};
  double cost = 0;
};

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
                           const std::array<bool, kNumLandmarks>& measured,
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
    s.rotation[3 * i + 2] = std::remainder(absolute[i] - parent_alpha, 2 * kPi);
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

// The landmarks of `pose` projected by `camera`, and their squared distances to the measured
// landmarks of `keyframe`, summed.
struct Reprojection {
  std::array<Eigen::Vector2d, kNumLandmarks> pixel;
  double sum_sq_px2 = 0;
  int count = 0;
  double rms_px() const { return std::sqrt(sum_sq_px2 / count); }
};
Reprojection Reproject(const BodyModel& model,
                       const PinholeCamera& camera,
                       const BodyPose& pose,
                       const Keyframe& keyframe,
                       const std::array<bool, kNumLandmarks>& measured) {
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

ceres::Solver::Options SolverOptions(int max_iterations) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = max_iterations;
  o.function_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.gradient_tolerance = 1e-14;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.num_threads = 1;  // deterministic
  return o;
}

// Adds keyframe `kf`'s residuals and priors to `problem`.
void AddKeyframe(ceres::Problem* problem,
                 const BodyDimensions* nominal,
                 const PinholeCamera* camera,
                 const Keyframe& keyframe,
                 const std::array<bool, kNumLandmarks>& measured,
                 const std::vector<Part>& exclude,
                 double* log_factors,
                 KeyframeState* state,
                 bool planar = true) {
  auto functor = std::make_unique<KeyframeResidual>();
  functor->nominal = nominal;
  functor->camera = camera;
  functor->facing = FacingRotation(state->facing);
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (measured[l]) functor->observed.emplace_back(LandmarkAt(l), *keyframe.joints[l]);
  }
  const int num_residuals = 2 * static_cast<int>(functor->observed.size());
  problem->AddResidualBlock(new ceres::NumericDiffCostFunction<KeyframeResidual,
                                                               ceres::CENTRAL,
                                                               ceres::DYNAMIC,
                                                               kNumLengthFactors,
                                                               3,
                                                               kNumRotationParameters>(
                                functor.release(), ceres::TAKE_OWNERSHIP, num_residuals),
                            nullptr,
                            log_factors,
                            state->root.data(),
                            state->rotation.data());
  problem->AddResidualBlock(
      new WeightedDifference(std::vector<double>(kNumRotationParameters, 0.0), kPosePriorPxPerRad),
      nullptr,
      state->rotation.data());
  // Twin limbs where the landmarks leave an angle free: one of the six ends (elbow, wrist, hand
  // tip of both arms; knee, ankle, toe of both legs) is not measured. Fully measured limbs get no
  // prior at all (it could only bias them), nor do limbs with an excluded part (not guessed).
  std::vector<Part> twinned;
  for (Part upper : {Part::kLUpperArm, Part::kLThigh}) {
    bool all_measured = true;
    for (Part limb : {upper, TwinLimb(upper)}) {
      for (int k = 0; k < 3; ++k)
        all_measured = all_measured && measured[Index(*LandmarkAtPartEnd(PartAt(Index(limb) + k)))];
    }
    if (!LimbExcluded(upper, exclude) && !LimbExcluded(TwinLimb(upper), exclude) && !all_measured)
      twinned.push_back(upper);
  }
  if (!twinned.empty()) {
    // The mirror maps a rotation vector (x, y, z) in the body frame to (x, -y, -z); in the camera
    // frame about the optical axis that is the z-z entry of F diag(1, -1, -1) F^T.
    const Eigen::Matrix3d F = FacingRotation(state->facing);
    const double mirror_sign = (F * Eigen::Vector3d(1, -1, -1).asDiagonal() * F.transpose())(2, 2);
    problem->AddResidualBlock(
        new MirroredLimbsPrior(std::move(twinned), mirror_sign, kTwinPriorPxPerRad),
        nullptr,
        state->rotation.data());
  }
  if (!planar) return;
  // The planar configuration: only the z component of each rotation vector moves.
  std::vector<int> constant;
  for (int i = 0; i < kNumParts; ++i) {
    constant.push_back(3 * i);
    constant.push_back(3 * i + 1);
  }
  problem->SetManifold(state->rotation.data(),
                       new ceres::SubsetManifold(kNumRotationParameters, constant));
}

}  // namespace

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
                       : facing == Facing::kAway      ? kPi
                       : facing == Facing::kImageLeft ? kPi / 2
                                                      : -kPi / 2;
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

Part TwinLimb(Part upper) {
  // Parts of a side are three apart: l_upper_arm, l_forearm, l_hand, r_upper_arm, ...
  switch (upper) {
    case Part::kLUpperArm:
      return Part::kRUpperArm;
    case Part::kRUpperArm:
      return Part::kLUpperArm;
    case Part::kLThigh:
      return Part::kRThigh;
    case Part::kRThigh:
      return Part::kLThigh;
    default:
      break;
  }
  VMOCAP_CHECK(false) << PartName(upper) << " is not a limb's upper part";
  return upper;
}

Eigen::Quaterniond MirrorRotation(const Eigen::Quaterniond& q) {
  return Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
}

bool LimbExcluded(Part upper, const std::vector<Part>& exclude) {
  for (int k = 0; k < 3; ++k) {
    if (std::find(exclude.begin(), exclude.end(), PartAt(Index(upper) + k)) != exclude.end())
      return true;
  }
  return false;
}

std::vector<Part> LimbsWithUnseenTwins(const std::array<bool, kNumLandmarks>& seen,
                                       const std::vector<Part>& exclude) {
  std::vector<Part> limbs;
  for (Part upper : {Part::kLUpperArm, Part::kRUpperArm, Part::kLThigh, Part::kRThigh}) {
    const Part twin = TwinLimb(upper);
    if (!LimbExcluded(twin, exclude) && LimbSeen(upper, seen) && !LimbSeen(twin, seen))
      limbs.push_back(upper);
  }
  return limbs;
}

bool LimbSeen(Part upper, const std::array<bool, kNumLandmarks>& seen) {
  for (int k = 0; k < 3; ++k) {
    const auto end = LandmarkAtPartEnd(PartAt(Index(upper) + k));
    if (end && seen[Index(*end)]) return true;
  }
  return false;
}

void CopyToTwinLimb(Part upper, BodyPose* pose) {
  const Part twin = TwinLimb(upper);
  for (int k = 0; k < 3; ++k)
    pose->rotation[Index(twin) + k] = MirrorRotation(pose->rotation[Index(upper) + k]);
}

KeyframeFit FitKeyframes(const KeysFile& keys,
                         const PinholeCamera& camera,
                         const std::string& keys_path,
                         const KeyframeFitOptions& options) {
  VMOCAP_CHECK(camera.IsValid()) << "camera";
  VMOCAP_CHECK(options.nominal_height_m > 0) << options.nominal_height_m;
  const BodyDimensions nominal = BodyDimensions::ForHeight(options.nominal_height_m);
  const BodyModel nominal_model(nominal);
  const int n = static_cast<int>(keys.keyframes.size());
  std::vector<std::array<bool, kNumLandmarks>> measured(n);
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

  // Stage 1: each keyframe alone with nominal proportions, for each facing; keep the facing with
  // the best reprojection, anatomical plausibility breaking near-ties (side views, whose mirror
  // facings reproject alike). Only near-ties: a penalty added to every facing's RMS chose the
  // facing away from the camera for CMU 14_14's jumping jacks (front view, arms overhead at frame
  // 64: camera facing 8.99 px RMS with its foreshortened feet turned 2.5 rad, away 35.2 px), and
  // the joint fit then shrank the hips to reproject that mirror image.
  constexpr double kViolationPxPerRad = 20.0;
  constexpr double kTieFraction = 0.1, kTiePx = 0.5;
  std::vector<KeyframeState> states(n);
  for (int i = 0; i < n; ++i) {
    struct Candidate {
      KeyframeState state;
      double rms, violation;
    };
    std::vector<Candidate> candidates;
    for (Facing facing :
         {Facing::kCamera, Facing::kAway, Facing::kImageLeft, Facing::kImageRight}) {
      KeyframeState s = InitialState(nominal_model, camera, keys.keyframes[i], measured[i], facing);
      std::array<double, kNumLengthFactors> factors{};
      ceres::Problem problem;
      AddKeyframe(&problem,
                  &nominal,
                  &camera,
                  keys.keyframes[i],
                  measured[i],
                  keys.exclude,
                  factors.data(),
                  &s);
      problem.SetParameterBlockConstant(factors.data());
      ceres::Solver::Summary summary;
      ceres::Solve(SolverOptions(options.max_iterations), &problem, &summary);
      int num_measured = 0;
      for (bool m : measured[i]) num_measured += m;
      const double rms = std::sqrt(2 * summary.final_cost / num_measured);
      const double violation = AnatomicalViolation(
          PoseFromParameters(s.root.data(), s.rotation.data(), FacingRotation(facing)));
      candidates.push_back({s, rms, violation});
    }
    double best_rms = std::numeric_limits<double>::infinity();
    for (const Candidate& c : candidates) best_rms = std::min(best_rms, c.rms);
    double best_score = std::numeric_limits<double>::infinity();
    for (const Candidate& c : candidates) {
      if (c.rms > best_rms * (1 + kTieFraction) + kTiePx) continue;
      const double score = c.rms + kViolationPxPerRad * c.violation;
      if (score < best_score) {
        best_score = score;
        states[i] = c.state;
      }
    }
  }

  // Stage 2: all keyframes together with shared segment lengths; the keyframes `in_3d` names with
  // every rotation free (stage 3), the others in the image plane. Under planar motion the lengths
  // are the image lengths of every frame, which foreshortening breaks: in vmocap synth's front-view
  // jumping jacks (CMU 14_14, keys 0 and 123) truth's forearms run 26-45 px in the image (39 and
  // 26-31 at the keys), shins 52-78, feet 14-36, while the fit shares 35, 65-67 and 18-24 (upper
  // arms, in the plane: truth 60-65, fit 61-63). Length errors of that size are most of what the
  // planar result's wrists, ankles and toes are off there (template-ik + refine: 8-10, 6-7 and 11
  // px mean).
  std::array<double, kNumLengthFactors> log_factors{};
  const auto fit_together = [&](const std::vector<char>& in_3d) {
    ceres::Problem problem;
    for (int i = 0; i < n; ++i) {
      AddKeyframe(&problem,
                  &nominal,
                  &camera,
                  keys.keyframes[i],
                  measured[i],
                  keys.exclude,
                  log_factors.data(),
                  &states[i],
                  /*planar=*/!in_3d[i]);
    }
    problem.AddResidualBlock(
        new WeightedDifference(std::vector<double>(kNumLengthFactors, 0.0), kLengthPriorPxPerLog),
        nullptr,
        log_factors.data());
    ceres::Solver::Summary summary;
    ceres::Solve(SolverOptions(options.max_iterations), &problem, &summary);
  };
  fit_together(std::vector<char>(n, 0));

  // Stage 3: the keyframes the planar fit leaves off by more than options.out_of_plane_above_px
  // get every rotation free in 3D, from the planar fit, so that a limb the image shows
  // foreshortened turns out of the image plane instead of leaving its landmarks off; the others
  // stay planar (and keep sharing the lengths). At the planar pose the reprojection does not
  // change to first order with an out-of-plane turn, so each limb starts turned 0.05 rad the
  // anatomical way (arms and thighs forward, elbows and knees flexing), which also picks the side
  // of the image plane the limb turns to. Measured (vmocap track --init linear --no-refine, eval;
  // keyframe fit RMS px, mean 3D error mm): CMU jumping jacks keyed every 8 frames 2.80 -> 0.24
  // px, 384 -> 222 mm; CMU walk every 8 frames 5.02 -> 0.19 px, 573 -> 337 mm; the real balance
  // and dribble clips 21.2 -> 4.7 and 26.5 -> 9.2 px. Applied to every keyframe of bench paper's
  // clips (planar fits at 0.05-0.17 px), planar template-ik + refine: shelf 2.33 -> 2.07, walk
  // 1.14 -> 1.53 px (the walk's keyframes turn out of the plane in ways the planar tracking then
  // cannot undo): the pipeline fits 3D keyframes for --mode 3d only.
  std::vector<char> in_3d(n, 0);
  const BodyModel planar_model(DimensionsFromFactors(nominal, log_factors.data()));
  for (int i = 0; i < n; ++i) {
    const BodyPose pose = PoseFromParameters(
        states[i].root.data(), states[i].rotation.data(), FacingRotation(states[i].facing));
    in_3d[i] = Reproject(planar_model, camera, pose, keys.keyframes[i], measured[i]).rms_px() >
               options.out_of_plane_above_px;
  }
  if (std::find(in_3d.begin(), in_3d.end(), 1) != in_3d.end()) {
    // At the planar pose the reprojection does not change to first order with an out-of-plane
    // turn: each limb part starts turned kNudgeRad about the body's x axis the anatomical way
    // (arms and thighs forward, elbows and knees flexing), which also picks the side of the image
    // plane a foreshortened part turns to. That choice is the weak point: a forearm keyed pointing
    // at the camera can end up pointing away (keyframe_fit_test); starting instead from the
    // tilt its foreshortening implies got that case right but CMU's 3D errors worse (jacks keyed
    // every 8 frames 222 -> 444 mm, walk 337 -> 448 mm). Tried after this stage and not kept:
    // refitting each limb of each 3D keyframe with each combination of its two parts reflected
    // through the image plane, keeping the most plausible (AnatomicalViolation, as for the facing)
    // where that lowers the violation by 0.1 rad or more. The jacks' keyframes went from 0.89 and
    // 2.44 rad to 0.38 and 0.75 and the real dribble's fit 9.21 -> 6.09 px RMS, but template-ik +
    // refine --mode 3d went jumping jacks 8.55 -> 6.28 px mean, CMU 131_01 walk 13.74 -> 14.78 (its
    // last keyframe's right arm truly points up and back; "both parts forward" is as plausible as
    // that and was chosen), real dribble and balance mean residual 15.71 -> 18.53 and 12.00
    // -> 12.66: with a ball-jointed shoulder either tilt of an arm is plausible, so the violation
    // does not tell them apart.
    constexpr double kNudgeRad = 0.05;
    const std::pair<Part, double> nudges[] = {{Part::kLUpperArm, -kNudgeRad},
                                              {Part::kRUpperArm, -kNudgeRad},
                                              {Part::kLForearm, -kNudgeRad},
                                              {Part::kRForearm, -kNudgeRad},
                                              {Part::kLThigh, -kNudgeRad},
                                              {Part::kRThigh, -kNudgeRad},
                                              {Part::kLShin, kNudgeRad},
                                              {Part::kRShin, kNudgeRad}};
    for (int i = 0; i < n; ++i) {
      if (!in_3d[i]) continue;
      const Eigen::Matrix3d F = FacingRotation(states[i].facing);
      for (const auto& [part, angle] : nudges) {
        if (std::find(keys.exclude.begin(), keys.exclude.end(), part) != keys.exclude.end())
          continue;
        const Eigen::Vector3d v = F * Eigen::Vector3d(angle, 0, 0);  // about the body's x axis
        for (int c = 0; c < 3; ++c) states[i].rotation[3 * Index(part) + c] += v[c];
      }
    }
    fit_together(in_3d);
  }

  // Scale the person (and every depth with it) to the nominal height: the projection is unchanged.
  KeyframeFit fit;
  fit.dimensions = DimensionsFromFactors(nominal, log_factors.data());
  const double scale = options.nominal_height_m / fit.dimensions.Height();
  for (double* length : {&fit.dimensions.waist,
                         &fit.dimensions.chest,
                         &fit.dimensions.neck,
                         &fit.dimensions.head,
                         &fit.dimensions.shoulder_half_width,
                         &fit.dimensions.shoulder_drop,
                         &fit.dimensions.hip_half_width,
                         &fit.dimensions.upper_arm,
                         &fit.dimensions.forearm,
                         &fit.dimensions.hand,
                         &fit.dimensions.thigh,
                         &fit.dimensions.shin,
                         &fit.dimensions.foot_length,
                         &fit.dimensions.foot_drop}) {
    *length *= scale;
  }
  const BodyModel model(fit.dimensions);
  double sum_sq = 0;
  int total = 0;
  for (int i = 0; i < n; ++i) {
    FittedKeyframe out;
    out.frame = keys.keyframes[i].frame;
    out.facing = states[i].facing;
    out.measured = measured[i];
    out.pose = PoseFromParameters(
        states[i].root.data(), states[i].rotation.data(), FacingRotation(out.facing));
    out.pose.root_position *= scale;
    // A limb this keyframe shows none of takes its twin's pose here, mirrored, even where another
    // keyframe shows the limb itself. Holding the joint angles (parent_from_part) of the nearest
    // keyframe that shows it instead was measured and dropped. It is nearer the truth at the
    // keyframe itself (r_hand_tip at the last keyframe: shelf reach 78 -> 0.2 px; builtin:walk
    // clips whose last keyframe shows nothing of the far arm 29.9 -> 29.3, 27.9 -> 31.8, 56.1 ->
    // 6.6, 36.5 -> 28.0), but that pose is only one end of the interpolation the unseen limb
    // follows between keyframes: on the shelf the arm then hangs throughout while it truly flexes
    // forward for the low shelf, out of the refinement's reach (vmocap bench paper, shelf
    // template-ik + refine 2.52 -> 4.27 px mean, visible 1.08 -> 2.40, r_elbow 5.3 -> 17.6); on
    // the walks the whole clip's mean went 3.09 -> 2.95, 3.68 -> 2.78, 4.04 -> 3.66, 4.35 -> 4.55.
    // The twin's pose can show a landmark the user did not key (the shelf reach's last keyframe:
    // the far hand tip peeks past the near arm). Taking instead the first guess that hides all of
    // the limb's landmarks (twin's pose, the nearest keyframe's, the rest pose) was measured too:
    // it picks the nearest keyframe's there and the shelf went 2.40 -> 4.66 px mean (r_hand_tip
    // 18.9 -> 32.2) for the same reason; the rest pose alone, relative to a trunk bent 57 degrees,
    // swings the arm back (4.61).
    for (Part upper : LimbsWithUnseenTwins(measured[i], keys.exclude))
      CopyToTwinLimb(upper, &out.pose);
    const Reprojection reprojection =
        Reproject(model, camera, out.pose, keys.keyframes[i], measured[i]);
    out.pixel = reprojection.pixel;
    out.rms_px = reprojection.rms_px();
    sum_sq += reprojection.sum_sq_px2;
    total += reprojection.count;
    fit.keyframes.push_back(out);
  }
  fit.rms_px = std::sqrt(sum_sq / total);
  return fit;
}

}  // namespace vmocap
