// The Ceres costs of the 3D keyframe fit: reprojection, joint limits, plausibility, depth hints.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <optional>

#include "vmocap/core/error.h"
#include "vmocap/trajectory/joint_limits.h"
#include "vmocap/trajectory/joint_limits_internal.h"
#include "vmocap/trajectory/keyframe_fit3d_internal.h"
#include "vmocap/trajectory/limb_symmetry.h"

namespace vmocap::keyframe_internal {
namespace {

// Weights, pixels of residual per radian (limits: kJointLimitPxPerRad, near-hard, a degree beyond
// costs ~1 px), per unit of sine (hints). Plausibility decides between depth sides the limits
// allow.
constexpr double kPlausibilityPxPerRad = 3.0;
// The relaxed pose's pull, pixels per usual spread: weak, so that it only chooses where the
// landmarks and limits leave a choice (a twist no landmark shows, a contorted depth side).
constexpr double kNaturalnessPx = 0.1;
// An arm's or leg's long bone seen nearly in the image plane is kept nearly in it where its length
// (shared by left and right and by every keyframe) is a little longer than it shows: kInPlanePx *
// kInPlaneSine * tanh(s / kInPlaneSine) for the sine s of its angle to the plane trades a fraction
// of a pixel for a turn in depth of unknown side, and hardly pulls a part seen foreshortened
// (chosen on the renders, not measured apart: docs/experiments/keyframes.md#K10).
constexpr double kInPlanePx = 2.0;
constexpr double kInPlaneSine = 0.2;
// Pixels of residual per radius of an arm inside the trunk (or per hip width of crossed legs).
constexpr double kPenetrationPx = 5.0;
constexpr double kHintPx = 50.0;
// A hinted segment is held at least this far (sine of the angle) on its side of the image plane.
constexpr double kHintMarginSine = 0.05;
// As in the planar fit (keyframe_costs.cc): the pose prior and the mirrored-twin prior.
constexpr double kPosePriorPxPerRad = 1e-3;
constexpr double kTwinPriorPxPerRad = 1e-2;

bool Excluded(const std::vector<Part>& exclude, Part part) {
  return std::find(exclude.begin(), exclude.end(), part) != exclude.end();
}

// The residuals of one keyframe that need the model's kinematics.
struct Keyframe3dResidual {
  double height_m;
  const PinholeCamera* camera;
  Eigen::Matrix3d facing;
  std::vector<std::pair<Landmark, Eigen::Vector2d>> observed;
  std::vector<std::pair<Part, DepthHint>> hints;
  std::vector<Part> in_plane;  // upper arms, forearms, thighs and shins not excluded

  int NumResiduals() const {
    return 2 * static_cast<int>(observed.size()) + kNumLimitResiduals + kNumPlausibilityResiduals +
           kNumNaturalnessResiduals + kNumPenetrationResiduals +
           static_cast<int>(hints.size() + in_plane.size());
  }

  // The model of the last shape evaluated (numeric differentiation mostly varies the pose).
  mutable Shape cached_shape;
  mutable std::optional<BodyModel> cached_model;
  // Per part, the rotation parameters last evaluated and what they alone decide: the part's
  // rotation and its limit and naturalness residuals. Numeric differentiation moves one parameter
  // at a time, so most evaluations recompute one or two parts' blocks, not sixteen (the values are
  // the same as computing every block).
  struct PartCache {
    bool valid = false;
    std::array<double, 3> parameters{};
    Eigen::Quaterniond rotation;
  };
  mutable std::array<PartCache, kNumParts> part_cache;
  mutable std::array<double, kNumLimitResiduals> limit_cache{};
  mutable std::array<double, kNumNaturalnessResiduals> naturalness_cache{};

