// TemplateIkTrajectory in named steps: interpolate, follow the head, solve each tracked limb.
#include "vmocap/trajectory/template_ik.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "vmocap/core/error.h"
#include "vmocap/core/gaps.h"
#include "vmocap/ik/dls_ik.h"
#include "vmocap/ik/two_link_ik.h"
#include "vmocap/trajectory/interpolation.h"
#include "vmocap/trajectory/limb_symmetry.h"
#include "vmocap/trajectory/template_ik_internal.h"

namespace vmocap {
namespace {

using template_ik_internal::AngleAt;
using template_ik_internal::FollowTwinLimb;
using template_ik_internal::PixelAt;

// The camera-frame position of a tracked target's model point.
Eigen::Vector3d TargetPoint(const Landmarks3d& landmarks, const TrackedTarget& t) {
  return (1 - t.fraction) * landmarks[Index(t.from)] + t.fraction * landmarks[Index(t.to)];
}

// A mask with only the listed (part, camera axis) rotations active.
DofMask OnlyRotations(std::initializer_list<std::pair<Part, int>> active) {
  DofMask mask;
  mask.root_translation = {false, false, false};
  for (auto& r : mask.rotation) r = {false, false, false};
  for (const auto& [part, axis] : active) mask.rotation[Index(part)][axis] = true;
  return mask;
}

// The tracked target's segment (from -> to) in the image for kinematics `k`, pixels.
Eigen::Vector2d ProjectedSegment(const BodyModel& model,
                                 const PinholeCamera& camera,
                                 const BodyKinematics& k,
                                 const TrackedTarget& target) {
  const Landmarks3d landmarks = LandmarkPositions(model, k);
  return camera.Project(landmarks[Index(target.to)]) -
         camera.Project(landmarks[Index(target.from)]);
}

// Image angle (radians) of the tracked target's segment (from -> to) in `pose`; relative to the
// limb's middle part (its joint towards the distal joint) when `relative`.
double DistalImageAngle(const BodyModel& model,
                        const PinholeCamera& camera,
                        const BodyPose& pose,
                        const LimbChain& limb,
                        const TrackedTarget& target,
                        bool relative) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const auto angle = [](const Eigen::Vector2d& d) { return std::atan2(d.y(), d.x()); };
  const double distal = angle(ProjectedSegment(model, camera, k, target));
  if (!relative) return distal;
  const Eigen::Vector2d middle = camera.Project(k.joint_position[Index(limb.distal)]) -
                                 camera.Project(k.joint_position[Index(limb.middle)]);
  return std::remainder(distal - angle(middle), 2 * std::numbers::pi);
}

// Turns the limb's distal part about the optical axis through its joint until DistalImageAngle is
// `angle_rad`. Perspective makes a turn change the image angle by slightly less or more than
// itself; two corrections bring it within 1e-6 rad.
void TurnDistalTo(const BodyModel& model,
                  const PinholeCamera& camera,
                  const LimbChain& limb,
                  const TrackedTarget& target,
                  double angle_rad,
                  bool relative,
                  BodyPose* pose) {
  const PoseParameterization turn_distal(OnlyRotations({{limb.distal, 2}}));
  for (int iteration = 0; iteration < 3; ++iteration) {
    const double error =
        std::remainder(angle_rad - DistalImageAngle(model, camera, *pose, limb, target, relative),
                       2 * std::numbers::pi);
    if (std::abs(error) < 1e-9) break;
    Eigen::VectorXd x(1);
    x << error;
    *pose = turn_distal.Apply(*pose, x);
  }
}

// Solves a limb in the image plane for a tracked point whose part's image angle was measured too:
// the distal joint's landmark (wrist, ankle: `target.from`) goes where the angle and the point put
// it, then the distal part turns about the optical axis through its joint to that angle (keeping
// the interpolated angle instead misplaces that joint: docs/experiments/initial-trajectory.md#I1).
BodyPose SolveLimbInImagePlaneWithAngle(const BodyModel& model,
                                        const PinholeCamera& camera,
                                        const BodyPose& pose,
                                        const LimbChain& limb,
                                        const TrackedTarget& target,
                                        const Eigen::Vector2d& pixel,
                                        double angle_rad,
                                        double bend_sign) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const double length_px = ProjectedSegment(model, camera, k, target).norm();
  const Eigen::Vector2d direction(std::cos(angle_rad), std::sin(angle_rad));
  const Eigen::Vector2d joint_pixel = pixel - target.fraction * length_px * direction;
  LimbChain to_joint = limb;
  to_joint.point_in_distal = model.anchor(target.from).point_in_part;
  BodyPose out = SolveLimbInImagePlane(model, camera, pose, to_joint, joint_pixel, bend_sign).pose;
  TurnDistalTo(model, camera, limb, target, angle_rad, /*relative=*/false, &out);
  return out;
}

