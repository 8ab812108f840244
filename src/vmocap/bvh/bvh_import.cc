// BVH import: a BVH file of a human onto the 16-part body model, as a MotionClip in the scene
// frame.
#include "vmocap/bvh/bvh_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "vmocap/bvh/bvh_file.h"
#include "vmocap/bvh/skeleton_match_internal.h"
#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// ---------------------------------------------------------------------------------------------------------
// Units and axes.

struct UnitChoice {
  const char* name;
  double metres_per_unit;
};

// The known unit conventions of BVH files. "cmu": the CMU database's ASF length unit, 1/0.45 inch.
constexpr UnitChoice kUnits[] = {{"m", 1.0},
                                 {"cm", 0.01},
                                 {"mm", 0.001},
                                 {"inch", 0.0254},
                                 {"foot", 0.3048},
                                 {"cmu", 0.0254 / 0.45}};
// Persons from small children to tall adults; the unit whose height is nearest the middle wins.
constexpr double kTypicalHeightM = 1.5;
constexpr double kMinHeightM = 0.8, kMaxHeightM = 2.5;
constexpr double kFittedHeightM = 1.7;

UnitChoice ChooseUnit(double height_units) {
  UnitChoice best = kUnits[0];
  double best_error = std::numeric_limits<double>::infinity();
  for (const UnitChoice& unit : kUnits) {
    const double error = std::abs(std::log(height_units * unit.metres_per_unit / kTypicalHeightM));
    if (error < best_error) {
      best_error = error;
      best = unit;
    }
  }
  const double height_m = height_units * best.metres_per_unit;
  if (height_m < kMinHeightM || height_m > kMaxHeightM)
    return {"fitted", kFittedHeightM / height_units};
  return best;
}

Eigen::Matrix3d MinimalRotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

// Returns a rotation whose columns are x and the part of y orthogonal to x (then z = x cross y).
Eigen::Matrix3d FrameFromXY(const Eigen::Vector3d& x_direction,
                            const Eigen::Vector3d& y_direction) {
  const Eigen::Vector3d x = x_direction.normalized();
  const Eigen::Vector3d y = (y_direction - y_direction.dot(x) * x).normalized();
  Eigen::Matrix3d frame;
  frame << x, y, x.cross(y);
  return frame;
}

Eigen::Matrix3d FrameFromYX(const Eigen::Vector3d& y_direction,
                            const Eigen::Vector3d& x_direction) {
  const Eigen::Vector3d y = y_direction.normalized();
  const Eigen::Vector3d x = (x_direction - x_direction.dot(y) * y).normalized();
  Eigen::Matrix3d frame;
  frame << x, y, x.cross(y);
  return frame;
}

double Mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return sum / values.size();
}

// The file's up axis, and the rotation taking it to -y (our y is down): the "levelled" frame.
struct UpAxis {
  int axis = 1;     // 0 X, 1 Y, 2 Z
  double sign = 1;  // +1 or -1
  Eigen::Matrix3d level_from_file_rotation = Eigen::Matrix3d::Identity();
};

// Up axis: the file axis nearest the mean direction from the ankles to the head top over
// the clip.
UpAxis FindUpAxis(const std::vector<BvhWorldPose>& world, const SkeletonMap& map) {
  Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
  for (const BvhWorldPose& w : world) {
    up_sum += w.position[map.head_top] -
              0.5 * (w.position[map.leg[0].bottom] + w.position[map.leg[1].bottom]);
  }
  UpAxis up;
  up_sum.cwiseAbs().maxCoeff(&up.axis);
  up.sign = up_sum[up.axis] > 0 ? 1.0 : -1.0;
  const Eigen::Vector3d file_up = up.sign * Eigen::Vector3d::Unit(up.axis);
  if (file_up.y() > 0.5) {
    up.level_from_file_rotation =
        Eigen::Vector3d(1, -1, -1).asDiagonal();  // Y up: 180 degrees about x
  } else {
    up.level_from_file_rotation = MinimalRotation(file_up, -Eigen::Vector3d::UnitY());
  }
  return up;
}

