// Joint limits and plausibility of a pose for the 3D keyframe fit, as dead-zone residuals; the
// limits also for other solvers (joint_limits.h).
#include "vmocap/trajectory/joint_limits.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include "vmocap/core/error.h"
#include "vmocap/trajectory/joint_limits_internal.h"

namespace vmocap::keyframe_internal {
namespace {

struct Range {
  double low, high;
};

// +1 for a part of the subject's left arm or leg (outward is +x), -1 for the right's and the trunk.
double Outward(Part part) {
  const int i = Index(part);
  const bool left = (i >= Index(Part::kLUpperArm) && i <= Index(Part::kLHand)) ||
                    (i >= Index(Part::kLThigh) && i <= Index(Part::kLFoot));
  return left ? 1.0 : -1.0;
}

// Radians of `value` outside `range`.
double Beyond(double value, Range range) {
  return std::max(0.0, range.low - value) + std::max(0.0, value - range.high);
}

// The segment's direction (+y at rest) of a part relative to its parent, its angles, and its twist
// about itself (the rotation left after the minimal swing from +y to that direction).
struct Swing {
  Eigen::Vector3d direction;
  double twist;
};
Swing SwingTwist(const Eigen::Quaterniond& q) {
  Swing s;
  s.direction = q * Eigen::Vector3d::UnitY();
  const Eigen::Quaterniond swing =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitY(), s.direction);
  const Eigen::Quaterniond twist = swing.conjugate() * q;
  s.twist = std::remainder(2 * std::atan2(twist.y(), twist.w()), 2 * std::numbers::pi);
  return s;
}

// The twist of an upper arm (rotation `q` relative to the chest, `outward` +1 for the left) about
// itself, measured from the T-pose: the arm's frame against the frame the minimal swing from the
// T-pose (arm straight out sideways) gives; 0 at rest, defined everywhere except an arm pointing
// straight across the body.
double UpperArmTwist(const Eigen::Quaterniond& q, double outward) {
  const Eigen::Quaterniond t_pose(
      Eigen::AngleAxisd(-outward * std::numbers::pi / 2, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d d = q * Eigen::Vector3d::UnitY();
  const Eigen::Quaterniond swing =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(outward, 0, 0), d) * t_pose;
  const Eigen::Quaterniond twist = swing.conjugate() * q;
  return std::remainder(2 * std::atan2(twist.y(), twist.w()), 2 * std::numbers::pi);
}

// The rotation vector of `q`, radians (angle in [0, pi]).
Eigen::Vector3d RotationVector(const Eigen::Quaterniond& q) {
  const Eigen::AngleAxisd aa(q.normalized());
  return aa.angle() * aa.axis();
}

// Writes 3 residuals of a rotation vector against a range per axis.
double* RotationVectorLimits(
    const Eigen::Quaterniond& q, Range x, Range y, Range z, double* residual) {
  const Eigen::Vector3d w = RotationVector(q);
  *residual++ = Beyond(w.x(), x);
  *residual++ = Beyond(w.y(), y);
  *residual++ = Beyond(w.z(), z);
  return residual;
}

// Flexion of a hinge (the segment's angle in the body's sagittal plane, towards +z for a knee and
// -z for an elbow), its sideways angle, and its twist, as 3 residuals.
double* HingeLimits(const Eigen::Quaterniond& q,
                    double back_sign,
                    Range flexion,
                    Range side,
                    Range twist,
                    double* residual) {
  const Swing s = SwingTwist(q);
  const Eigen::Vector3d& d = s.direction;
  *residual++ = Beyond(std::atan2(back_sign * d.z(), d.y()), flexion);
  *residual++ = Beyond(std::asin(std::clamp(d.x(), -1.0, 1.0)), side);
  *residual++ = Beyond(s.twist, twist);
  return residual;
}

}  // namespace

double* PartLimitResiduals(Part part, const Eigen::Quaterniond& q, double* residual) {
  const double outward = Outward(part);
  switch (part) {
    // Spine, neck and head: flexion (+x brings the top forward), twist (y), side bend (z).
    case Part::kChest:
      return RotationVectorLimits(q, {-0.5, 1.0}, {-0.7, 0.7}, {-0.6, 0.6}, residual);
    case Part::kNeck:
      return RotationVectorLimits(q, {-0.8, 1.0}, {-0.8, 0.8}, {-0.7, 0.7}, residual);
    case Part::kHead:
      return RotationVectorLimits(q, {-0.6, 0.8}, {-0.8, 0.8}, {-0.5, 0.5}, residual);
    case Part::kLThigh:
    case Part::kRThigh: {
      // Hip: forward flexion, abduction (outward), twist.
      const Swing hip = SwingTwist(q);
      *residual++ = Beyond(std::atan2(-hip.direction.z(), hip.direction.y()), {-0.7, 2.4});
      *residual++ =
          Beyond(std::asin(std::clamp(outward * hip.direction.x(), -1.0, 1.0)), {-0.6, 1.2});
      *residual++ = Beyond(hip.twist, {-0.8, 0.8});
      return residual;
    }
    case Part::kLUpperArm:
    case Part::kRUpperArm:
      *residual++ = Beyond(UpperArmTwist(q, outward), {-2.0, 2.0});
      return residual;
    // Knee and elbow: hinges; the forearm twists (pronation) about itself.
    case Part::kLShin:
    case Part::kRShin:
      return HingeLimits(q, 1.0, {-0.15, 2.6}, {-0.25, 0.25}, {-0.4, 0.4}, residual);
    case Part::kLForearm:
    case Part::kRForearm:
      return HingeLimits(q, -1.0, {-0.15, 2.7}, {-0.4, 0.4}, {-1.8, 1.8}, residual);
    // Wrist and ankle: flexion (x), twist (y), deviation (z).
    case Part::kLHand:
    case Part::kRHand:
      return RotationVectorLimits(q, {-1.3, 1.3}, {-0.5, 0.5}, {-0.7, 0.7}, residual);
    case Part::kLFoot:
    case Part::kRFoot:
      return RotationVectorLimits(q, {-0.5, 0.9}, {-0.4, 0.4}, {-0.5, 0.5}, residual);
    case Part::kWaist:
      return residual;  // the root: no joint
  }
  return residual;
}

std::span<const Part> LimitResidualParts() {
  using P = Part;
  static constexpr Part kOrder[] = {P::kChest,
                                    P::kNeck,
                                    P::kHead,
                                    P::kLThigh,
                                    P::kLUpperArm,
                                    P::kLShin,
                                    P::kLForearm,
                                    P::kLHand,
                                    P::kLFoot,
                                    P::kRThigh,
                                    P::kRUpperArm,
                                    P::kRShin,
                                    P::kRForearm,
                                    P::kRHand,
                                    P::kRFoot};
  return kOrder;
}

void JointLimitResiduals(const BodyPose& pose, double* residual) {
  for (Part part : LimitResidualParts())
    residual = PartLimitResiduals(part, pose.rotation[Index(part)], residual);
}

void PlausibilityResiduals(const BodyPose& pose, double* residual) {
  // Ankle to toe in the foot's frame, at ForHeight's proportions.
  static const Eigen::Vector3d kFootDirection = [] {
    const BodyDimensions d = BodyDimensions::ForHeight(1.0);
    return Eigen::Vector3d(0, d.foot_drop, -d.foot_length).normalized();
  }();
  for (Part thigh : {Part::kLThigh, Part::kRThigh}) {
    const Eigen::Vector3d d = pose.rotation[Index(thigh)] * Eigen::Vector3d::UnitY();
    *residual++ = Beyond(std::atan2(-d.z(), d.y()), {-0.35, 2.4});  // hardly behind the body
  }
  for (Part upper_arm : {Part::kLUpperArm, Part::kRUpperArm}) {
    const Eigen::Vector3d d = pose.rotation[Index(upper_arm)] * Eigen::Vector3d::UnitY();
    *residual++ = Beyond(std::asin(std::clamp(d.z(), -1.0, 1.0)), {-2.0, 0.7});  // elbow behind
  }
  // The toes point forward of the pelvis (its -z), not behind it.
  for (Part thigh : {Part::kLThigh, Part::kRThigh}) {
    const Eigen::Quaterniond waist_from_foot = pose.rotation[Index(thigh)] *
                                               pose.rotation[Index(thigh) + 1] *
                                               pose.rotation[Index(thigh) + 2];
    const Eigen::Vector3d d = waist_from_foot * kFootDirection;
    *residual++ = Beyond(std::asin(std::clamp(-d.z(), -1.0, 1.0)), {-0.2, 2.0});
  }
}

double* PartNaturalnessResiduals(Part part, const Eigen::Quaterniond& q, double* residual) {
  auto vector = [&](Eigen::Vector3d centre, Eigen::Vector3d spread) {
    const Eigen::Vector3d w = RotationVector(q);
    for (int c = 0; c < 3; ++c) *residual++ = (w[c] - centre[c]) / spread[c];
    return residual;
  };
  auto hinge = [&](double back_sign, Eigen::Vector3d centre, Eigen::Vector3d spread) {
    const Swing s = SwingTwist(q);
    const Eigen::Vector3d angles(std::atan2(back_sign * s.direction.z(), s.direction.y()),
                                 std::asin(std::clamp(s.direction.x(), -1.0, 1.0)),
                                 s.twist);
    for (int c = 0; c < 3; ++c) *residual++ = (angles[c] - centre[c]) / spread[c];
    return residual;
  };
  const double outward = Outward(part);
  switch (part) {
    case Part::kChest:
      return vector({0.1, 0, 0}, {0.3, 0.3, 0.2});
    case Part::kNeck:
    case Part::kHead:
      return vector({0, 0, 0}, {0.4, 0.4, 0.3});
    case Part::kLThigh:
    case Part::kRThigh: {
      // The hip: forward flexion, abduction (outward), twist.
      const Swing hip = SwingTwist(q);
      *residual++ = (std::atan2(-hip.direction.z(), hip.direction.y()) - 0.2) / 0.8;
      *residual++ = (std::asin(std::clamp(outward * hip.direction.x(), -1.0, 1.0)) - 0.05) / 0.25;
      *residual++ = hip.twist / 0.3;
      return residual;
    }
    case Part::kLShin:
    case Part::kRShin:
      return hinge(1.0, {0.4, 0, 0}, {1.0, 0.1, 0.15});
    case Part::kLFoot:
    case Part::kRFoot:
      return vector({0, 0, 0}, {0.3, 0.2, 0.2});
    case Part::kLUpperArm:
    case Part::kRUpperArm:
      *residual++ = Eigen::AngleAxisd(q).angle() / 1.5;
      *residual++ = UpperArmTwist(q, outward) / 0.8;
      return residual;
    case Part::kLForearm:
    case Part::kRForearm:
      return hinge(-1.0, {0.5, 0, 0}, {1.0, 0.15, 0.8});
    case Part::kLHand:
    case Part::kRHand:
      return vector({0, 0, 0}, {0.5, 0.3, 0.3});
    case Part::kWaist:
      return residual;
  }
  return residual;
}

std::span<const Part> NaturalnessResidualParts() {
  using P = Part;
  static constexpr Part kOrder[] = {P::kChest,
                                    P::kNeck,
                                    P::kHead,
                                    P::kLThigh,
                                    P::kLShin,
                                    P::kLFoot,
                                    P::kLUpperArm,
                                    P::kLForearm,
                                    P::kLHand,
                                    P::kRThigh,
                                    P::kRShin,
                                    P::kRFoot,
                                    P::kRUpperArm,
                                    P::kRForearm,
                                    P::kRHand};
  return kOrder;
}

void NaturalnessResiduals(const BodyPose& pose, double* residual) {
  for (Part part : NaturalnessResidualParts())
    residual = PartNaturalnessResiduals(part, pose.rotation[Index(part)], residual);
}

void PenetrationResiduals(const BodyModel& model, const BodyKinematics& k, double* residual) {
  const BodyDimensions& d = model.dimensions();
  // Depth of camera-frame point `p` inside `part`'s solid: an elliptic cylinder along its segment
  // (its radii from the joint to the end), as a fraction of the radius; 0 outside.
  auto inside = [&](Part part, const Eigen::Vector3d& p) {
    const Eigen::Vector3d local =
        k.camera_from_part[Index(part)].transpose() * (p - k.joint_position[Index(part)]);
    const Eigen::Vector3d end = model.end_in_part(part);
    const double t = local.dot(end) / end.squaredNorm();
    if (t < 0 || t > 1) return 0.0;
    const Eigen::Vector2d r = (1 - t) * d.radius_start[Index(part)] + t * d.radius_end[Index(part)];
    return std::max(0.0, 1 - std::hypot(local.x() / r.x(), local.z() / r.y()));
  };
  for (Part forearm : {Part::kLForearm, Part::kRForearm}) {
    for (const Eigen::Vector3d& p :
         {k.joint_position[Index(forearm)], k.joint_position[Index(forearm) + 1]}) {
      *residual++ = inside(Part::kWaist, p);
      *residual++ = inside(Part::kChest, p);
    }
  }
  // The left knee and ankle stay left of the right ones, in the waist's frame.
  const Eigen::Matrix3d& waist = k.camera_from_part[Index(Part::kWaist)];
  for (int j = 1; j <= 2; ++j) {
    const double left = waist.col(0).dot(k.joint_position[Index(Part::kLThigh) + j]);
    const double right = waist.col(0).dot(k.joint_position[Index(Part::kRThigh) + j]);
    *residual++ = std::max(0.0, right - left) / (2 * d.hip_half_width);
  }
}

}  // namespace vmocap::keyframe_internal