// Share of the head's deviation taken up by translating the root in keyframe interval a -> b: the
// root's travel against the head's travel relative to the pelvis (leaning) between the two
// keyframes.
double TranslationShare(const BodyModel& model,
                        const FittedKeyframe& a,
                        const FittedKeyframe& b,
                        const TrackedTarget& head) {
  BodyKinematics ka, kb;
  ForwardKinematics(model, a.pose, &ka);
  ForwardKinematics(model, b.pose, &kb);
  const Eigen::Vector3d head_a = TargetPoint(LandmarkPositions(model, ka), head);
  const Eigen::Vector3d head_b = TargetPoint(LandmarkPositions(model, kb), head);
  const Eigen::Vector3d root_travel = kb.joint_position[0] - ka.joint_position[0];
  const Eigen::Vector3d lean_travel =
      (head_b - kb.joint_position[0]) - (head_a - ka.joint_position[0]);
  const double root = root_travel.head<2>().norm(), lean = lean_travel.head<2>().norm();
  return root + lean < 1e-6 ? 1.0 : root / (root + lean);
}

// Moves `pose` so that the head target's model point projects onto `pixel`: the root translates by
// `translation_share` of the deviation; the waist turns about the pelvis to take up the rest (its
// component across the pelvis-head line), the thighs turning back so the legs keep their direction.
BodyPose FollowHead(const BodyModel& model,
                    const PinholeCamera& camera,
                    const BodyPose& pose,
                    const TrackedTarget& head,
                    const Eigen::Vector2d& pixel,
                    double translation_share) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Eigen::Vector3d p = TargetPoint(LandmarkPositions(model, k), head);
  const Eigen::Vector3d deviation = camera.Unproject(pixel, p.z()) - p;
  BodyPose out = pose;
  out.root_position.head<2>() += translation_share * deviation.head<2>();
  if (translation_share >= 1) return out;
  const Eigen::Vector2d from_pelvis =
      (p - k.joint_position[0]).head<2>() + translation_share * deviation.head<2>();
  const Eigen::Vector2d to = from_pelvis + (1 - translation_share) * deviation.head<2>();
  if (from_pelvis.norm() < 1e-6 || to.norm() < 1e-6) return out;
  const double lean =
      std::atan2(from_pelvis.x() * to.y() - from_pelvis.y() * to.x(), from_pelvis.dot(to));
  const PoseParameterization lean_waist(
      OnlyRotations({{Part::kWaist, 2}, {Part::kLThigh, 2}, {Part::kRThigh, 2}}));
  Eigen::VectorXd x(3);
  x << lean, -lean, -lean;  // columns in Part order
  return lean_waist.Apply(out, x);
}

// Solves one limb for a tracked pixel, in the image plane or by 3D damped least squares.
BodyPose SolveLimb(const BodyModel& model,
                   const PinholeCamera& camera,
                   const BodyPose& pose,
                   const LimbChain& limb,
                   const Eigen::Vector2d& pixel,
                   double bend_sign,
                   MotionMode mode) {
  if (mode == MotionMode::kPlanar)
    return SolveLimbInImagePlane(model, camera, pose, limb, pixel, bend_sign).pose;
  const DofMask mask = OnlyRotations({{limb.upper, 0},
                                      {limb.upper, 1},
                                      {limb.upper, 2},
                                      {limb.middle, 0},
                                      {limb.middle, 1},
                                      {limb.middle, 2}});
  return SolveDampedLeastSquaresIk(
      model, camera, pose, mask, {{limb.distal, limb.point_in_distal, pixel}});
}