// Unit: from the rest pose's height along its own head-to-ankles direction.
UnitChoice FindUnit(const BvhWorldPose& rest, const SkeletonMap& map, const std::string& name) {
  const Eigen::Vector3d rest_ankles =
      0.5 * (rest.position[map.leg[0].bottom] + rest.position[map.leg[1].bottom]);
  const Eigen::Vector3d rest_up = (rest.position[map.head_top] - rest_ankles).normalized();
  double lowest = std::numeric_limits<double>::infinity();
  for (const SkeletonMap::Limb& leg : map.leg) {
    for (int j : {leg.bottom, leg.tip}) lowest = std::min(lowest, rest.position[j].dot(rest_up));
  }
  const double height_units = rest.position[map.head_top].dot(rest_up) - lowest;
  if (!(height_units > 0)) {
    throw InputError(name,
                     "HIERARCHY",
                     "the rest pose's head top is not above its feet, expected a standing figure");
  }
  return ChooseUnit(height_units);
}

// Joint positions in the levelled frame (metres, y down, the file's heading).
struct Levelled {
  Eigen::Matrix3d level_from_file;  // metres_per_unit * UpAxis::level_from_file_rotation
  const SkeletonMap& map;

  Eigen::Vector3d operator()(const BvhWorldPose& w, int joint) const {
    return level_from_file * w.position[joint];
  }
  Eigen::Vector3d Pelvis(const BvhWorldPose& w) const {
    return 0.5 * ((*this)(w, map.leg[0].top) + (*this)(w, map.leg[1].top));
  }
  Eigen::Vector3d ShoulderMid(const BvhWorldPose& w) const {
    return 0.5 * ((*this)(w, map.arm[0].top) + (*this)(w, map.arm[1].top));
  }
};

// Dimensions: joint distances averaged over the frames; the foot split by the rest pose;
// the part radii in BodyDimensions::ForHeight proportions.
BodyDimensions MeasureDimensions(const Levelled& level,
                                 const BvhWorldPose& rest,
                                 const std::vector<BvhWorldPose>& world) {
  const SkeletonMap& map = level.map;
  const int l_hip = map.leg[0].top, r_hip = map.leg[1].top;
  BodyDimensions d;
  std::vector<double> hip_half, waist, chest, drop, shoulder_half, neck, head, upper_arm, forearm,
      hand, thigh, shin, foot;
  auto dist = [&](const BvhWorldPose& w, int a, int b) {
    return (level(w, a) - level(w, b)).norm();
  };
  for (const BvhWorldPose& w : world) {
    const Eigen::Vector3d pelvis = level.Pelvis(w);
    hip_half.push_back(0.5 * dist(w, l_hip, r_hip));
    waist.push_back((level(w, map.chest) - pelvis).norm());
    const double chest_to_neck = dist(w, map.chest, map.neck_base);
    chest.push_back(chest_to_neck);
    drop.push_back(chest_to_neck - (level.ShoulderMid(w) - level(w, map.chest)).norm());
    shoulder_half.push_back(0.5 * dist(w, map.arm[0].top, map.arm[1].top));
    neck.push_back(dist(w, map.neck_base, map.head));
    head.push_back(dist(w, map.head, map.head_top));
    for (int s = 0; s < 2; ++s) {
      upper_arm.push_back(dist(w, map.arm[s].top, map.arm[s].middle));
      forearm.push_back(dist(w, map.arm[s].middle, map.arm[s].bottom));
      hand.push_back(dist(w, map.arm[s].bottom, map.arm[s].tip));
      thigh.push_back(dist(w, map.leg[s].top, map.leg[s].middle));
      shin.push_back(dist(w, map.leg[s].middle, map.leg[s].bottom));
      foot.push_back(dist(w, map.leg[s].bottom, map.leg[s].tip));
    }
  }
  d.hip_half_width = Mean(hip_half);
  d.waist = Mean(waist);
  d.chest = Mean(chest);
  d.shoulder_drop = Mean(drop);
  d.shoulder_half_width = Mean(shoulder_half);
  d.neck = Mean(neck);
  d.head = Mean(head);
  d.upper_arm = Mean(upper_arm);
  d.forearm = Mean(forearm);
  d.hand = Mean(hand);
  d.thigh = Mean(thigh);
  d.shin = Mean(shin);
  // Split ankle-to-toe into "down along the shin" and "forward" by the rest pose's angle to the
  // shin.
  double cos_sum = 0;
  for (const SkeletonMap::Limb& leg : map.leg) {
    const Eigen::Vector3d shin_direction =
        (rest.position[leg.bottom] - rest.position[leg.middle]).normalized();
    cos_sum +=
        shin_direction.dot((rest.position[leg.tip] - rest.position[leg.bottom]).normalized());
  }
  const double foot_cos = std::clamp(cos_sum / 2, 0.0, 0.99);
  d.foot_drop = Mean(foot) * foot_cos;
  d.foot_length = Mean(foot) * std::sqrt(1 - foot_cos * foot_cos);
  const BodyDimensions proportions = BodyDimensions::ForHeight(d.Height());
  d.radius_start = proportions.radius_start;
  d.radius_end = proportions.radius_end;
  return d;
}

