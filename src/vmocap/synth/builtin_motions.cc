#include "vmocap/synth/builtin_motions.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFps = 30.0;
constexpr double kHeightM = 1.75;

// Joint-angle channels of an authored pose, degrees. Signs follow the body: flexion moves a limb
// forward (towards the subject's front), abduction away from the midline. Thigh and foot pitches
// are absolute (relative to the walking heading, not to the pelvis), so leaning the trunk does not
// swing the legs and a foot at pitch 0 stands flat.
enum Channel : int {
  kPelvisYaw = 0,  // turns the left hip forward
  kTrunkPitch,     // waist leans forward
  kChestPitch,     // chest leans forward relative to the waist
  kChestYaw,       // chest turns (left shoulder forward)
  kNeckPitch,
  kHeadPitch,  // head nods forward (negative: looks up)
  kLShoulderFlex,
  kLShoulderAbd,
  kLShoulderTwist,  // outward rotation of the upper arm about its own axis
  kLElbowFlex,
  kLWristFlex,
  kRShoulderFlex,
  kRShoulderAbd,
  kRShoulderTwist,
  kRElbowFlex,
  kRWristFlex,
  kLHipPitch,  // thigh forward of vertical
  kLHipAbd,
  kLKneeFlex,
  kLFootPitch,  // toes up from flat
  kRHipPitch,
  kRHipAbd,
  kRKneeFlex,
  kRFootPitch,
  kNumChannels,
};
using Angles = std::array<double, kNumChannels>;