  // The offsets of each part's block in the limit and naturalness residuals.
  struct Offsets {
    std::array<int, kNumParts> limit{}, naturalness{};
  };
  static const Offsets& BlockOffsets() {
    static const Offsets offsets = [] {
      Offsets o;
      std::array<double, kNumLimitResiduals + kNumNaturalnessResiduals> scratch{};
      const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
      int at = 0;
      for (Part part : LimitResidualParts()) {
        o.limit[Index(part)] = at;
        at = static_cast<int>(PartLimitResiduals(part, identity, scratch.data() + at) -
                              scratch.data());
      }
      VMOCAP_CHECK(at == kNumLimitResiduals) << at;
      at = 0;
      for (Part part : NaturalnessResidualParts()) {
        o.naturalness[Index(part)] = at;
        at = static_cast<int>(PartNaturalnessResiduals(part, identity, scratch.data() + at) -
                              scratch.data());
      }
      VMOCAP_CHECK(at == kNumNaturalnessResiduals) << at;
      return o;
    }();
    return offsets;
  }

  // The pose of `root` and `rotation`, recomputing the cached blocks of the parts that moved.
  BodyPose CachedPose(const double* root, const double* rotation) const {
    const Offsets& offsets = BlockOffsets();
    BodyPose pose;
    pose.root_position = Eigen::Vector3d(root[0], root[1], root[2]);
    for (int i = 0; i < kNumParts; ++i) {
      PartCache& c = part_cache[i];
      const double* v = rotation + 3 * i;
      if (!c.valid || !std::equal(v, v + 3, c.parameters.begin())) {
        c.valid = true;
        std::copy(v, v + 3, c.parameters.begin());
        c.rotation = PartRotationFromParameters(i, rotation, facing);
        if (i != Index(Part::kWaist)) {
          PartLimitResiduals(PartAt(i), c.rotation, limit_cache.data() + offsets.limit[i]);
          PartNaturalnessResiduals(
              PartAt(i), c.rotation, naturalness_cache.data() + offsets.naturalness[i]);
        }
      }
      pose.rotation[i] = c.rotation;
    }
    return pose;
  }

  bool operator()(const double* shape,
                  const double* root,
                  const double* rotation,
                  double* residual) const {
    if (!(root[2] > 1e-3)) return false;  // behind the camera: reject the step
    if (!cached_model || !std::equal(shape, shape + kNumShapeParameters, cached_shape.begin())) {
      std::copy(shape, shape + kNumShapeParameters, cached_shape.begin());
      cached_model.emplace(DimensionsFromShape(shape, height_m));
    }
    const BodyModel& model = *cached_model;
    const BodyPose pose = CachedPose(root, rotation);
    BodyKinematics k;
    ForwardKinematics(model, pose, &k);
    for (const auto& [landmark, pixel] : observed) {
      const LandmarkAnchor& a = model.anchor(landmark);
      const Eigen::Vector3d p = k.ToCamera(a.part, a.point_in_part);
      if (!(p.z() > 1e-3)) return false;
      const Eigen::Vector2d r = camera->Project(p) - pixel;
      *residual++ = r.x();
      *residual++ = r.y();
    }
    for (double r : limit_cache) *residual++ = r * kJointLimitPxPerRad;
    PlausibilityResiduals(pose, residual);
    for (int i = 0; i < kNumPlausibilityResiduals; ++i) *residual++ *= kPlausibilityPxPerRad;
    for (double r : naturalness_cache) *residual++ = r * kNaturalnessPx;
    PenetrationResiduals(model, k, residual);
    for (int i = 0; i < kNumPenetrationResiduals; ++i) *residual++ *= kPenetrationPx;
    for (Part part : in_plane) {
      *residual++ = kInPlanePx * kInPlaneSine * std::tanh(DepthSine(model, k, part) / kInPlaneSine);
    }
    for (const auto& [part, hint] : hints) {
      const double sine = DepthSine(model, k, part);
      *residual++ =
          kHintPx * std::max(0.0, kHintMarginSine + (hint == DepthHint::kAway ? -sine : sine));
    }
    return true;
  }
};

// weight * (w_limb - mirror(w_twin)) for the three parts of each pair of twin limbs in `uppers`
// (left upper parts), w = F^T v the body-frame rotation vector of a part relative to its parent
// (mirror: (x, y, z) -> (x, -y, -z)).
struct MirroredLimbs3dResidual {
  std::vector<Part> uppers;
  Eigen::Matrix3d facing;
  double weight;
  bool operator()(const double* rotation, double* residual) const {
    auto body = [&](Part part) {
      return Eigen::Vector3d(facing.transpose() *
                             Eigen::Map<const Eigen::Vector3d>(rotation + 3 * Index(part)));
    };
    for (Part upper : uppers) {
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d limb = body(PartAt(Index(upper) + k));
        const Eigen::Vector3d twin = body(PartAt(Index(TwinLimb(upper)) + k));
        const Eigen::Vector3d r = weight * (limb - twin.cwiseProduct(Eigen::Vector3d(1, -1, -1)));
        for (int c = 0; c < 3; ++c) *residual++ = r[c];
      }
    }
    return true;
  }
};

}  // namespace