// Whether `frame` is one of `keyframes`' frames.
bool IsKeyframe(const std::vector<FittedKeyframe>& keyframes, int frame) {
  return std::any_of(keyframes.begin(), keyframes.end(), [&](const FittedKeyframe& kf) {
    return kf.frame == frame;
  });
}

// A run of frames without a track sample, between the frames `before` and `after` that have one (or
// are keyframes).
struct TrackGap {
  int before = 0, after = 0;
  bool Contains(int frame) const { return frame > before && frame < after; }
};

// Returns the gaps of at least `min_frames` frames (none when min_frames <= 0) in `pixel`
// (indexed from `first_frame`) over frames first..last; keyframes count as samples.
std::vector<TrackGap> LongTrackGaps(const std::vector<std::optional<Eigen::Vector2d>>& pixel,
                                    int first_frame,
                                    int first,
                                    int last,
                                    const std::vector<FittedKeyframe>& keyframes,
                                    int min_frames) {
  std::vector<TrackGap> gaps;
  if (min_frames <= 0) return gaps;
  const auto sampled = [&](int frame) {
    const int i = frame - first_frame;
    return IsKeyframe(keyframes, frame) ||
           (i >= 0 && i < static_cast<int>(pixel.size()) && pixel[i].has_value());
  };
  int before = first;
  while (before <= last && !sampled(before)) ++before;
  for (int after = before + 1; after <= last; ++after) {
    if (!sampled(after)) continue;
    if (after - before - 1 >= min_frames) gaps.push_back({before, after});
    before = after;
  }
  return gaps;
}

// Slerps the local rotations of `chain`'s three parts across `gap` between the poses at its ends.
void InterpolateLimbAcross(const LimbChain& chain, const TrackGap& gap, Trajectory* trajectory) {
  const BodyPose& from = trajectory->at(gap.before);
  const BodyPose& to = trajectory->at(gap.after);
  for (int f = gap.before + 1; f < gap.after; ++f) {
    const double w = double(f - gap.before) / (gap.after - gap.before);
    for (Part part : {chain.upper, chain.middle, chain.distal}) {
      trajectory->at(f).rotation[Index(part)] =
          from.rotation[Index(part)].slerp(w, to.rotation[Index(part)]);
    }
  }
}

// The head's track with its lost samples filled, and per keyframe interval the share of its
// deviation the root's translation takes up (TranslationShare; 1 without a head track).
struct HeadTrack {
  std::optional<TrackedTarget> target;
  std::vector<double> translation_share;
};

HeadTrack FilledHeadTrack(const BodyModel& model,
                          const std::vector<FittedKeyframe>& keyframes,
                          const std::optional<TrackedTarget>& head) {
  HeadTrack out{head, std::vector<double>(keyframes.size(), 1.0)};
  if (out.target) out.target->pixel = FillTrackGaps(head->pixel);
  if (out.target) {
    for (size_t i = 0; i + 1 < keyframes.size(); ++i) {
      out.translation_share[i] =
          TranslationShare(model, keyframes[i], keyframes[i + 1], *out.target);
    }
  }
  return out;
}

// A tracked limb to solve.
struct Limb {
  LimbChain chain;
  TrackedTarget target;  // lost samples filled
  double bend_sign;
  // Gaps of at least TemplateIkOptions::joint_interpolation_min_gap_frames: the joint angles are
  // interpolated across them instead of solving for the filled target.
  std::vector<TrackGap> long_gaps;
};

// Returns the limbs of `limb_ends` without a part in `exclude`, for frames first_frame..last_frame.
std::vector<Limb> LimbsToSolve(const BodyModel& model,
                               const std::vector<FittedKeyframe>& keyframes,
                               const std::vector<TrackedTarget>& limb_ends,
                               const std::vector<Part>& exclude,
                               int first_frame,
                               int last_frame,
                               int min_gap_frames) {
  std::vector<Limb> limbs;
  for (const TrackedTarget& t : limb_ends) {
    const LandmarkAnchor &from = model.anchor(t.from), &to = model.anchor(t.to);
    VMOCAP_CHECK(from.part == to.part)
        << LandmarkName(t.from) << " and " << LandmarkName(t.to) << " are not on one part";
    const LimbChain chain = LimbEndingIn(
        to.part, (1 - t.fraction) * from.point_in_part + t.fraction * to.point_in_part);
    if (LimbExcluded(chain.upper, exclude)) {
      continue;
    }
    TrackedTarget filled = t;
    filled.pixel = FillTrackGaps(t.pixel);
    limbs.push_back(
        {chain,
         std::move(filled),
         LimbBendSign(model, keyframes, chain.distal),
         LongTrackGaps(
             t.pixel, t.first_frame, first_frame, last_frame, keyframes, min_gap_frames)});
  }
  return limbs;
}

