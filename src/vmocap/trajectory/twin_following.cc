// Twin following: which untracked limbs follow their tracked twin, and turning them after refining.
#include <algorithm>
#include <array>
#include <optional>

#include "vmocap/core/error.h"
#include "vmocap/ik/two_link_ik.h"
#include "vmocap/trajectory/interpolation.h"
#include "vmocap/trajectory/limb_symmetry.h"
#include "vmocap/trajectory/template_ik.h"
#include "vmocap/trajectory/template_ik_internal.h"

namespace vmocap {
namespace {

using template_ik_internal::FollowTwinLimb;
using template_ik_internal::PixelAt;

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

}  // namespace

namespace template_ik_internal {

void FollowTwinLimb(Part upper, const BodyPose& reference, BodyPose* pose) {
  const Part twin = TwinLimb(upper);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Quaterniond twin_deviation =
        reference.rotation[Index(twin) + k].conjugate() * pose->rotation[Index(twin) + k];
    pose->rotation[Index(upper) + k] =
        (reference.rotation[Index(upper) + k] * MirrorRotation(twin_deviation)).normalized();
  }
}

}  // namespace template_ik_internal

std::vector<std::vector<Part>> TwinFollowers(const BodyModel& model,
                                             const PinholeCamera& camera,
                                             const std::vector<FittedKeyframe>& keyframes,
                                             int last_frame,
                                             const std::vector<TrackedTarget>& limb_ends,
                                             const std::vector<Part>& exclude,
                                             const TemplateIkOptions& options) {
  options.Check();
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
  // Planar mode only: in 3D the near limb's solve is poorer and the follower takes its errors up
  // (docs/experiments/initial-trajectory.md#I3).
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

}  // namespace vmocap