Eigen::Matrix3d Rx(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d Ry(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d Rz(double deg) {
  return Eigen::AngleAxisd(deg * kPi / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Foot pitch (degrees, toes up) at which the bottoms of the heel and toe ends of the foot shape are
// level: the model's rest foot points down from the ankle to the toe.
double FlatFootPitch(const BodyDimensions& d) {
  const int foot = Index(Part::kLFoot);
  const double rise = d.foot_drop + d.radius_end[foot].y() - d.radius_start[foot].y();
  return std::atan2(rise, d.foot_length) * 180 / kPi;
}

// Pose of the angles with the root at the scene origin and the subject heading along the scene's
// -z.
BodyPose PoseFromAngles(const BodyDimensions& d, const Angles& a) {
  BodyPose pose;
  pose.root_position.setZero();
  auto set = [&](Part part, const Eigen::Matrix3d& parent_from_part) {
    pose.rotation[Index(part)] = Eigen::Quaterniond(parent_from_part).normalized();
  };
  const Eigen::Matrix3d heading = Ry(a[kPelvisYaw]);
  const Eigen::Matrix3d scene_from_waist = heading * Rx(a[kTrunkPitch]);
  set(Part::kWaist, scene_from_waist);
  set(Part::kChest, Ry(a[kChestYaw]) * Rx(a[kChestPitch]));
  set(Part::kNeck, Rx(a[kNeckPitch]));
  set(Part::kHead, Rx(a[kHeadPitch]));
  // Left abduction moves the arm to +x (the subject's left), right abduction to -x.
  set(Part::kLUpperArm, Rx(-a[kLShoulderFlex]) * Rz(-a[kLShoulderAbd]) * Ry(-a[kLShoulderTwist]));
  set(Part::kLForearm, Rx(-a[kLElbowFlex]));
  set(Part::kLHand, Rx(-a[kLWristFlex]));
  set(Part::kRUpperArm, Rx(-a[kRShoulderFlex]) * Rz(a[kRShoulderAbd]) * Ry(a[kRShoulderTwist]));
  set(Part::kRForearm, Rx(-a[kRElbowFlex]));
  set(Part::kRHand, Rx(-a[kRWristFlex]));
  struct Leg {
    Part thigh, shin, foot;
    Channel pitch, abd, knee, foot_pitch;
    double side;  // +1 left, -1 right
  };
  for (const Leg& leg : {Leg{Part::kLThigh,
                             Part::kLShin,
                             Part::kLFoot,
                             kLHipPitch,
                             kLHipAbd,
                             kLKneeFlex,
                             kLFootPitch,
                             1.0},
                         Leg{Part::kRThigh,
                             Part::kRShin,
                             Part::kRFoot,
                             kRHipPitch,
                             kRHipAbd,
                             kRKneeFlex,
                             kRFootPitch,
                             -1.0}}) {
    const Eigen::Matrix3d scene_from_thigh =
        heading * Rx(-a[leg.pitch]) * Rz(-leg.side * a[leg.abd]);
    const Eigen::Matrix3d thigh_from_shin = Rx(a[leg.knee]);
    const Eigen::Matrix3d scene_from_foot = heading * Rx(-a[leg.foot_pitch] - FlatFootPitch(d));
    set(leg.thigh, scene_from_waist.transpose() * scene_from_thigh);
    set(leg.shin, thigh_from_shin);
    set(leg.foot, (scene_from_thigh * thigh_from_shin).transpose() * scene_from_foot);
  }
  return pose;
}

// The bottoms of the heel and toe ends of both foot shapes (scene frame, y down): where a foot
// touches the floor.
std::array<Eigen::Vector3d, 4> SolePoints(const BodyModel& model, const BodyKinematics& k) {
  const BodyDimensions& d = model.dimensions();
  std::array<Eigen::Vector3d, 4> out;
  int i = 0;
  for (Part foot : {Part::kLFoot, Part::kRFoot}) {
    out[i++] =
        k.joint_position[Index(foot)] + Eigen::Vector3d(0, d.radius_start[Index(foot)].y(), 0);
    out[i++] = k.ToCamera(foot, model.end_in_part(foot)) +
               Eigen::Vector3d(0, d.radius_end[Index(foot)].y(), 0);
  }
  return out;
}

// Index of the lowest sole point (largest y).
int LowestSolePoint(const std::array<Eigen::Vector3d, 4>& sole) {
  int lowest = 0;
  for (int i = 1; i < 4; ++i) {
    if (sole[i].y() > sole[lowest].y()) lowest = i;
  }
  return lowest;
}

// One channel's keys (time, value), interpolated by a monotone cubic (Fritsch-Carlson tangents: no
// overshoot, flat at holds and extremes).
class Curve {
 public:
  Curve(std::vector<std::pair<double, double>> keys, bool periodic, double period = 1.0) {
    if (periodic) {  // wrap one key on each side so the tangents at the seam are periodic too
      std::vector<std::pair<double, double>> wrapped;
      wrapped.emplace_back(keys[keys.size() - 2].first - period, keys[keys.size() - 2].second);
      wrapped.insert(wrapped.end(), keys.begin(), keys.end());
      wrapped.emplace_back(keys[1].first + period, keys[1].second);
      keys = std::move(wrapped);
    }
    keys_ = std::move(keys);
    periodic_ = periodic;
    period_ = period;
    const int n = static_cast<int>(keys_.size());
    tangent_.assign(n, 0.0);
    for (int i = 1; i + 1 < n; ++i) {
      const double d0 = Slope(i - 1), d1 = Slope(i);
      if (d0 * d1 > 0) tangent_[i] = 2.0 / (1.0 / d0 + 1.0 / d1);
    }
  }

  double operator()(double t) const {
    if (periodic_)
      t = keys_[1].first + std::fmod(std::fmod(t - keys_[1].first, period_) + period_, period_);
    if (t <= keys_.front().first) return keys_.front().second;
    if (t >= keys_.back().first) return keys_.back().second;
    int i = 0;
    while (keys_[i + 1].first < t) ++i;
    const double h = keys_[i + 1].first - keys_[i].first;
    const double s = (t - keys_[i].first) / h;
    const double h00 = (1 + 2 * s) * (1 - s) * (1 - s), h10 = s * (1 - s) * (1 - s);
    const double h01 = s * s * (3 - 2 * s), h11 = s * s * (s - 1);
    return h00 * keys_[i].second + h10 * h * tangent_[i] + h01 * keys_[i + 1].second +
           h11 * h * tangent_[i + 1];
  }

 private:
  double Slope(int i) const {
    return (keys_[i + 1].second - keys_[i].second) / (keys_[i + 1].first - keys_[i].first);
  }
  std::vector<std::pair<double, double>> keys_;
  std::vector<double> tangent_;
  bool periodic_ = false;
  double period_ = 1.0;
};

// Walking: one gait cycle of the right leg as functions of the phase (0 = right heel strike), the
// left leg half a cycle later, arms swinging against the opposite leg; the foot on the floor does
// not slide.
MotionClip Walk() {
  const double cycle_s = 1.1;
  const int num_frames = 150;
  // Thigh pitch, knee flexion and foot pitch over the cycle (sagittal gait curves of a normal
  // walk).
  const Curve hip({{0.00, 24},
                   {0.15, 19},
                   {0.35, 2},
                   {0.50, -13},
                   {0.60, -9},
                   {0.75, 14},
                   {0.88, 26},
                   {1.00, 24}},
                  true);
  const Curve knee({{0.00, 3},
                    {0.12, 16},
                    {0.35, 5},
                    {0.50, 8},
                    {0.62, 40},
                    {0.72, 60},
                    {0.85, 25},
                    {0.95, 3},
                    {1.00, 3}},
                   true);
  const Curve foot({{0.00, 14},
                    {0.08, 0},
                    {0.40, 0},
                    {0.50, -10},
                    {0.62, -42},
                    {0.75, -12},
                    {0.88, 8},
                    {1.00, 14}},
                   true);
  auto angles_at = [&](double phase) {
    Angles a{};
    const double right = phase, left = phase + 0.5;
    a[kRHipPitch] = hip(right);
    a[kRKneeFlex] = knee(right);
    a[kRFootPitch] = foot(right);
    a[kLHipPitch] = hip(left);
    a[kLKneeFlex] = knee(left);
    a[kLFootPitch] = foot(left);
    a[kLHipAbd] = a[kRHipAbd] = 2;
    a[kPelvisYaw] = 0.2 * (a[kLHipPitch] - a[kRHipPitch]);
    a[kChestYaw] = -1.4 * a[kPelvisYaw];
    a[kTrunkPitch] = 3;
    a[kHeadPitch] = -3;
    // Each arm swings with the opposite leg; the elbow bends more when the arm is forward.
    a[kLShoulderFlex] = 0.75 * (a[kRHipPitch] - 6);
    a[kRShoulderFlex] = 0.75 * (a[kLHipPitch] - 6);
    a[kLElbowFlex] = 14 + 0.6 * std::max(0.0, a[kLShoulderFlex]);
    a[kRElbowFlex] = 14 + 0.6 * std::max(0.0, a[kRShoulderFlex]);
    a[kLShoulderAbd] = a[kRShoulderAbd] = 7;
    return a;
  };
  MotionClip clip;
  clip.dimensions = BodyDimensions::ForHeight(kHeightM);
  clip.fps = kFps;
  const BodyModel model(clip.dimensions);
  BodyKinematics k;
  // The root travels so that the foot point on the floor (the lowest sole point) does not slide:
  // each frame it moves by the opposite of that point's horizontal motion relative to the root.
  Eigen::Vector3d root = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 4> previous_sole;
  for (int f = 0; f < num_frames; ++f) {
    BodyPose pose = PoseFromAngles(clip.dimensions, angles_at(f / kFps / cycle_s));
    ForwardKinematics(model, pose, &k);
    const std::array<Eigen::Vector3d, 4> sole = SolePoints(model, k);
    const int contact = LowestSolePoint(sole);
    if (f > 0) {
      root.x() -= sole[contact].x() - previous_sole[contact].x();
      root.z() -= sole[contact].z() - previous_sole[contact].z();
    }
    previous_sole = sole;
    pose.root_position = Eigen::Vector3d(root.x(), -sole[contact].y(), root.z());
    clip.poses.push_back(pose);
  }
  // Centre the path on the scene origin.
  const Eigen::Vector3d middle =
      0.5 * (clip.poses.front().root_position + clip.poses.back().root_position);
  for (BodyPose& pose : clip.poses) {
    pose.root_position.x() -= middle.x();
    pose.root_position.z() -= middle.z();
  }
  return clip;
}

// Key poses at frame times; each channel interpolated by a monotone cubic. Feet stay where they are
// on the floor (the ankles' midpoint is pinned horizontally) and the lowest foot point touches the
// floor.
MotionClip FromKeyPoses(const std::vector<std::pair<double, Angles>>& keys, int num_frames) {
  std::vector<Curve> curves;
  for (int c = 0; c < kNumChannels; ++c) {
    std::vector<std::pair<double, double>> channel;
    for (const auto& [frame, angles] : keys) channel.emplace_back(frame, angles[c]);
    curves.emplace_back(channel, false);
  }
  MotionClip clip;
  clip.dimensions = BodyDimensions::ForHeight(kHeightM);
  clip.fps = kFps;
  const BodyModel model(clip.dimensions);
  BodyKinematics k;
  for (int f = 0; f < num_frames; ++f) {
    Angles a;
    for (int c = 0; c < kNumChannels; ++c) a[c] = curves[c](f);
    BodyPose pose = PoseFromAngles(clip.dimensions, a);
    ForwardKinematics(model, pose, &k);
    const Eigen::Vector3d ankles =
        0.5 * (k.joint_position[Index(Part::kLFoot)] + k.joint_position[Index(Part::kRFoot)]);
    const std::array<Eigen::Vector3d, 4> sole = SolePoints(model, k);
    pose.root_position =
        Eigen::Vector3d(-ankles.x(), -sole[LowestSolePoint(sole)].y(), -ankles.z());
    clip.poses.push_back(pose);
  }
  return clip;
}

Angles Standing() {
  Angles a{};
  a[kLShoulderAbd] = a[kRShoulderAbd] = 6;
  a[kLElbowFlex] = a[kRElbowFlex] = 10;
  a[kLHipAbd] = a[kRHipAbd] = 3;
  return a;
}

// Reach up to a high shelf with the left hand, take an object, bend and put it on a low shelf.
MotionClip Shelf() {
  const Angles stand = Standing();
  Angles reach = stand;
  reach[kLShoulderFlex] = 165;
  reach[kLShoulderAbd] = 4;
  reach[kLElbowFlex] = 8;
  reach[kLWristFlex] = -10;
  reach[kRShoulderFlex] = 10;
  reach[kTrunkPitch] = -3;
  reach[kHeadPitch] = -22;
  reach[kLFootPitch] = reach[kRFootPitch] = 0;
  Angles grab = reach;
  grab[kLElbowFlex] = 22;
  grab[kLWristFlex] = 15;
  Angles carry = stand;
  carry[kLShoulderFlex] = 95;
  carry[kLElbowFlex] = 45;
  carry[kTrunkPitch] = 12;
  carry[kLHipPitch] = carry[kRHipPitch] = 12;
  carry[kLKneeFlex] = carry[kRKneeFlex] = 25;
  carry[kHeadPitch] = 5;
  Angles low = stand;
  low[kTrunkPitch] = 42;
  low[kChestPitch] = 15;
  low[kHeadPitch] = -30;
  low[kLShoulderFlex] = 75;
  low[kLElbowFlex] = 15;
  low[kLWristFlex] = -5;
  low[kRShoulderFlex] = 30;
  low[kRElbowFlex] = 30;
  low[kLHipPitch] = low[kRHipPitch] = 55;
  low[kLKneeFlex] = low[kRKneeFlex] = 85;
  Angles release = low;
  release[kLElbowFlex] = 5;
  release[kLWristFlex] = 10;
  Angles rise = stand;
  rise[kTrunkPitch] = 10;
  rise[kLHipPitch] = rise[kRHipPitch] = 8;
  rise[kLKneeFlex] = rise[kRKneeFlex] = 12;
  rise[kLShoulderFlex] = 25;
  rise[kLElbowFlex] = 35;
  return FromKeyPoses(
      {{0, stand}, {10, reach}, {14, grab}, {22, carry}, {29, low}, {33, release}, {39, rise}}, 40);
}

// Raise the right hand and wave it side to side in the frontal plane, three times.
MotionClip Wave() {
  const Angles stand = Standing();
  Angles up = stand;
  up[kRShoulderAbd] = 100;
  up[kRShoulderTwist] = 90;  // turns the elbow's hinge so the forearm swings in the frontal plane
  up[kRElbowFlex] = 95;
  up[kHeadPitch] = -5;
  Angles out = up, in = up;
  out[kRElbowFlex] = 65;
  in[kRElbowFlex] = 120;
  std::vector<std::pair<double, Angles>> keys = {{0, stand}, {16, up}};
  for (int i = 0; i < 3; ++i) {
    keys.emplace_back(22 + 12 * i, out);
    keys.emplace_back(28 + 12 * i, in);
  }
  keys.emplace_back(60, up);
  keys.emplace_back(74, stand);
  return FromKeyPoses(keys, 75);
}

}  // namespace

std::vector<std::string> BuiltinMotionNames() { return {"walk", "shelf", "wave"}; }

MotionClip BuiltinMotion(std::string_view name) {
  if (name == "walk") return Walk();
  if (name == "shelf") return Shelf();
  if (name == "wave") return Wave();
  throw InputError(
      "builtin:" + std::string(name),
      "--motion",
      "unknown built-in motion (expected builtin:walk, builtin:shelf or builtin:wave)");
}

}  // namespace vmocap