// Throws InputError naming the segment when the file's joints give one no length (position
// channels that pin every joint to one place, say) or an absurd one: the model needs each part.
void CheckDimensions(const BodyDimensions& d, const std::string& name) {
  const std::pair<const char*, double> lengths[] = {{"waist (hips to chest)", d.waist},
                                                    {"chest (chest to neck)", d.chest},
                                                    {"neck", d.neck},
                                                    {"head", d.head},
                                                    {"upper arm", d.upper_arm},
                                                    {"forearm", d.forearm},
                                                    {"hand", d.hand},
                                                    {"thigh", d.thigh},
                                                    {"shin", d.shin},
                                                    {"foot", d.foot_length}};
  for (const auto& [segment, length] : lengths) {
    if (std::isfinite(length) && length > 1e-4 && length < 10) continue;
    char shown[32];
    std::snprintf(shown, sizeof(shown), "%g", length);
    throw InputError(name,
                     "MOTION",
                     std::string("the ") + segment + " measures " + shown +
                         " m on average over the frames, expected 0.1 mm to 10 m (do the position "
                         "channels place every joint?)");
  }
}

// A part aimed from its joint at a BVH joint, twisted as the BVH joint that carries it.
struct AimedPart {
  Part part;
  int frame_joint;                          // BVH joint carrying the part's twist
  int target;                               // BVH joint at the part's end landmark
  Eigen::Vector3d rest_direction;           // the segment direction in the part's frame
  Eigen::Matrix3d level_from_part_at_rest;  // the part's frame at the BVH rest pose (A)
};

// The aimed parts (all but the Waist and the Chest) in tree order, with their frames at the
// BVH rest pose (the body frame there: x left, y down, z back).
std::vector<AimedPart> AimParts(const BodyModel& model,
                                const Levelled& level,
                                const BvhWorldPose& rest,
                                const SkeletonMatcher& matcher) {
  const SkeletonMap& map = level.map;
  const BvhWorldPose& r = rest;
  const Eigen::Vector3d rest_left = level(r, map.leg[0].top) - level(r, map.leg[1].top);
  const Eigen::Matrix3d rest_body = FrameFromYX(Eigen::Vector3d::UnitY(), rest_left);
  std::vector<AimedPart> aimed;
  auto add_aimed = [&](Part part, int start, int target) {
    AimedPart a;
    a.part = part;
    a.frame_joint = matcher.FrameJoint(start, target);
    a.target = target;
    a.rest_direction = model.end_in_part(part).normalized();
    const Eigen::Vector3d bvh_direction = (level(r, target) - level(r, start)).normalized();
    a.level_from_part_at_rest =
        MinimalRotation(rest_body * a.rest_direction, bvh_direction) * rest_body;
    aimed.push_back(a);
  };
  add_aimed(Part::kNeck, map.neck_base, map.head);
  add_aimed(Part::kHead, map.head, map.head_top);
  for (int s = 0; s < 2; ++s) {
    const int arm = s == 0 ? Index(Part::kLUpperArm) : Index(Part::kRUpperArm);
    const int leg = s == 0 ? Index(Part::kLThigh) : Index(Part::kRThigh);
    const SkeletonMap::Limb& a = map.arm[s];
    const SkeletonMap::Limb& l = map.leg[s];
    add_aimed(PartAt(arm), a.top, a.middle);
    add_aimed(PartAt(arm + 1), a.middle, a.bottom);
    add_aimed(PartAt(arm + 2), a.bottom, a.tip);
    add_aimed(PartAt(leg), l.top, l.middle);
    add_aimed(PartAt(leg + 1), l.middle, l.bottom);
    add_aimed(PartAt(leg + 2), l.bottom, l.tip);
  }
  return aimed;
}

