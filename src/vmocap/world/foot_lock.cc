// GroundingShifts and LockFeet: contact runs, their held places, the eased corrections and the
// two-bone leg IK that applies them.
#include "vmocap/world/foot_lock.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "vmocap/core/error.h"
#include "vmocap/core/gaps.h"
#include "vmocap/world/ground.h"

namespace vmocap {
namespace {

// A run of frames [first, last] in which one foot rests on one point (FootPoints index).
struct ContactRun {
  int first = 0, last = 0;
  int point = 0;
  Eigen::Vector3d correction_first = Eigen::Vector3d::Zero();  // applied at `first`
  Eigen::Vector3d correction_last = Eigen::Vector3d::Zero();   // applied at `last`
  // The foot's turn (scene frame) KeepFootAboveFloor applied at `first` and at `last`.
  Eigen::Quaterniond pitch_first = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond pitch_last = Eigen::Quaterniond::Identity();
};

// The runs of `side` (0 left, 1 right): per frame the lower of its resting points (heel, toe), the
// previous frame's kept until the other is lower by more than kAnchorSwitchM (heel strike rests on
// the heel, toe-off on the toe; a flat foot does not flicker between them).
constexpr double kAnchorSwitchM = 0.01;

std::vector<ContactRun> Runs(const std::vector<FootContacts>& contacts,
                             const std::vector<std::array<Eigen::Vector3d, 4>>& points,
                             int side) {
  std::vector<ContactRun> runs;
  const int n = static_cast<int>(contacts.size());
  const int heel = 2 * side, toe = heel + 1;
  int previous = -1;
  for (int i = 0; i < n; ++i) {
    int point = -1;
    if (contacts[i][heel] && contacts[i][toe]) {
      // Scene y is down: the lower point has the larger y.
      const int lower = points[i][heel].y() >= points[i][toe].y() ? heel : toe;
      const int other = lower == heel ? toe : heel;
      point = previous == other && points[i][lower].y() - points[i][other].y() <= kAnchorSwitchM
                  ? other
                  : lower;
    } else if (contacts[i][heel] || contacts[i][toe]) {
      point = contacts[i][heel] ? heel : toe;
    }
    previous = point;
    if (point < 0) continue;
    if (!runs.empty() && runs.back().last == i - 1 && runs.back().point == point) {
      runs.back().last = i;
    } else {
      runs.push_back({i, i, point});
    }
  }
  return runs;
}

Eigen::Vector3d PointOf(const BodyModel& model, const BodyPose& pose, int point) {
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  return FootPoints(model, k)[point];
}

Part FootOf(int side) { return side == 0 ? Part::kLFoot : Part::kRFoot; }

// Out of the leg's reach, a centimetre of the ankle's height off its target counts as this many
// centimetres along the floor: a planted foot gives way mostly along the floor rather than being
// lifted off it by a stretched leg (1 would be the nearest reachable point).
constexpr double kHeightOverSlide = 3.0;  // docs/experiments/world.md#W5

// Returns the point the leg from `hip` (length `leg`) reaches nearest to `target` in the metric
// above: in the vertical plane through both, the angle from the vertical minimising the weighted
// squared distance (golden-section search).
Eigen::Vector3d ReachableTarget(const Eigen::Vector3d& hip,
                                double leg,
                                const Eigen::Vector3d& target) {
  const Eigen::Vector3d offset = target - hip;
  if (offset.norm() <= leg) return target;
  Eigen::Vector2d across(offset.x(), offset.z());  // horizontal; scene y is down
  const double h = across.norm(), v = offset.y();
  if (h > 1e-12) across /= h;
  const auto cost = [&](double angle) {
    const double dh = leg * std::sin(angle) - h, dv = leg * std::cos(angle) - v;
    return dh * dh + kHeightOverSlide * kHeightOverSlide * dv * dv;
  };
  // Between straight down (0) and the unweighted nearest point's angle, where the weighted one
  // lies: there the ankle is higher than the target, lower down it would not reach as far.
  double lo = 0, hi = std::atan2(h, v);
  constexpr double kGolden = 0.6180339887498949;
  for (int i = 0; i < 60; ++i) {
    const double a = hi - kGolden * (hi - lo), b = lo + kGolden * (hi - lo);
    if (cost(a) < cost(b)) {
      hi = b;
    } else {
      lo = a;
    }
  }
  const double angle = 0.5 * (lo + hi);
  return hip + Eigen::Vector3d(leg * std::sin(angle) * across.x(),
                               leg * std::cos(angle),
                               leg * std::sin(angle) * across.y());
}

// Moves the ankle of `side` by `correction` (the resting point moves with it); beyond the leg's
// reach, to ReachableTarget.
void Correct(const BodyModel& model, int side, const Eigen::Vector3d& correction, BodyPose* pose) {
  if (correction.squaredNorm() == 0) return;
  const Part foot = FootOf(side);
  BodyKinematics k;
  ForwardKinematics(model, *pose, &k);
  const Eigen::Vector3d& hip = k.joint_position[Index(foot) - 2];
  const Eigen::Vector3d& knee = k.joint_position[Index(foot) - 1];
  const Eigen::Vector3d& ankle = k.joint_position[Index(foot)];
  const double leg = ((knee - hip).norm() + (ankle - knee).norm()) * (1 - 1e-6);
  ReachWithLeg(model, foot, ReachableTarget(hip, leg, ankle + correction), pose);
}

constexpr double kFloorToleranceM = 1e-3;  // a point this far below the floor counts as on it

// Turns the foot of `side` in `pose` by `turn` (scene frame) about its ankle.
void TurnFoot(int side, const Eigen::Quaterniond& turn, const BodyKinematics& k, BodyPose* pose) {
  const int foot = Index(FootOf(side)), shin = foot - 1;
  const Eigen::Matrix3d world_foot = turn.toRotationMatrix() * k.camera_from_part[foot];
  pose->rotation[foot] =
      Eigen::Quaterniond(k.camera_from_part[shin].transpose() * world_foot).normalized();
}

// Keeps the other resting point of the foot of `side` (the toe when `anchor` is the heel, and the
// reverse) from going below the floor (scene y = 0): the foot is pitched about the anchor until
// that point is on the floor, the anchor held where it is. The lock holds one point; a foot turned
// toe-down while its heel is held would otherwise push the toe through the floor. Returns the turn
// applied (identity when none was needed).
Eigen::Quaterniond KeepFootAboveFloor(const BodyModel& model,
                                      int side,
                                      int anchor,
                                      BodyPose* pose) {
  const int other = anchor % 2 == 0 ? anchor + 1 : anchor - 1;
  BodyKinematics k;
  ForwardKinematics(model, *pose, &k);
  std::array<Eigen::Vector3d, 4> points = FootPoints(model, k);
  const Eigen::Vector3d held = points[anchor];
  const Eigen::Vector3d along = points[other] - held;
  if (points[other].y() <= 0 || held.y() > kFloorToleranceM) return Eigen::Quaterniond::Identity();
  // The turn in the vertical plane through `along` that lifts its end to the floor.
  const double length = along.norm();
  const Eigen::Vector2d flat(along.x(), along.z());
  const double wanted_drop = std::clamp(-held.y(), -length, length);  // y of the end above `held`
  const double flat_length = std::sqrt(length * length - wanted_drop * wanted_drop);
  Eigen::Vector3d wanted(0, wanted_drop, 0);
  if (flat.norm() > 1e-12) {
    wanted.x() = flat_length * flat.x() / flat.norm();
    wanted.z() = flat_length * flat.y() / flat.norm();
  }
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(along, wanted);
  TurnFoot(side, turn, k, pose);
  // The turn was about the ankle: bring the anchor back with the leg.
  ForwardKinematics(model, *pose, &k);
  Correct(model, side, held - FootPoints(model, k)[anchor], pose);
  return turn;
}

// Smoothstep weight of a frame `distance` frames outside a run, 0 beyond `blend` frames.
double EaseWeight(int distance, int blend) {
  if (distance > blend) return 0;
  const double t = 1 - static_cast<double>(distance) / (blend + 1);
  return t * t * (3 - 2 * t);
}

}  // namespace

void FootLockOptions::Check() const { VMOCAP_CHECK(blend_s >= 0) << "blend_s " << blend_s; }

std::vector<double> GroundingShifts(const std::vector<FootMeasure>& feet,
                                    const std::vector<FootContacts>& contacts) {
  VMOCAP_CHECK(feet.size() == contacts.size()) << feet.size() << " vs " << contacts.size();
  std::vector<std::optional<double>> at_contacts(feet.size());
  for (size_t i = 0; i < feet.size(); ++i) {
    for (int p = 0; p < kNumFootPoints; ++p) {
      if (!contacts[i][p]) continue;
      at_contacts[i] = std::min(at_contacts[i].value_or(HUGE_VAL), feet[i].height_m[p]);
    }
  }
  const std::vector<std::optional<double>> filled =
      FillGaps(at_contacts, [](double a, double b, double t) { return a + t * (b - a); });
  std::vector<double> shifts(feet.size(), 0.0);
  for (size_t i = 0; i < feet.size(); ++i) {
    const double lowest = *std::min_element(feet[i].height_m.begin(), feet[i].height_m.end());
    shifts[i] = std::min(filled[i].value_or(0.0), lowest);
  }
  return shifts;
}

bool ReachWithLeg(const BodyModel& model,
                  Part foot,
                  const Eigen::Vector3d& ankle_target,
                  BodyPose* pose) {
  VMOCAP_CHECK(foot == Part::kLFoot || foot == Part::kRFoot) << "part " << Index(foot);
  const Part shin = PartAt(Index(foot) - 1), thigh = PartAt(Index(foot) - 2);
  BodyKinematics k;
  ForwardKinematics(model, *pose, &k);
  const Eigen::Vector3d hip = k.joint_position[Index(thigh)];
  const Eigen::Vector3d knee = k.joint_position[Index(shin)];
  const Eigen::Vector3d ankle = k.joint_position[Index(foot)];
  const double l1 = (knee - hip).norm(), l2 = (ankle - knee).norm();
  Eigen::Vector3d to_target = ankle_target - hip;
  const double wanted = to_target.norm();
  const double reach = std::clamp(wanted, std::abs(l1 - l2) + 1e-6, (l1 + l2) * (1 - 1e-9));
  const Eigen::Vector3d axis = wanted > 1e-12 ? Eigen::Vector3d(to_target / wanted)
                                              : Eigen::Vector3d(ankle - hip).normalized();
  // The knee stays on its side of the hip-to-ankle line: the current knee offset from that line,
  // or the thigh's forward direction (-z) for a straight leg.
  Eigen::Vector3d pole = (knee - hip) - (knee - hip).dot(axis) * axis;
  if (pole.norm() < 1e-6 * l1) {
    const Eigen::Vector3d forward = -k.camera_from_part[Index(thigh)].col(2);
    pole = forward - forward.dot(axis) * axis;
  }
  pole.normalize();
  const double cos_hip =
      std::clamp((l1 * l1 + reach * reach - l2 * l2) / (2 * l1 * reach), -1.0, 1.0);
  const Eigen::Vector3d new_knee =
      hip + l1 * (cos_hip * axis + std::sqrt(1 - cos_hip * cos_hip) * pole);
  const Eigen::Vector3d new_ankle = hip + reach * axis;

  const Eigen::Matrix3d turn_thigh =
      Eigen::Quaterniond::FromTwoVectors(knee - hip, new_knee - hip).toRotationMatrix();
  const Eigen::Matrix3d world_thigh = turn_thigh * k.camera_from_part[Index(thigh)];
  const Eigen::Matrix3d turn_shin =
      Eigen::Quaterniond::FromTwoVectors(turn_thigh * (ankle - knee), new_ankle - new_knee)
          .toRotationMatrix();
  const Eigen::Matrix3d world_shin = turn_shin * turn_thigh * k.camera_from_part[Index(shin)];
  const Eigen::Matrix3d& world_waist = k.camera_from_part[Index(Part::kWaist)];
  const Eigen::Matrix3d& world_foot = k.camera_from_part[Index(foot)];
  pose->rotation[Index(thigh)] =
      Eigen::Quaterniond(world_waist.transpose() * world_thigh).normalized();
  pose->rotation[Index(shin)] =
      Eigen::Quaterniond(world_thigh.transpose() * world_shin).normalized();
  pose->rotation[Index(foot)] =
      Eigen::Quaterniond(world_shin.transpose() * world_foot).normalized();
  return reach == wanted;
}

std::vector<BodyPose> LockFeet(const BodyModel& model,
                               const std::vector<BodyPose>& poses,
                               const std::vector<FootContacts>& contacts,
                               const std::vector<int>& pinned,
                               double fps,
                               const FootLockOptions& options) {
  options.Check();
  VMOCAP_CHECK(poses.size() == contacts.size()) << poses.size() << " vs " << contacts.size();
  VMOCAP_CHECK(fps > 0) << fps;
  const int n = static_cast<int>(poses.size());
  std::vector<bool> is_pinned(n, false);
  for (int i : pinned) {
    if (i >= 0 && i < n) is_pinned[i] = true;
  }
  const int blend = static_cast<int>(std::lround(options.blend_s * fps));
  std::vector<BodyPose> out = poses;
  std::vector<std::array<Eigen::Vector3d, 4>> points(n);
  BodyKinematics k;
  for (int i = 0; i < n; ++i) {
    ForwardKinematics(model, poses[i], &k);
    points[i] = FootPoints(model, k);
  }
  for (int side = 0; side < 2; ++side) {
    std::vector<ContactRun> runs = Runs(contacts, points, side);
    for (size_t r = 0; r < runs.size(); ++r) {
      ContactRun& run = runs[r];
      std::optional<Eigen::Vector3d> place;
      int pinned_frame = -1;  // a pinned frame's point off the floor eases onto it away from there
      for (int i = run.first; i <= run.last && !place; ++i) {
        if (is_pinned[i]) {
          place = PointOf(model, out[i], run.point);
          pinned_frame = i;
        }
      }
      if (!place && r > 0 && runs[r - 1].last == run.first - 1) {
        place = PointOf(model, out[run.first - 1], run.point);
        place->y() = 0;
      }
      if (!place) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int i = run.first; i <= run.last; ++i) sum += PointOf(model, out[i], run.point);
        place = sum / (run.last - run.first + 1);
        place->y() = 0;
      }
      for (int i = run.first; i <= run.last; ++i) {
        if (is_pinned[i]) continue;
        Eigen::Vector3d target = *place;
        if (pinned_frame >= 0) target.y() *= EaseWeight(std::abs(i - pinned_frame), blend);
        const Eigen::Vector3d correction = target - PointOf(model, out[i], run.point);
        if (i == run.first) run.correction_first = correction;
        if (i == run.last) run.correction_last = correction;
        Correct(model, side, correction, &out[i]);
        const Eigen::Quaterniond pitch = KeepFootAboveFloor(model, side, run.point, &out[i]);
        if (i == run.first) run.pitch_first = pitch;
        if (i == run.last) run.pitch_last = pitch;
      }
    }
    // Ease in and out: frames between runs take the nearer runs' edge corrections, fading with
    // the distance; a pinned frame stops the fade.
    // The foot's pitch at a run's edge fades the same way.
    std::vector<Eigen::Vector3d> ease(n, Eigen::Vector3d::Zero());
    std::vector<Eigen::Quaterniond> ease_pitch(n, Eigen::Quaterniond::Identity());
    const Eigen::Quaterniond none = Eigen::Quaterniond::Identity();
    for (const ContactRun& run : runs) {
      for (int d = 1; d <= blend; ++d) {
        const int before = run.first - d;
        if (before < 0 || is_pinned[before]) break;
        ease[before] += EaseWeight(d, blend) * run.correction_first;
        ease_pitch[before] = none.slerp(EaseWeight(d, blend), run.pitch_first) * ease_pitch[before];
      }
      for (int d = 1; d <= blend; ++d) {
        const int after = run.last + d;
        if (after >= n || is_pinned[after]) break;
        ease[after] += EaseWeight(d, blend) * run.correction_last;
        ease_pitch[after] = none.slerp(EaseWeight(d, blend), run.pitch_last) * ease_pitch[after];
      }
    }
    std::vector<bool> in_run(n, false);
    for (const ContactRun& run : runs) {
      for (int i = run.first; i <= run.last; ++i) in_run[i] = true;
    }
    for (int i = 0; i < n; ++i) {
      if (in_run[i] || is_pinned[i]) continue;
      Correct(model, side, ease[i], &out[i]);
      if (!ease_pitch[i].isApprox(none)) {
        BodyKinematics k;
        ForwardKinematics(model, out[i], &k);
        TurnFoot(side, ease_pitch[i], k, &out[i]);
      }
      // A foot outside the runs below the floor (e.g. eased toward a run's correction) is lifted
      // onto it.
      BodyKinematics moved;
      ForwardKinematics(model, out[i], &moved);
      const std::array<Eigen::Vector3d, 4> feet = FootPoints(model, moved);
      const double below = std::max(feet[2 * side].y(), feet[2 * side + 1].y());
      if (below > kFloorToleranceM) Correct(model, side, Eigen::Vector3d(0, -below, 0), &out[i]);
    }
  }
  return out;
}

}  // namespace vmocap