namespace vmocap {

PoseResiduals JointLimitResidualsPx(double px_per_rad) {
  using keyframe_internal::kNumLimitResiduals;
  using keyframe_internal::PartLimitResiduals;
  VMOCAP_CHECK(px_per_rad > 0) << "px_per_rad " << px_per_rad;
  PoseResiduals limits;
  limits.count = kNumLimitResiduals;
  limits.evaluate = [px_per_rad](const BodyPose& pose, double* r) {
    keyframe_internal::JointLimitResiduals(pose, r);
    for (int i = 0; i < kNumLimitResiduals; ++i) r[i] *= px_per_rad;
  };
  // Each part's block, in JointLimitResiduals' order.
  std::array<double, kNumLimitResiduals> scratch{};
  int at = 0;
  for (Part part : keyframe_internal::LimitResidualParts()) {
    const int end = static_cast<int>(
        PartLimitResiduals(part, Eigen::Quaterniond::Identity(), scratch.data() + at) -
        scratch.data());
    limits.blocks[Index(part)] = {at, end - at};
    at = end;
  }
  VMOCAP_CHECK(at == kNumLimitResiduals) << at;
  limits.evaluate_part = [px_per_rad](Part part, const Eigen::Quaterniond& q, double* block) {
    const double* end = PartLimitResiduals(part, q, block);
    for (double* r = block; r != end; ++r) *r *= px_per_rad;
  };
  return limits;
}

}  // namespace vmocap
