// The analytic two-link IK (METHOD.md eqs. 5-9) and its use on a body limb in the image plane.
#include "vmocap/ik/two_link_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vmocap/core/angles.h"
#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// The limb's vectors in the camera frame: shoulder->elbow (u), elbow->point (v), elbow->wrist (w).
struct LimbVectors {
  Eigen::Vector3d shoulder, u, v, w;
};

LimbVectors LimbVectorsIn(const BodyKinematics& k, const LimbChain& limb) {
  const Eigen::Vector3d shoulder = k.joint_position[Index(limb.upper)];
  const Eigen::Vector3d elbow = k.joint_position[Index(limb.middle)];
  const Eigen::Vector3d point = k.ToCamera(limb.distal, limb.point_in_distal);
  const Eigen::Vector3d wrist = k.joint_position[Index(limb.distal)];
  return {shoulder, elbow - shoulder, point - elbow, wrist - elbow};
}

}  // namespace

TwoLinkSolution SolveTwoLink(double l1_m,
                             double l2_m,
                             const Eigen::Vector2d& target,
                             double bend_sign) {
  VMOCAP_CHECK(l1_m > 0 && l2_m > 0) << "link lengths " << l1_m << ", " << l2_m;
  const double px = target.x(), py = target.y();
  // Equation 5; outside [-1, 1] the target is out of reach and clamping stretches (cos = 1) or
  // folds (cos = -1) the chain, after which equation 9 points it at the target.
  const double cos_t2 = (px * px + py * py - l1_m * l1_m - l2_m * l2_m) / (2 * l1_m * l2_m);
  TwoLinkSolution solution;
  solution.reachable = cos_t2 >= -1 && cos_t2 <= 1;
  const double c2 = std::clamp(cos_t2, -1.0, 1.0);
  const double s2 = (bend_sign < 0 ? -1.0 : 1.0) * std::sqrt(std::max(0.0, 1 - c2 * c2));  // eq. 6
  solution.theta2 = std::atan2(s2, c2);
  const double kc = l1_m + l2_m * c2;  // eq. 7
  const double ks = l2_m * s2;         // eq. 8
  // Equation 9 without the common positive factor 1 / (kc^2 + ks^2), which atan2 does not need (and
  // which is 0/0 for a folded chain of equal links).
  solution.theta1 = std::atan2(-ks * px + kc * py, kc * px + ks * py);
  return solution;
}

Eigen::Vector2d TwoLinkEnd(double l1_m, double l2_m, const TwoLinkSolution& s) {
  return l1_m * Eigen::Vector2d(std::cos(s.theta1), std::sin(s.theta1)) +
         l2_m * Eigen::Vector2d(std::cos(s.theta1 + s.theta2), std::sin(s.theta1 + s.theta2));
}

LimbChain LimbEndingIn(Part distal, const Eigen::Vector3d& point_in_distal) {
  VMOCAP_CHECK(distal == Part::kLHand || distal == Part::kRHand || distal == Part::kLFoot ||
               distal == Part::kRFoot)
      << "not a hand or foot: " << PartName(distal);
  return {PartAt(Index(distal) - 2), PartAt(Index(distal) - 1), distal, point_in_distal};
}

double LimbBend(const BodyModel& model, const BodyPose& pose, const LimbChain& limb) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const LimbVectors lv = LimbVectorsIn(k, limb);
  return WrapAngle(std::atan2(lv.w.y(), lv.w.x()) - std::atan2(lv.u.y(), lv.u.x()));
}

LimbIkResult SolveLimbInImagePlane(const BodyModel& model,
                                   const PinholeCamera& camera,
                                   const BodyPose& pose,
                                   const LimbChain& limb,
                                   const Eigen::Vector2d& target_pixel,
                                   double bend_sign) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const LimbVectors lv = LimbVectorsIn(k, limb);
  const double l1 = lv.u.head<2>().norm(), l2 = lv.v.head<2>().norm();
  // A link seen end-on (pointing along the optical axis) cannot be turned in the image plane.
  constexpr double kMinLinkM = 1e-6;
  if (l1 < kMinLinkM || l2 < kMinLinkM) return {pose, false};
  // Rotations about z keep the point's depth, so the target is where the pixel's ray meets that
  // depth.
  const double point_depth = lv.shoulder.z() + lv.u.z() + lv.v.z();
  const Eigen::Vector2d target =
      (camera.Unproject(target_pixel, point_depth) - lv.shoulder).head<2>();
  const double theta1_now = std::atan2(lv.u.y(), lv.u.x());
  const double theta2_now = std::atan2(lv.v.y(), lv.v.x()) - theta1_now;
  // The tracked point is off the middle segment's line by `offset` (e.g. the toe side of the
  // ankle), so the branch is chosen on the segment's own bend: the solution bending as `bend_sign`
  // says, and of two such (or none), the one nearer the current bend.
  const double offset = lv.w.head<2>().norm() < kMinLinkM
                            ? 0.0
                            : std::atan2(lv.v.y(), lv.v.x()) - std::atan2(lv.w.y(), lv.w.x());
  const double bend_now = WrapAngle(theta2_now - offset);
  TwoLinkSolution solution;
  double best_score = std::numeric_limits<double>::infinity();
  for (double branch : {1.0, -1.0}) {
    const TwoLinkSolution s = SolveTwoLink(l1, l2, target, branch);
    const double bend = WrapAngle(s.theta2 - offset);
    const double score =
        ((bend >= 0) == (bend_sign >= 0) ? 0.0 : 10.0) + std::abs(WrapAngle(bend - bend_now));
    if (score < best_score) {
      best_score = score;
      solution = s;
    }
  }

  DofMask mask;
  mask.root_translation = {false, false, false};
  for (auto& r : mask.rotation) r = {false, false, false};
  mask.rotation[Index(limb.upper)][2] = true;
  mask.rotation[Index(limb.middle)][2] = true;
  const PoseParameterization parameterization(mask);
  Eigen::VectorXd x(2);
  x[0] = WrapAngle(solution.theta1 - theta1_now);  // columns follow Part order: upper before middle
  x[1] = WrapAngle(solution.theta2 - theta2_now);
  return {parameterization.Apply(pose, x), solution.reachable};
}

}  // namespace vmocap