// Returns the limbs whose twin copies their solved pose: neither a keyframe measures a landmark of
// the twin nor a track follows it (LimbsWithUnseenTwins), as the keyframe fit does.
std::vector<Part> LimbsCopiedToTwins(const std::vector<FittedKeyframe>& keyframes,
                                     const std::vector<Limb>& limbs,
                                     const std::vector<Part>& exclude) {
  std::array<bool, kNumLandmarks> seen{};
  for (const FittedKeyframe& kf : keyframes) {
    for (int l = 0; l < kNumLandmarks; ++l) seen[l] = seen[l] || kf.measured[l];
  }
  for (const Limb& limb : limbs) {
    seen[Index(limb.target.from)] = true;
    seen[Index(limb.target.to)] = true;
  }
  return LimbsWithUnseenTwins(seen, exclude);
}

// Moves each frame of `trajectory` between the keyframes by the head's track (FollowHead) and
// returns those poses by frame (default poses at the keyframes): what followers deviate from
// (FollowTwinLimb).
std::vector<BodyPose> FollowHeadInEveryFrame(const BodyModel& model,
                                             const PinholeCamera& camera,
                                             const std::vector<FittedKeyframe>& keyframes,
                                             const HeadTrack& head,
                                             Trajectory* trajectory) {
  std::vector<BodyPose> before_limbs(trajectory->poses.size());
  for (int frame = trajectory->first_frame; frame <= trajectory->last_frame(); ++frame) {
    if (IsKeyframe(keyframes, frame)) continue;  // fitted
    BodyPose& pose = trajectory->at(frame);
    if (head.target) {
      if (const auto pixel = PixelAt(*head.target, frame)) {
        pose = FollowHead(model,
                          camera,
                          pose,
                          *head.target,
                          *pixel,
                          head.translation_share[KeyframeIntervalOf(keyframes, frame)]);
      }
    }
    before_limbs[frame - trajectory->first_frame] = pose;
  }
  return before_limbs;
}

// Planar mode: where a hand's or foot's image angle was measured, solves the limb in `trajectory`
// for it (limb by limb: the limbs are independent chains) and returns, per limb and sample, the
// part's angle relative to the forearm/shin, gaps filled between the nearest frames that measured
// it (the keyframes count); empty for a limb without a measured angle. The foot's absolute angle
// swings through 40 degrees in a walk's 15-frame gap, its angle to the shin much less.
std::vector<std::vector<std::optional<double>>> SolveMeasuredAngles(
    const BodyModel& model,
    const PinholeCamera& camera,
    const std::vector<FittedKeyframe>& keyframes,
    const std::vector<Limb>& limbs,
    Trajectory* trajectory) {
  std::vector<std::vector<std::optional<double>>> relative_angle(limbs.size());
  for (size_t li = 0; li < limbs.size(); ++li) {
    const Limb& limb = limbs[li];
    if (std::none_of(limb.target.angle_rad.begin(),
                     limb.target.angle_rad.end(),
                     [](const std::optional<double>& a) { return a.has_value(); }))
      continue;  // no angle measured: the interpolated poses' own angles stand
    std::vector<std::optional<double>>& relative = relative_angle[li];
    relative.resize(limb.target.pixel.size());
    for (size_t i = 0; i < relative.size(); ++i) {
      const int frame = limb.target.first_frame + static_cast<int>(i);
      if (frame < trajectory->first_frame || frame > trajectory->last_frame()) continue;
      BodyPose& pose = trajectory->at(frame);
      if (!IsKeyframe(keyframes, frame)) {
        const std::optional<double> angle = AngleAt(limb.target, frame);
        if (!angle) continue;
        pose = SolveLimbInImagePlaneWithAngle(model,
                                              camera,
                                              pose,
                                              limb.chain,
                                              limb.target,
                                              *limb.target.pixel[i],
                                              *angle,
                                              limb.bend_sign);
      }
      relative[i] =
          DistalImageAngle(model, camera, pose, limb.chain, limb.target, /*relative=*/true);
    }
    relative = FillAngleGaps(relative);
  }
  return relative_angle;
}