// The rigid trunk of one frame. The Waist: x along the hip line; its twist about that line chosen
// so that the rigid chest reaches both shoulders best (the BVH bends its spine at two to four
// joints, our model at the chest landmark only), staying near the BVH chest joint. The Chest: aimed
// at the shoulder midpoint, x along the shoulder line.
class TrunkFit {
 public:
  TrunkFit(const BodyModel& model, const Levelled& level)
      : model_(model),
        level_(level),
        shoulder_in_chest_(model.dimensions().shoulder_half_width,
                           -model.dimensions().chest + model.dimensions().shoulder_drop,
                           0) {}

  // Returns the Waist frame (level_from_part) of frame `w` whose pelvis is at `pelvis`.
  Eigen::Matrix3d Waist(const BvhWorldPose& w, const Eigen::Vector3d& pelvis) const {
    const SkeletonMap& map = level_.map;
    const Eigen::Matrix3d waist_at_chest_joint = FrameFromXY(
        level_(w, map.leg[0].top) - level_(w, map.leg[1].top), pelvis - level_(w, map.chest));
    auto twisted = [&](double angle) -> Eigen::Matrix3d {
      return Eigen::AngleAxisd(angle, waist_at_chest_joint.col(0)).toRotationMatrix() *
             waist_at_chest_joint;
    };
    // Coarse-to-fine search of the twist within +-40 degrees (the cost is smooth and unimodal
    // there).
    double best_angle = 0, step = 2.0 * std::numbers::pi / 180;
    double best_cost = WaistCost(w, pelvis, twisted(0));
    for (double span = 40.0 * std::numbers::pi / 180; step > 1e-7; span = 2 * step, step /= 8) {
      const double centre = best_angle;
      for (double a = centre - span; a <= centre + span + 1e-12; a += step) {
        const double cost = WaistCost(w, pelvis, twisted(a));
        if (cost < best_cost) {
          best_cost = cost;
          best_angle = a;
        }
      }
    }
    return twisted(best_angle);
  }

  // Returns the Chest frame (level_from_part) of frame `w` whose chest joint is at `chest_origin`.
  Eigen::Matrix3d Chest(const BvhWorldPose& w, const Eigen::Vector3d& chest_origin) const {
    const SkeletonMap& map = level_.map;
    return FrameFromYX(chest_origin - level_.ShoulderMid(w),
                       level_(w, map.arm[0].top) - level_(w, map.arm[1].top));
  }

 private:
  // Squared shoulder error of a waist frame, plus a pull (weight kChestPull) towards the BVH chest
  // joint.
  double WaistCost(const BvhWorldPose& w,
                   const Eigen::Vector3d& pelvis,
                   const Eigen::Matrix3d& waist) const {
    constexpr double kChestPull = 0.05;
    const SkeletonMap& map = level_.map;
    const Eigen::Vector3d chest_origin = pelvis + waist * model_.joint_in_parent(Part::kChest);
    const Eigen::Matrix3d chest = Chest(w, chest_origin);
    const Eigen::Vector3d mirror(-1, 1, 1);
    return (chest_origin + chest * shoulder_in_chest_ - level_(w, map.arm[0].top)).squaredNorm() +
           (chest_origin + chest * shoulder_in_chest_.cwiseProduct(mirror) -
            level_(w, map.arm[1].top))
               .squaredNorm() +
           kChestPull * (chest_origin - level_(w, map.chest)).squaredNorm();
  }