double PoseCost(const BodyModel& model, const BodyPose& pose) {
  double r[kNumLimitResiduals + kNumPlausibilityResiduals + kNumNaturalnessResiduals +
           kNumPenetrationResiduals];
  double* out = r;
  JointLimitResiduals(pose, out);
  for (int i = 0; i < kNumLimitResiduals; ++i) *out++ *= kJointLimitPxPerRad;
  PlausibilityResiduals(pose, out);
  for (int i = 0; i < kNumPlausibilityResiduals; ++i) *out++ *= kPlausibilityPxPerRad;
  NaturalnessResiduals(pose, out);
  for (int i = 0; i < kNumNaturalnessResiduals; ++i) *out++ *= kNaturalnessPx;
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  PenetrationResiduals(model, k, out);
  for (int i = 0; i < kNumPenetrationResiduals; ++i) *out++ *= kPenetrationPx;
  double sum = 0;
  for (double v : r) sum += v * v;
  return 0.5 * sum;
}

KeyframeState StateFromPose(const BodyPose& pose, Facing facing) {
  KeyframeState s;
  s.facing = facing;
  s.root = {pose.root_position.x(), pose.root_position.y(), pose.root_position.z()};
  const Eigen::Matrix3d F = FacingRotation(facing);
  for (int i = 0; i < kNumParts; ++i) {
    const Eigen::Matrix3d r = pose.rotation[i].toRotationMatrix();
    // PoseFromParameters: camera_from_waist = Exp(v_0) F; parent_from_part = F^T Exp(v_i) F.
    const Eigen::AngleAxisd aa(i == 0 ? Eigen::Matrix3d(r * F.transpose())
                                      : Eigen::Matrix3d(F * r * F.transpose()));
    const Eigen::Vector3d v = aa.angle() * aa.axis();
    for (int c = 0; c < 3; ++c) s.rotation[3 * i + c] = v[c];
  }
  return s;
}

double DepthSine(const BodyModel& model, const BodyKinematics& kinematics, Part part) {
  // The trunk's parts: their right-to-left line (hip joints, shoulder joints).
  const bool trunk = part == Part::kWaist || part == Part::kChest;
  const Part right = part == Part::kWaist ? Part::kRThigh : Part::kRUpperArm;
  const Part left = part == Part::kWaist ? Part::kLThigh : Part::kLUpperArm;
  const Eigen::Vector3d a =
      trunk ? kinematics.joint_position[Index(right)] : kinematics.joint_position[Index(part)];
  const Eigen::Vector3d b = trunk ? kinematics.joint_position[Index(left)]
                                  : kinematics.ToCamera(part, model.end_in_part(part));
  const Eigen::Vector3d d = b - a;
  return d.dot((a + b).normalized()) / std::max(d.norm(), 1e-12);
}