// Solves every limb in every frame between the keyframes for its tracked point, except where its
// angle was solved already (`relative_angle`, SolveMeasuredAngles), across its long gaps and where
// it follows its twin (`followers`, per keyframe interval): a follower's track is lost in the whole
// interval, its filled samples only a guess. Between angle measurements the part first turns to
// its interpolated relative angle. 3D mode starts each limb from the frame's interpolated pose
// (docs/experiments/initial-trajectory.md#I5).
void SolveLimbsInEveryFrame(const BodyModel& model,
                            const PinholeCamera& camera,
                            const std::vector<FittedKeyframe>& keyframes,
                            const std::vector<Limb>& limbs,
                            const std::vector<std::vector<std::optional<double>>>& relative_angle,
                            const std::vector<std::vector<Part>>& followers,
                            MotionMode mode,
                            Trajectory* trajectory) {
  for (int frame = trajectory->first_frame; frame <= trajectory->last_frame(); ++frame) {
    if (IsKeyframe(keyframes, frame)) continue;  // fitted
    BodyPose& pose = trajectory->at(frame);
    const std::vector<Part>& following = followers[KeyframeIntervalOf(keyframes, frame)];
    for (size_t li = 0; li < limbs.size(); ++li) {
      const Limb& limb = limbs[li];
      if (std::find(following.begin(), following.end(), limb.chain.upper) != following.end())
        continue;
      if (std::any_of(limb.long_gaps.begin(), limb.long_gaps.end(), [&](const TrackGap& gap) {
            return gap.Contains(frame);
          }))
        continue;  // interpolated afterwards
      const auto pixel = PixelAt(limb.target, frame);
      if (!pixel) continue;
      const std::vector<std::optional<double>>& relative = relative_angle[li];
      const int i = frame - limb.target.first_frame;
      if (!relative.empty() && AngleAt(limb.target, frame)) continue;  // solved already
      if (!relative.empty() && relative[i]) {
        TurnDistalTo(
            model, camera, limb.chain, limb.target, *relative[i], /*relative=*/true, &pose);
      }
      pose = SolveLimb(model, camera, pose, limb.chain, *pixel, limb.bend_sign, mode);
    }
  }
}

// Last, as they take their twin's final pose: turns each follower (per keyframe interval) by its
// twin's deviation from `before_limbs`, then copies each limb of `copied_to_twins` to its twin.
void FollowAndCopyTwins(const std::vector<FittedKeyframe>& keyframes,
                        const std::vector<std::vector<Part>>& followers,
                        const std::vector<Part>& copied_to_twins,
                        const std::vector<BodyPose>& before_limbs,
                        Trajectory* trajectory) {
  for (int frame = trajectory->first_frame; frame <= trajectory->last_frame(); ++frame) {
    if (IsKeyframe(keyframes, frame)) continue;
    BodyPose& pose = trajectory->at(frame);
    const std::vector<Part>& following = followers[KeyframeIntervalOf(keyframes, frame)];
    for (Part upper : following)
      FollowTwinLimb(upper, before_limbs[frame - trajectory->first_frame], &pose);
    for (Part upper : copied_to_twins) CopyToTwinLimb(upper, &pose);
  }
}

}  // namespace

void TemplateIkOptions::Check() const {
  VMOCAP_CHECK(mode == MotionMode::kPlanar || mode == MotionMode::k3d)
      << "TemplateIkOptions::mode = " << static_cast<int>(mode);
  VMOCAP_CHECK(twin_follow_max_miss_m >= 0)
      << "TemplateIkOptions::twin_follow_max_miss_m = " << twin_follow_max_miss_m;
  VMOCAP_CHECK(joint_interpolation_min_gap_frames >= 0)
      << "TemplateIkOptions::joint_interpolation_min_gap_frames = "
      << joint_interpolation_min_gap_frames;
}