  const BodyModel& model_;
  const Levelled& level_;
  const Eigen::Vector3d shoulder_in_chest_;
};

// Poses in the levelled frame: the trunk by TrunkFit, then every aimed part from its actual
// joint at its BVH end landmark, twisted as the BVH joint that carries it.
std::vector<BodyPose> FitPoses(const BodyModel& model,
                               const Levelled& level,
                               const Eigen::Matrix3d& level_from_file_rotation,
                               const std::vector<BvhWorldPose>& world,
                               const std::vector<AimedPart>& aimed) {
  const TrunkFit trunk(model, level);
  std::vector<BodyPose> poses(world.size());
  for (size_t f = 0; f < world.size(); ++f) {
    const BvhWorldPose& w = world[f];
    std::array<Eigen::Matrix3d, kNumParts> level_from_part;
    const Eigen::Vector3d pelvis = level.Pelvis(w);
    level_from_part[Index(Part::kWaist)] = trunk.Waist(w, pelvis);
    const Eigen::Vector3d chest_origin =
        pelvis + level_from_part[0] * model.joint_in_parent(Part::kChest);
    level_from_part[Index(Part::kChest)] = trunk.Chest(w, chest_origin);
    BodyPose& pose = poses[f];
    pose.root_position = pelvis;
    pose.rotation[Index(Part::kWaist)] = Eigen::Quaterniond(level_from_part[0]);
    pose.rotation[Index(Part::kChest)] =
        Eigen::Quaterniond(level_from_part[0].transpose() * level_from_part[1]);
    BodyKinematics kinematics;
    // Parts are aimed in tree order, so each part's joint position is known from its (final)
    // parents.
    for (const AimedPart& a : aimed) {
      ForwardKinematics(model, pose, &kinematics);
      const Eigen::Vector3d origin = kinematics.joint_position[Index(a.part)];
      const Eigen::Matrix3d file_rotation = w.world_from_joint[a.frame_joint];
      const Eigen::Matrix3d reference = level_from_file_rotation * file_rotation *
                                        level_from_file_rotation.transpose() *
                                        a.level_from_part_at_rest;
      const Eigen::Vector3d target_direction = level(w, a.target) - origin;
      const Eigen::Matrix3d part =
          MinimalRotation(reference * a.rest_direction, target_direction) * reference;
      level_from_part[Index(a.part)] = part;
      const Eigen::Matrix3d& parent = level_from_part[Index(*ParentOf(a.part))];
      pose.rotation[Index(a.part)] = Eigen::Quaterniond(parent.transpose() * part).normalized();
    }
  }
  return poses;
}

// The scene placement: the subject faces -z at frame 0, pelvis above the origin, lowest
// ankle/toe on y = 0.
Eigen::Isometry3d SceneFromLevel(const BodyModel& model, const std::vector<BodyPose>& poses) {
  BodyKinematics kinematics;
  ForwardKinematics(model, poses[0], &kinematics);
  const Eigen::Vector3d left0 = kinematics.camera_from_part[0].col(0);
  const double heading = std::atan2(left0.z(), left0.x());  // rotate left0 onto +x about y
  Eigen::Isometry3d scene_from_level = Eigen::Isometry3d::Identity();
  scene_from_level.linear() =
      Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d pelvis0 = scene_from_level * poses[0].root_position;
  double floor_y = -std::numeric_limits<double>::infinity();
  for (const BodyPose& pose : poses) {
    ForwardKinematics(model, TransformPose(scene_from_level, pose), &kinematics);
    const Landmarks3d landmarks = LandmarkPositions(model, kinematics);
    for (Landmark l : {Landmark::kLAnkle, Landmark::kRAnkle, Landmark::kLToe, Landmark::kRToe}) {
      floor_y = std::max(floor_y, landmarks[Index(l)].y());
    }
  }
  scene_from_level.pretranslate(Eigen::Vector3d(-pelvis0.x(), -floor_y, -pelvis0.z()));
  return scene_from_level;
}

