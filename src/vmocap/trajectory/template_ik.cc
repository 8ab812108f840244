#include "vmocap/trajectory/template_ik.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "vmocap/core/error.h"
#include "vmocap/ik/dls_ik.h"
#include "vmocap/ik/two_link_ik.h"
#include "vmocap/trajectory/interpolation.h"

namespace vmocap {
namespace {

// The camera-frame position of a tracked target's model point.
Eigen::Vector3d TargetPoint(const Landmarks3d& landmarks, const TrackedTarget& t) {
  return (1 - t.fraction) * landmarks[Index(t.from)] + t.fraction * landmarks[Index(t.to)];
}

std::optional<Eigen::Vector2d> PixelAt(const TrackedTarget& t, int frame) {
  const int i = frame - t.first_frame;
  if (i < 0 || i >= static_cast<int>(t.pixel.size())) return std::nullopt;
  return t.pixel[i];
}

std::optional<double> AngleAt(const TrackedTarget& t, int frame) {
  const int i = frame - t.first_frame;
  if (i < 0 || i >= static_cast<int>(t.angle_rad.size())) return std::nullopt;
  return t.angle_rad[i];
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
// it, then the distal part turns about the optical axis through its joint to that angle. Keeping
// the interpolated hand/foot angle instead misplaces the ankle by the angle error times half the
// foot (walk, bench paper: the feet tracked to 0.5 px, the ankles 3.8 px off).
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

// The upper part of the limb a tracked hand or foot point is on (checked: both landmarks on one
// part).
Part UpperPartOf(const BodyModel& model, const TrackedTarget& t) {
  const Part from = model.anchor(t.from).part, to = model.anchor(t.to).part;
  VMOCAP_CHECK(from == to) << LandmarkName(t.from) << " and " << LandmarkName(t.to)
                           << " are not on one part";
  return LimbEndingIn(to, Eigen::Vector3d::Zero()).upper;
}

// The landmarks at the ends of the three parts of the limb whose upper part is `upper` (elbow,
// wrist, hand tip; knee, ankle, toe).
std::array<Landmark, 3> LimbEndLandmarks(Part upper) {
  std::array<Landmark, 3> ends;
  for (int k = 0; k < 3; ++k) ends[k] = *LandmarkAtPartEnd(PartAt(Index(upper) + k));
  return ends;
}

// How far the limb's landmarks measured in keyframe `kf` are from where its twin's pose, mirrored,
// would put them: the largest distance in the image, metres at the landmark's depth; nullopt when
// the keyframe measures none of them (no evidence either way). Compares what the user placed rather
// than joint angles: a far limb keyed by one landmark (a side view's far toe) has a well-fitted end
// but an arbitrary split of the angles between its parts.
std::optional<double> MirroredTwinMissM(const BodyModel& model,
                                        const PinholeCamera& camera,
                                        const FittedKeyframe& kf,
                                        Part upper) {
  BodyPose mirrored = kf.pose;
  CopyToTwinLimb(TwinLimb(upper), &mirrored);
  BodyKinematics k;
  ForwardKinematics(model, mirrored, &k);
  const Landmarks3d p = LandmarkPositions(model, k);
  std::optional<double> largest;
  for (Landmark l : LimbEndLandmarks(upper)) {
    if (!kf.measured[Index(l)]) continue;
    const double miss_px = (camera.Project(p[Index(l)]) - kf.pixel[Index(l)]).norm();
    largest = std::max(largest.value_or(0.0), miss_px * p[Index(l)].z() / camera.fx);
  }
  return largest;
}

// Turns the limb whose upper part is `upper` by its twin's deviation from `reference` (the pose
// before the limbs were solved), mirrored, each part in its own frame: a far leg follows the near
// leg's squat.
void FollowTwinLimb(Part upper, const BodyPose& reference, BodyPose* pose) {
  const Part twin = TwinLimb(upper);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Quaterniond twin_deviation =
        reference.rotation[Index(twin) + k].conjugate() * pose->rotation[Index(twin) + k];
    pose->rotation[Index(upper) + k] =
        (reference.rotation[Index(upper) + k] * MirrorRotation(twin_deviation)).normalized();
  }
}

}  // namespace

namespace {

// Fills the nullopt samples of `samples` between two present ones by `lerp(a, b, t)` and holds the
// first / last present sample before / after them.
template <typename T, typename Lerp>
std::vector<std::optional<T>> FillGaps(const std::vector<std::optional<T>>& samples, Lerp lerp) {
  std::vector<std::optional<T>> out = samples;
  const int n = static_cast<int>(samples.size());
  int previous = -1;
  for (int i = 0; i < n; ++i) {
    if (!samples[i]) continue;
    for (int j = previous + 1; j < i; ++j) {
      out[j] = previous < 0 ? *samples[i]
                            : lerp(*samples[previous],
                                   *samples[i],
                                   static_cast<double>(j - previous) / (i - previous));
    }
    previous = i;
  }
  if (previous >= 0) {
    for (int j = previous + 1; j < n; ++j) out[j] = samples[previous];
  }
  return out;
}

}  // namespace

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

std::vector<std::vector<Part>> TwinFollowers(const BodyModel& model,
                                             const PinholeCamera& camera,
                                             const std::vector<FittedKeyframe>& keyframes,
                                             int last_frame,
                                             const std::vector<TrackedTarget>& limb_ends,
                                             const std::vector<Part>& exclude,
                                             const TemplateIkOptions& options) {
  const int num_intervals = static_cast<int>(keyframes.size());
  // Whether the limb whose upper part is `upper` has a track sample inside interval i. The
  // keyframes' own frames do not count: a track's sample there is the keyframe's landmark.
  auto tracked_in = [&](Part upper, int i) {
    const int begin = keyframes[i].frame + 1;
    const int end = i + 1 < num_intervals ? keyframes[i + 1].frame - 1 : last_frame;
    for (const TrackedTarget& t : limb_ends) {
      if (UpperPartOf(model, t) != upper) continue;
      for (int f = begin; f <= end; ++f) {
        if (PixelAt(t, f)) return true;
      }
    }
    return false;
  };
  std::vector<std::vector<Part>> followers(num_intervals);
  // Planar mode only, by measurement (bench paper's shelf, template-ik + refine, --mode 3d): 5.29
  // px mean without following, 6.42 px with it (the near leg's 3D solve is poorer than the planar
  // one and the far leg took its errors up).
  if (options.mode != MotionMode::kPlanar) return followers;

  for (int i = 0; i < num_intervals; ++i) {
    for (Part upper : {Part::kLUpperArm, Part::kRUpperArm, Part::kLThigh, Part::kRThigh}) {
      const Part twin = TwinLimb(upper);
      if (LimbExcluded(upper, exclude) || LimbExcluded(twin, exclude) || tracked_in(upper, i) ||
          !tracked_in(twin, i))
        continue;
      bool plausible = true;
      for (int end = i; end <= std::min(i + 1, num_intervals - 1); ++end) {
        const std::optional<double> miss = MirroredTwinMissM(model, camera, keyframes[end], upper);
        plausible = plausible && miss && *miss <= options.twin_follow_max_miss_m;
      }
      if (plausible) followers[i].push_back(upper);
    }
  }
  return followers;
}

void FollowTwinsAfterRefinement(const std::vector<FittedKeyframe>& keyframes,
                                const std::vector<std::vector<Part>>& followers,
                                const Trajectory& initial,
                                Trajectory* refined) {
  if (followers.empty()) return;  // no template-ik trajectory, nothing follows
  VMOCAP_CHECK(followers.size() == keyframes.size())
      << followers.size() << " vs " << keyframes.size();
  VMOCAP_CHECK(initial.first_frame == refined->first_frame &&
               initial.poses.size() == refined->poses.size())
      << "the trajectories cover different frames";
  for (int frame = refined->first_frame; frame <= refined->last_frame(); ++frame) {
    for (Part upper : followers[KeyframeIntervalOf(keyframes, frame)])
      FollowTwinLimb(upper, initial.at(frame), &refined->at(frame));
  }
}

namespace {

// A run of frames without a track sample, between the frames `before` and `after` that have one (or
// are keyframes).
struct TrackGap {
  int before = 0, after = 0;
  bool Contains(int frame) const { return frame > before && frame < after; }
};

// Returns the gaps of at least `min_frames` frames (none when min_frames <= 0) in `pixel`
// (indexed from `first_frame`) over frames first..last.
std::vector<TrackGap> LongTrackGaps(const std::vector<std::optional<Eigen::Vector2d>>& pixel,
                                    int first_frame,
                                    int first,
                                    int last,
                                    const std::function<bool(int)>& is_keyframe,
                                    int min_frames) {
  std::vector<TrackGap> gaps;
  if (min_frames <= 0) return gaps;
  const auto sampled = [&](int frame) {
    const int i = frame - first_frame;
    return is_keyframe(frame) ||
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

}  // namespace

Trajectory TemplateIkTrajectory(const BodyModel& model,
                                const PinholeCamera& camera,
                                const std::vector<FittedKeyframe>& keyframes,
                                int last_frame,
                                const std::optional<TrackedTarget>& head,
                                const std::vector<TrackedTarget>& limb_ends,
                                const std::vector<Part>& exclude,
                                const TemplateIkOptions& options,
                                std::vector<std::vector<Part>>* followers_out) {
  Trajectory trajectory = InterpolateKeyframes(keyframes, last_frame);

  std::optional<TrackedTarget> head_filled = head;
  if (head_filled) head_filled->pixel = FillTrackGaps(head->pixel);
  std::vector<double> translation_share(keyframes.size(), 1.0);
  if (head_filled) {
    for (size_t i = 0; i + 1 < keyframes.size(); ++i) {
      translation_share[i] = TranslationShare(model, keyframes[i], keyframes[i + 1], *head_filled);
    }
  }
  const auto is_keyframe = [&](int frame) {
    return std::any_of(keyframes.begin(), keyframes.end(), [&](const FittedKeyframe& kf) {
      return kf.frame == frame;
    });
  };
  struct Limb {
    LimbChain chain;
    TrackedTarget target;  // lost samples filled
    double bend_sign;
    // Gaps of at least options.joint_interpolation_min_gap_frames: the joint angles are
    // interpolated across them instead of solving for the filled target.
    std::vector<TrackGap> long_gaps;
  };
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
    limbs.push_back({chain,
                     std::move(filled),
                     LimbBendSign(model, keyframes, chain.distal),
                     LongTrackGaps(t.pixel,
                                   t.first_frame,
                                   trajectory.first_frame,
                                   last_frame,
                                   is_keyframe,
                                   options.joint_interpolation_min_gap_frames)});
  }

  // Landmarks any keyframe measured, and the limbs a track follows: a limb with neither copies its
  // twin's solved pose, as the keyframe fit does.
  std::array<bool, kNumLandmarks> seen{};
  for (const FittedKeyframe& kf : keyframes) {
    for (int l = 0; l < kNumLandmarks; ++l) seen[l] = seen[l] || kf.measured[l];
  }
  for (const Limb& limb : limbs) {
    seen[Index(limb.target.from)] = true;
    seen[Index(limb.target.to)] = true;
  }
  const std::vector<Part> copied_to_twins = LimbsWithUnseenTwins(seen, exclude);
  const std::vector<std::vector<Part>> followers =
      TwinFollowers(model, camera, keyframes, last_frame, limb_ends, exclude, options);
  if (followers_out) *followers_out = followers;

  // Each frame between the keyframes starts from the interpolated pose moved by the head's track;
  // that pose is what followers deviate from (FollowTwinLimb).
  std::vector<BodyPose> before_limbs(trajectory.poses.size());
  for (int frame = trajectory.first_frame; frame <= last_frame; ++frame) {
    if (is_keyframe(frame)) continue;  // fitted
    BodyPose& pose = trajectory.at(frame);
    if (head_filled) {
      if (const auto pixel = PixelAt(*head_filled, frame)) {
        pose = FollowHead(model,
                          camera,
                          pose,
                          *head_filled,
                          *pixel,
                          translation_share[KeyframeIntervalOf(keyframes, frame)]);
      }
    }
    before_limbs[frame - trajectory.first_frame] = pose;
  }
  // Planar mode: where a hand's or foot's image angle was measured, the limb is solved for it too
  // (first, limb by limb: the limbs are independent chains); across the frames where it was not,
  // the part's angle relative to the forearm/shin is interpolated between the nearest frames that
  // measured it (the keyframes count). The foot's absolute angle swings through 40 degrees in a
  // walk's 15-frame gap, its angle to the shin much less. A follower has no angle in its interval
  // (it has no track sample there).
  std::vector<std::vector<std::optional<double>>> relative_angle(limbs.size());
  for (size_t li = 0; li < limbs.size() && options.mode == MotionMode::kPlanar; ++li) {
    const Limb& limb = limbs[li];
    if (std::none_of(limb.target.angle_rad.begin(),
                     limb.target.angle_rad.end(),
                     [](const std::optional<double>& a) { return a.has_value(); }))
      continue;  // no angle measured: the interpolated poses' own angles stand
    std::vector<std::optional<double>>& relative = relative_angle[li];
    relative.resize(limb.target.pixel.size());
    for (size_t i = 0; i < relative.size(); ++i) {
      const int frame = limb.target.first_frame + static_cast<int>(i);
      if (frame < trajectory.first_frame || frame > last_frame) continue;
      BodyPose& pose = trajectory.at(frame);
      if (!is_keyframe(frame)) {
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

  for (int frame = trajectory.first_frame; frame <= last_frame; ++frame) {
    if (is_keyframe(frame)) continue;  // fitted
    BodyPose& pose = trajectory.at(frame);
    const std::vector<Part>& following = followers[KeyframeIntervalOf(keyframes, frame)];
    for (size_t li = 0; li < limbs.size(); ++li) {
      const Limb& limb = limbs[li];
      // A follower's track is lost in the whole interval: its filled samples are only a guess.
      if (std::find(following.begin(), following.end(), limb.chain.upper) != following.end())
        continue;
      if (std::any_of(limb.long_gaps.begin(), limb.long_gaps.end(), [&](const TrackGap& gap) {
            return gap.Contains(frame);
          }))
        continue;  // interpolated below
      const auto pixel = PixelAt(limb.target, frame);
      if (!pixel) continue;
      const std::vector<std::optional<double>>& relative = relative_angle[li];
      const int i = frame - limb.target.first_frame;
      if (!relative.empty() && AngleAt(limb.target, frame)) continue;  // solved above
      if (!relative.empty() && relative[i]) {
        TurnDistalTo(
            model, camera, limb.chain, limb.target, *relative[i], /*relative=*/true, &pose);
      }
      // 3D mode starts each limb from the frame's interpolated pose. Tried and not kept: starting
      // from the previous frame's solved limb (upper and middle rotations), which follows an arm
      // that leaves the keyframes' pose far behind. `vmocap track --mode 3d`, template-ik +
      // refine, mean px (now: jumping jacks 8.55, builtin:wave 3.37, bench paper's shelf 4.62 and
      // walk 3.43, CMU 131_01 walk 13.74): always 5.63, 0.20, 7.87, 5.03, 14.73 (a wrong swivel
      // is carried on instead of reset each frame); only where the interpolated start's solution
      // is more than 0.2 / 0.3 / 0.45 rad from the previous frame's and the other is nearer:
      // 8.08 / 5.78 / 8.54, 0.26 / 0.38 / 0.20, 4.68 / 4.68 / 4.65, 6.02 / 3.26 / 4.53, 18.01 /
      // 13.95 / 12.98, too irregular in the threshold to choose one. With truth's anchors as the
      // tracks (an oracle) the jacks went 7.22 -> 5.14 px (6.77 -> 5.22 unrefined).
      pose = SolveLimb(model, camera, pose, limb.chain, *pixel, limb.bend_sign, options.mode);
    }
  }
  for (const Limb& limb : limbs) {
    for (const TrackGap& gap : limb.long_gaps) InterpolateLimbAcross(limb.chain, gap, &trajectory);
  }
  // Followers and copies last: they take their twin's final pose.
  for (int frame = trajectory.first_frame; frame <= last_frame; ++frame) {
    if (is_keyframe(frame)) continue;
    BodyPose& pose = trajectory.at(frame);
    const std::vector<Part>& following = followers[KeyframeIntervalOf(keyframes, frame)];
    for (Part upper : following)
      FollowTwinLimb(upper, before_limbs[frame - trajectory.first_frame], &pose);
    for (Part upper : copied_to_twins) CopyToTwinLimb(upper, &pose);
  }
  return trajectory;
}

}  // namespace vmocap