std::vector<std::optional<Eigen::Vector2d>> FillTrackGaps(
    const std::vector<std::optional<Eigen::Vector2d>>& pixel) {
  return FillGaps(pixel, [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double t) {
    return Eigen::Vector2d((1 - t) * a + t * b);
  });
}

std::vector<std::optional<double>> FillAngleGaps(const std::vector<std::optional<double>>& angle) {
  return FillGaps(angle, [](double a, double b, double t) {
    return a + t * std::remainder(b - a, 2 * std::numbers::pi);
  });
}

double LimbBendSign(const BodyModel& model,
                    const std::vector<FittedKeyframe>& keyframes,
                    Part distal) {
  const LimbChain limb = LimbEndingIn(distal, Eigen::Vector3d::Zero());
  // Flexion: the shin turns about the body's +x (the foot goes back), the forearm about -x (the
  // hand comes forward). Its effect on the image-plane bend says which branch is anatomical in this
  // view.
  const bool leg = distal == Part::kLFoot || distal == Part::kRFoot;
  const Eigen::Quaterniond flex(Eigen::AngleAxisd(leg ? 0.2 : -0.2, Eigen::Vector3d::UnitX()));
  double flexion_effect = 0, largest_bend = 0;
  for (const FittedKeyframe& kf : keyframes) {
    const double bend = LimbBend(model, kf.pose, limb);
    BodyPose flexed = kf.pose;
    flexed.rotation[Index(limb.middle)] = flexed.rotation[Index(limb.middle)] * flex;
    flexion_effect += std::remainder(LimbBend(model, flexed, limb) - bend, 2 * std::numbers::pi);
    if (std::abs(bend) > std::abs(largest_bend)) largest_bend = bend;
  }
  constexpr double kClearRad = 0.05;
  if (std::abs(flexion_effect) > kClearRad * keyframes.size()) return flexion_effect > 0 ? 1 : -1;
  if (std::abs(largest_bend) > kClearRad) return largest_bend > 0 ? 1 : -1;
  return 1;  // the paper's default, theta2 > 0
}

Trajectory TemplateIkTrajectory(const BodyModel& model,
                                const PinholeCamera& camera,
                                const std::vector<FittedKeyframe>& keyframes,
                                int last_frame,
                                const std::optional<TrackedTarget>& head,
                                const std::vector<TrackedTarget>& limb_ends,
                                const std::vector<Part>& exclude,
                                const TemplateIkOptions& options,
                                std::vector<std::vector<Part>>* followers_out) {
  options.Check();
  Trajectory trajectory = InterpolateKeyframes(keyframes, last_frame);
  const HeadTrack head_track = FilledHeadTrack(model, keyframes, head);
  const std::vector<Limb> limbs = LimbsToSolve(model,
                                               keyframes,
                                               limb_ends,
                                               exclude,
                                               trajectory.first_frame,
                                               last_frame,
                                               options.joint_interpolation_min_gap_frames);
  const std::vector<Part> copied_to_twins = LimbsCopiedToTwins(keyframes, limbs, exclude);
  const std::vector<std::vector<Part>> followers =
      TwinFollowers(model, camera, keyframes, last_frame, limb_ends, exclude, options);
  if (followers_out) *followers_out = followers;

  const std::vector<BodyPose> before_limbs =
      FollowHeadInEveryFrame(model, camera, keyframes, head_track, &trajectory);
  std::vector<std::vector<std::optional<double>>> relative_angle(limbs.size());
  if (options.mode == MotionMode::kPlanar)
    relative_angle = SolveMeasuredAngles(model, camera, keyframes, limbs, &trajectory);
  SolveLimbsInEveryFrame(
      model, camera, keyframes, limbs, relative_angle, followers, options.mode, &trajectory);
  for (const Limb& limb : limbs) {
    for (const TrackGap& gap : limb.long_gaps) InterpolateLimbAcross(limb.chain, gap, &trajectory);
  }
  FollowAndCopyTwins(keyframes, followers, copied_to_twins, before_limbs, &trajectory);
  return trajectory;
}

}  // namespace vmocap