// The report of how the file was read.
BvhImportInfo DescribeImport(const BvhFile& file,
                             const SkeletonMap& map,
                             const UnitChoice& unit,
                             const UpAxis& up,
                             const Eigen::Isometry3d& scene_from_level) {
  BvhImportInfo info;
  info.unit = unit.name;
  info.metres_per_unit = unit.metres_per_unit;
  info.up_axis = static_cast<char>('X' + up.axis);
  info.up_axis_sign = up.sign > 0 ? '+' : '-';
  info.scene_from_file = scene_from_level;
  info.scene_from_file.linear() = scene_from_level.linear() * up.level_from_file_rotation;
  auto joint_name = [&](int j) { return file.joints[j].name; };
  auto& names = info.landmark_joint;
  names[Index(Landmark::kHeadTop)] = joint_name(map.head_top);
  names[Index(Landmark::kNeck)] = joint_name(map.neck_base);
  names[Index(Landmark::kChest)] = joint_name(map.chest);
  names[Index(Landmark::kPelvis)] = joint_name(map.leg[0].top) + "+" + joint_name(map.leg[1].top);
  for (int s = 0; s < 2; ++s) {
    const int o = s == 0 ? 0 : Index(Landmark::kRShoulder) - Index(Landmark::kLShoulder);
    names[Index(Landmark::kLShoulder) + o] = joint_name(map.arm[s].top);
    names[Index(Landmark::kLElbow) + o] = joint_name(map.arm[s].middle);
    names[Index(Landmark::kLWrist) + o] = joint_name(map.arm[s].bottom);
    names[Index(Landmark::kLHandTip) + o] = joint_name(map.arm[s].tip);
    names[Index(Landmark::kLHip) + o] = joint_name(map.leg[s].top);
    names[Index(Landmark::kLKnee) + o] = joint_name(map.leg[s].middle);
    names[Index(Landmark::kLAnkle) + o] = joint_name(map.leg[s].bottom);
    names[Index(Landmark::kLToe) + o] = joint_name(map.leg[s].tip);
  }
  return info;
}

}  // namespace

// The steps: match the skeleton (skeleton_match_internal.h), FindUpAxis, FindUnit,
// MeasureDimensions, AimParts, FitPoses in the levelled frame, then SceneFromLevel places the clip.
MotionClip ImportBvh(const std::filesystem::path& path, BvhImportInfo* info) {
  const std::string name = path.string();
  const BvhFile file = ReadBvhFile(path);
  const int num_frames = file.num_frames();
  if (num_frames == 0) throw InputError(name, "MOTION", "no frames, expected at least one");

  BvhWorldPose rest;
  BvhForwardKinematics(file, -1, &rest);
  const SkeletonMatcher matcher(file, rest, name);
  const SkeletonMap map = matcher.Match();
  std::vector<BvhWorldPose> world(num_frames);
  for (int f = 0; f < num_frames; ++f) BvhForwardKinematics(file, f, &world[f]);

  const UpAxis up = FindUpAxis(world, map);
  const UnitChoice unit = FindUnit(rest, map, name);
  const Levelled level{unit.metres_per_unit * up.level_from_file_rotation, map};
  const BodyDimensions d = MeasureDimensions(level, rest, world);
  CheckDimensions(d, name);
  const BodyModel model(d);
  const std::vector<AimedPart> aimed = AimParts(model, level, rest, matcher);
  const std::vector<BodyPose> poses =
      FitPoses(model, level, up.level_from_file_rotation, world, aimed);
  const Eigen::Isometry3d scene_from_level = SceneFromLevel(model, poses);

  MotionClip clip;
  clip.dimensions = d;
  clip.fps = 1.0 / file.frame_time_s;
  clip.poses.reserve(num_frames);
  for (const BodyPose& pose : poses) clip.poses.push_back(TransformPose(scene_from_level, pose));
  if (info) *info = DescribeImport(file, map, unit, up, scene_from_level);
  return clip;
}

}  // namespace vmocap