std::array<Eigen::Matrix3d, kNumParts> CameraRotations(const BodyPose& pose) {
  std::array<Eigen::Matrix3d, kNumParts> w;
  for (int i = 0; i < kNumParts; ++i) {
    const std::optional<Part> parent = ParentOf(PartAt(i));
    w[i] = (parent ? w[Index(*parent)] : Eigen::Matrix3d::Identity()) *
           pose.rotation[i].toRotationMatrix();
  }
  return w;
}

BodyPose WithCameraRotation(const BodyPose& pose,
                            Part part,
                            const Eigen::Matrix3d& camera_from_part) {
  std::array<Eigen::Matrix3d, kNumParts> w = CameraRotations(pose);
  w[Index(part)] = camera_from_part;
  BodyPose out = pose;
  for (int i = 0; i < kNumParts; ++i) {
    const std::optional<Part> parent = ParentOf(PartAt(i));
    if (PartAt(i) != part && parent != part) continue;
    const Eigen::Matrix3d parent_rotation =
        parent ? w[Index(*parent)] : Eigen::Matrix3d::Identity();
    out.rotation[i] = Eigen::Quaterniond(parent_rotation.transpose() * w[i]).normalized();
  }
  return out;
}

void AddKeyframe3d(ceres::Problem* problem,
                   double height_m,
                   const PinholeCamera* camera,
                   const Keyframe& keyframe,
                   const Measured& measured,
                   const std::vector<Part>& exclude,
                   double* shape,
                   KeyframeState* state) {
  auto functor = std::make_unique<Keyframe3dResidual>();
  functor->height_m = height_m;
  functor->camera = camera;
  functor->facing = FacingRotation(state->facing);
  for (int l = 0; l < kNumLandmarks; ++l) {
    if (measured[l]) functor->observed.emplace_back(LandmarkAt(l), *keyframe.joints[l]);
  }
  for (int p = 0; p < kNumParts; ++p) {
    if (keyframe.depth[p] && !Excluded(exclude, PartAt(p)))
      functor->hints.emplace_back(PartAt(p), *keyframe.depth[p]);
    const Part part = PartAt(p);
    const bool long_bone = part == Part::kLUpperArm || part == Part::kLForearm ||
                           part == Part::kRUpperArm || part == Part::kRForearm ||
                           part == Part::kLThigh || part == Part::kLShin || part == Part::kRThigh ||
                           part == Part::kRShin;
    if (long_bone && !Excluded(exclude, part)) functor->in_plane.push_back(part);
  }
  const int num_residuals = functor->NumResiduals();
  problem->AddResidualBlock(new ceres::NumericDiffCostFunction<Keyframe3dResidual,
                                                               ceres::CENTRAL,
                                                               ceres::DYNAMIC,
                                                               kNumShapeParameters,
                                                               3,
                                                               kNumRotationParameters>(
                                functor.release(), ceres::TAKE_OWNERSHIP, num_residuals),
                            nullptr,
                            shape,
                            state->root.data(),
                            state->rotation.data());
  problem->AddResidualBlock(
      NewWeightedDifference(std::vector<double>(kNumRotationParameters, 0.0), kPosePriorPxPerRad),
      nullptr,
      state->rotation.data());
  // Twin limbs where one of the six ends is not measured (as the planar fit's prior).
  std::vector<Part> twinned = TwinnedLimbs(measured, exclude);
  if (!twinned.empty()) {
    const int n = 9 * static_cast<int>(twinned.size());
    problem->AddResidualBlock(
        new ceres::NumericDiffCostFunction<MirroredLimbs3dResidual,
                                           ceres::CENTRAL,
                                           ceres::DYNAMIC,
                                           kNumRotationParameters>(
            new MirroredLimbs3dResidual{
                std::move(twinned), FacingRotation(state->facing), kTwinPriorPxPerRad},
            ceres::TAKE_OWNERSHIP,
            n),
        nullptr,
        state->rotation.data());
  }
}

}  // namespace vmocap::keyframe_internal
