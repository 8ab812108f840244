#include "vmocap/bvh/bvh_import.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <optional>

#include "vmocap/bvh/bvh_file.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kCentimetresPerMetre = 100.0;
// Our model's chest landmark sits this fraction of the way from the pelvis to the neck base
// (BodyDimensions::ForHeight: waist / (waist + chest) = 0.130 / 0.288).
constexpr double kChestFraction = 0.130 / 0.288;

// ---------------------------------------------------------------------------------------------------------
// Joint names.

enum class Side { kNone, kLeft, kRight };

// A joint name reduced to its side and its part word: lower case, namespace ("mixamorig:") and
// separators removed, "Left"/"L"/"_l" prefixes or suffixes taken off.
struct NameParts {
  Side side = Side::kNone;
  std::string word;
};

const std::vector<std::string> kThighWords = {"upleg", "upperleg", "thigh", "hip", "femur", "uleg"};
const std::vector<std::string> kKneeWords = {
    "leg", "knee", "shin", "calf", "lowerleg", "lowleg", "tibia"};
const std::vector<std::string> kAnkleWords = {"foot", "ankle"};
const std::vector<std::string> kUpperArmWords = {"arm", "upperarm", "uparm", "humerus"};
const std::vector<std::string> kShoulderWords = {
    "shoulder"};  // the upper arm where no "arm" joint exists
const std::vector<std::string> kElbowWords = {"forearm", "elbow", "lowerarm", "lowarm"};
const std::vector<std::string> kWristWords = {"hand", "wrist"};
const std::vector<std::string> kHipsWords = {"hips", "hip", "pelvis"};
const std::vector<std::string> kHeadWords = {"head"};

bool IsSeparator(char c) { return c == '_' || c == '.' || c == '-' || c == ' '; }

std::string StripSeparators(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (!IsSeparator(c)) out += c;
  }
  return out;
}

bool Contains(const std::vector<std::string>& words, const std::string& word) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

bool IsLimbWord(const std::string& word) {
  for (const auto* list : {&kThighWords,
                           &kKneeWords,
                           &kAnkleWords,
                           &kUpperArmWords,
                           &kShoulderWords,
                           &kElbowWords,
                           &kWristWords}) {
    if (Contains(*list, word)) return true;
  }
  return false;
}

NameParts SplitName(const std::string& name) {
  std::string s =
      name.substr(name.find_last_of(':') == std::string::npos ? 0 : name.find_last_of(':') + 1);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  NameParts parts;
  auto take = [&](Side side, const std::string& rest) {
    parts.side = side;
    parts.word = StripSeparators(rest);
  };
  auto starts = [&](const std::string& p) { return s.rfind(p, 0) == 0; };
  auto ends = [&](const std::string& p) {
    return s.size() > p.size() && s.compare(s.size() - p.size(), p.size(), p) == 0;
  };
  if (starts("left")) {
    take(Side::kLeft, s.substr(4));
  } else if (starts("right")) {
    take(Side::kRight, s.substr(5));
  } else if (s.size() > 2 && (s[0] == 'l' || s[0] == 'r') && IsSeparator(s[1])) {
    take(s[0] == 'l' ? Side::kLeft : Side::kRight, s.substr(2));
  } else if (ends("left") || ends("right")) {
    const bool left = ends("left");
    take(left ? Side::kLeft : Side::kRight, s.substr(0, s.size() - (left ? 4 : 5)));
  } else if (s.size() > 2 && (s[s.size() - 1] == 'l' || s[s.size() - 1] == 'r') &&
             IsSeparator(s[s.size() - 2])) {
    take(s.back() == 'l' ? Side::kLeft : Side::kRight, s.substr(0, s.size() - 2));
  } else if (s.size() > 1 && (s[0] == 'l' || s[0] == 'r') &&
             IsLimbWord(StripSeparators(s.substr(1)))) {
    take(s[0] == 'l' ? Side::kLeft : Side::kRight,
         s.substr(1));  // "LHip", "rhand", not "lowerback"
  } else {
    take(Side::kNone, s);
  }
  return parts;
}

// The BVH joints that carry our landmarks, found by name patterns.
struct SkeletonMap {
  struct Limb {
    int top = -1, middle = -1, bottom = -1,
        tip = -1;  // hip/knee/ankle/toe tip, shoulder/elbow/wrist/hand tip
  };
  int hips = -1, chest = -1, neck_base = -1, head = -1, head_top = -1;
  std::array<Limb, 2> leg, arm;  // [0] left, [1] right
};

class SkeletonMatcher {
 public:
  SkeletonMatcher(const BvhFile& file, const BvhWorldPose& rest, std::string file_name)
      : file_(file), rest_(rest), file_name_(std::move(file_name)) {
    for (const BvhJoint& joint : file.joints) names_.push_back(SplitName(joint.name));
  }

  SkeletonMap Match() const {
    SkeletonMap map;
    map.hips = FirstMatch(-1, Side::kNone, kHipsWords);
    if (map.hips < 0) map.hips = 0;  // the ROOT
    for (int s = 0; s < 2; ++s) {
      const Side side = s == 0 ? Side::kLeft : Side::kRight;
      const std::string side_name = s == 0 ? "left" : "right";
      SkeletonMap::Limb& leg = map.leg[s];
      leg.top =
          Require(FirstMatch(-1, side, kThighWords), side_name + " hip (UpLeg, Thigh or Hip)");
      leg.middle = Require(
          FirstMatch(leg.top, side, kKneeWords),
          side_name + " knee (Leg, Knee or Shin) below '" + file_.joints[leg.top].name + "'");
      leg.bottom = Require(
          FirstMatch(leg.middle, side, kAnkleWords),
          side_name + " ankle (Foot or Ankle) below '" + file_.joints[leg.middle].name + "'");
      leg.tip = Require(FarthestLeaf(leg.bottom),
                        "a toe joint or End Site below '" + file_.joints[leg.bottom].name + "'");
      SkeletonMap::Limb& arm = map.arm[s];
      arm.top = FirstMatch(-1, side, kUpperArmWords);
      if (arm.top < 0) arm.top = FirstMatch(-1, side, kShoulderWords);
      Require(arm.top, side_name + " shoulder (Arm, UpperArm or Shoulder)");
      arm.middle = Require(
          FirstMatch(arm.top, side, kElbowWords),
          side_name + " elbow (ForeArm or Elbow) below '" + file_.joints[arm.top].name + "'");
      arm.bottom = Require(
          FirstMatch(arm.middle, side, kWristWords),
          side_name + " wrist (Hand or Wrist) below '" + file_.joints[arm.middle].name + "'");
      arm.tip = Require(FarthestLeaf(arm.bottom),
                        "a finger joint or End Site below '" + file_.joints[arm.bottom].name + "'");
    }
    map.head = Require(FirstMatch(-1, Side::kNone, kHeadWords), "a Head joint");
    map.head_top =
        Require(FarthestLeaf(map.head), "an End Site or joint above 'Head' (the head top)");
    // The neck base: the nearest ancestor of the head that is not at the head's own position.
    for (int j = file_.joints[map.head].parent; j >= 0; j = file_.joints[j].parent) {
      if (!Coincident(j, map.head)) {
        map.neck_base = j;
        break;
      }
    }
    if (map.neck_base < 0 || !IsAncestor(map.hips, map.neck_base) || map.neck_base == map.hips) {
      Fail("a neck joint between '" + file_.joints[map.hips].name + "' and 'Head'");
    }
    // The chest: the spine joint nearest our model's chest fraction of the way from pelvis to neck
    // base.
    const Eigen::Vector3d pelvis =
        0.5 * (rest_.position[map.leg[0].top] + rest_.position[map.leg[1].top]);
    const Eigen::Vector3d spine = rest_.position[map.neck_base] - pelvis;
    double best = std::numeric_limits<double>::infinity();
    for (int j = file_.joints[map.neck_base].parent; j >= 0 && j != map.hips;
         j = file_.joints[j].parent) {
      const double fraction = (rest_.position[j] - pelvis).dot(spine) / spine.squaredNorm();
      if (std::abs(fraction - kChestFraction) < best) {
        best = std::abs(fraction - kChestFraction);
        map.chest = j;
      }
    }
    if (map.chest < 0) {
      Fail("a spine joint between '" + file_.joints[map.hips].name + "' and '" +
           file_.joints[map.neck_base].name + "'");
    }
    return map;
  }

  // Returns the joint whose frame carries the segment from `start` towards `target`: the deepest
  // joint on that path still at `start`'s position (CMU's zero-length "lhand" below "LeftWrist",
  // for example).
  int FrameJoint(int start, int target) const {
    std::vector<int> path;  // target up to (excluding) start
    for (int j = target; j >= 0 && j != start; j = file_.joints[j].parent) path.push_back(j);
    int frame = start;
    for (auto it = path.rbegin();
         it != path.rend() && Coincident(*it, start) && !file_.joints[*it].end_site;
         ++it) {
      frame = *it;
    }
    return frame;
  }

 private:
  bool IsAncestor(int ancestor, int joint) const {
    for (int j = joint; j >= 0; j = file_.joints[j].parent) {
      if (j == ancestor) return true;
    }
    return false;
  }
  bool Coincident(int a, int b) const {
    return (rest_.position[a] - rest_.position[b]).norm() <= 1e-9 * (1 + rest_.position[a].norm());
  }
  // Returns the first joint in file order (below `ancestor` when >= 0) with `side` and a word in
  // `words`.
  int FirstMatch(int ancestor, Side side, const std::vector<std::string>& words) const {
    for (size_t j = 0; j < file_.joints.size(); ++j) {
      const int i = static_cast<int>(j);
      if (file_.joints[j].end_site || i == ancestor) continue;
      if (ancestor >= 0 && !IsAncestor(ancestor, i)) continue;
      if (names_[j].side == side && Contains(words, names_[j].word)) return i;
    }
    return -1;
  }
  // Returns the leaf (End Site or childless joint) below `joint` farthest from it at rest, or -1.
  int FarthestLeaf(int joint) const {
    std::vector<bool> has_child(file_.joints.size(), false);
    for (const BvhJoint& j : file_.joints) {
      if (j.parent >= 0) has_child[j.parent] = true;
    }
    int best = -1;
    double best_distance = 0;
    for (size_t j = 0; j < file_.joints.size(); ++j) {
      const int i = static_cast<int>(j);
      if (has_child[j] || i == joint || !IsAncestor(joint, i)) continue;
      const double distance = (rest_.position[j] - rest_.position[joint]).norm();
      if (distance > best_distance) {
        best_distance = distance;
        best = i;
      }
    }
    return best;
  }
  int Require(int joint, const std::string& expected) const {
    if (joint < 0) Fail(expected);
    return joint;
  }
  [[noreturn]] void Fail(const std::string& expected) const {
    throw InputError(file_name_,
                     "HIERARCHY",
                     "no joint found for " + expected +
                         "; expected a human skeleton "
                         "with CMU, MotionBuilder, Mixamo or FAIR style joint names");
  }

  const BvhFile& file_;
  const BvhWorldPose& rest_;
  std::string file_name_;
  std::vector<NameParts> names_;
};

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

// An aimed part: its segment direction and the BVH joint whose rotation gives its twist.
struct AimedPart {
  Part part;
  int frame_joint;                          // BVH joint carrying the part's twist
  int target;                               // BVH joint at the part's end landmark
  Eigen::Vector3d rest_direction;           // the segment direction in the part's frame
  Eigen::Matrix3d level_from_part_at_rest;  // the part's frame at the BVH rest pose (A)
};

double Mean(const std::vector<double>& values) {
  double sum = 0;
  for (double v : values) sum += v;
  return sum / values.size();
}

}  // namespace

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

  // Up axis: the file axis nearest the mean direction from the ankles to the head top over the
  // clip.
  Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
  for (const BvhWorldPose& w : world) {
    up_sum += w.position[map.head_top] -
              0.5 * (w.position[map.leg[0].bottom] + w.position[map.leg[1].bottom]);
  }
  int up_axis = 0;
  up_sum.cwiseAbs().maxCoeff(&up_axis);
  const double up_sign = up_sum[up_axis] > 0 ? 1.0 : -1.0;
  // level_from_file: a rotation taking the file's up axis to -y (our y is down).
  const Eigen::Vector3d file_up = up_sign * Eigen::Vector3d::Unit(up_axis);
  Eigen::Matrix3d level_from_file_rotation;
  if (file_up.y() > 0.5) {
    level_from_file_rotation =
        Eigen::Vector3d(1, -1, -1).asDiagonal();  // Y up: 180 degrees about x
  } else {
    level_from_file_rotation = MinimalRotation(file_up, -Eigen::Vector3d::UnitY());
  }

  // Unit: from the rest pose's height along its own head-to-ankles direction.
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
  const UnitChoice unit = ChooseUnit(height_units);
  const Eigen::Matrix3d level_from_file = unit.metres_per_unit * level_from_file_rotation;

  // Landmark joints in the levelled frame (metres, y down).
  const int l_hip = map.leg[0].top, r_hip = map.leg[1].top;
  auto level = [&](const BvhWorldPose& w, int joint) -> Eigen::Vector3d {
    return level_from_file * w.position[joint];
  };
  auto shoulder_mid = [&](const BvhWorldPose& w) -> Eigen::Vector3d {
    return 0.5 * (level(w, map.arm[0].top) + level(w, map.arm[1].top));
  };

  // Dimensions: joint distances averaged over the frames.
  BodyDimensions d;
  {
    std::vector<double> hip_half, waist, chest, drop, shoulder_half, neck, head, upper_arm, forearm,
        hand, thigh, shin, foot;
    auto dist = [&](const BvhWorldPose& w, int a, int b) {
      return (level(w, a) - level(w, b)).norm();
    };
    for (const BvhWorldPose& w : world) {
      const Eigen::Vector3d pelvis = 0.5 * (level(w, l_hip) + level(w, r_hip));
      hip_half.push_back(0.5 * dist(w, l_hip, r_hip));
      waist.push_back((level(w, map.chest) - pelvis).norm());
      const double chest_to_neck = dist(w, map.chest, map.neck_base);
      chest.push_back(chest_to_neck);
      drop.push_back(chest_to_neck - (shoulder_mid(w) - level(w, map.chest)).norm());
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
  }
  const BodyModel model(d);

  // The body frame at the BVH rest pose (x left, y down, z back) and each aimed part's frame there
  // (A).
  const BvhWorldPose& r = rest;
  const Eigen::Vector3d rest_left = level(r, l_hip) - level(r, r_hip);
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

  // Poses in the levelled frame. The Waist: x along the hip line; its twist about that line chosen
  // so that the rigid chest reaches both shoulders best (the BVH bends its spine at two to four
  // joints, our model at the chest landmark only), staying near the BVH chest joint. The Chest:
  // aimed at the shoulder midpoint, x along the shoulder line. Every other part is aimed from its
  // actual joint at its BVH end landmark, twisted as the BVH joint that carries it.
  const Eigen::Vector3d shoulder_in_chest(
      model.dimensions().shoulder_half_width, -d.chest + d.shoulder_drop, 0);
  auto chest_frame = [&](const BvhWorldPose& w, const Eigen::Vector3d& chest_origin) {
    return FrameFromYX(chest_origin - shoulder_mid(w),
                       level(w, map.arm[0].top) - level(w, map.arm[1].top));
  };
  // Squared shoulder error of a waist frame, plus a pull (weight kChestPull) towards the BVH chest
  // joint.
  constexpr double kChestPull = 0.05;
  auto waist_cost =
      [&](const BvhWorldPose& w, const Eigen::Vector3d& pelvis, const Eigen::Matrix3d& waist) {
        const Eigen::Vector3d chest_origin = pelvis + waist * model.joint_in_parent(Part::kChest);
        const Eigen::Matrix3d chest = chest_frame(w, chest_origin);
        const Eigen::Vector3d mirror(-1, 1, 1);
        return (chest_origin + chest * shoulder_in_chest - level(w, map.arm[0].top)).squaredNorm() +
               (chest_origin + chest * shoulder_in_chest.cwiseProduct(mirror) -
                level(w, map.arm[1].top))
                   .squaredNorm() +
               kChestPull * (chest_origin - level(w, map.chest)).squaredNorm();
      };
  std::vector<BodyPose> poses(num_frames);
  for (int f = 0; f < num_frames; ++f) {
    const BvhWorldPose& w = world[f];
    std::array<Eigen::Matrix3d, kNumParts> level_from_part;
    const Eigen::Vector3d pelvis = 0.5 * (level(w, l_hip) + level(w, r_hip));
    const Eigen::Matrix3d waist_at_chest_joint =
        FrameFromXY(level(w, l_hip) - level(w, r_hip), pelvis - level(w, map.chest));
    auto twisted = [&](double angle) -> Eigen::Matrix3d {
      return Eigen::AngleAxisd(angle, waist_at_chest_joint.col(0)).toRotationMatrix() *
             waist_at_chest_joint;
    };
    // Coarse-to-fine search of the twist within +-40 degrees (the cost is smooth and unimodal
    // there).
    double best_angle = 0, step = 2.0 * M_PI / 180;
    double best_cost = waist_cost(w, pelvis, twisted(0));
    for (double span = 40.0 * M_PI / 180; step > 1e-7; span = 2 * step, step /= 8) {
      const double centre = best_angle;
      for (double a = centre - span; a <= centre + span + 1e-12; a += step) {
        const double cost = waist_cost(w, pelvis, twisted(a));
        if (cost < best_cost) {
          best_cost = cost;
          best_angle = a;
        }
      }
    }
    level_from_part[Index(Part::kWaist)] = twisted(best_angle);
    const Eigen::Vector3d chest_origin =
        pelvis + level_from_part[0] * model.joint_in_parent(Part::kChest);
    level_from_part[Index(Part::kChest)] = chest_frame(w, chest_origin);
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

  // Place the clip: the subject faces -z at frame 0, pelvis above the origin, lowest ankle/toe on y
  // = 0.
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

  MotionClip clip;
  clip.dimensions = d;
  clip.fps = 1.0 / file.frame_time_s;
  clip.poses.reserve(num_frames);
  for (const BodyPose& pose : poses) clip.poses.push_back(TransformPose(scene_from_level, pose));

  if (info) {
    info->unit = unit.name;
    info->metres_per_unit = unit.metres_per_unit;
    info->up_axis = static_cast<char>('X' + up_axis);
    info->up_axis_sign = up_sign > 0 ? '+' : '-';
    info->scene_from_file = scene_from_level;
    info->scene_from_file.linear() = scene_from_level.linear() * level_from_file_rotation;
    auto joint_name = [&](int j) { return file.joints[j].name; };
    auto& names = info->landmark_joint;
    names[Index(Landmark::kHeadTop)] = joint_name(map.head_top);
    names[Index(Landmark::kNeck)] = joint_name(map.neck_base);
    names[Index(Landmark::kChest)] = joint_name(map.chest);
    names[Index(Landmark::kPelvis)] = joint_name(l_hip) + "+" + joint_name(r_hip);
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
  }
  return clip;
}

// -----------------------------------------------------------------------------------------------------------
// Export.

namespace {

// One joint of the exported skeleton: a point fixed in one of our parts.
struct ExportJoint {
  const char* name;  // nullptr for an End Site
  Part part;
  int parent;  // index into the export table, -1 for the root
  bool end_site = false;
  Eigen::Vector3d point_in_part = Eigen::Vector3d::Zero();  // metres; zero for a part's own joint
};

// bvh_from_body: our body frame (x left, y down, z back) to BVH axes (X left, Y up, Z forward).
const Eigen::Matrix3d kBvhFromBody = Eigen::Vector3d(1, -1, -1).asDiagonal();

// Returns the T-pose rest rotation of `part`: the arms point sideways (+-x) instead of down.
Eigen::Matrix3d TPoseFromRest(Part part) {
  switch (part) {
    case Part::kLUpperArm:
    case Part::kLForearm:
    case Part::kLHand:
      return MinimalRotation(Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX());
    case Part::kRUpperArm:
    case Part::kRForearm:
    case Part::kRHand:
      return MinimalRotation(Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitX());
    default:
      return Eigen::Matrix3d::Identity();
  }
}

std::vector<ExportJoint> ExportSkeleton(const BodyModel& model) {
  std::vector<ExportJoint> joints;
  auto add = [&](const char* name,
                 Part part,
                 int parent,
                 Eigen::Vector3d point = Eigen::Vector3d::Zero()) {
    joints.push_back({name, part, parent, false, point});
    return static_cast<int>(joints.size()) - 1;
  };
  auto end_site = [&](Part part, int parent) {
    joints.push_back({nullptr, part, parent, true, model.end_in_part(part)});
  };
  const int hips = add("Hips", Part::kWaist, -1);
  const int spine = add("Spine", Part::kChest, hips);
  const int chest = add("Chest", Part::kChest, spine, 0.5 * model.end_in_part(Part::kChest));
  const int neck = add("Neck", Part::kNeck, chest);
  const int head = add("Head", Part::kHead, neck);
  end_site(Part::kHead, head);
  const struct {
    const char* names[3];
    Part first;
    int parent;
  } limbs[] = {{{"LeftArm", "LeftForeArm", "LeftHand"}, Part::kLUpperArm, chest},
               {{"RightArm", "RightForeArm", "RightHand"}, Part::kRUpperArm, chest},
               {{"LeftUpLeg", "LeftLeg", "LeftFoot"}, Part::kLThigh, hips},
               {{"RightUpLeg", "RightLeg", "RightFoot"}, Part::kRThigh, hips}};
  for (const auto& limb : limbs) {
    int parent = limb.parent;
    for (int k = 0; k < 3; ++k) parent = add(limb.names[k], PartAt(Index(limb.first) + k), parent);
    end_site(PartAt(Index(limb.first) + 2), parent);
  }
  return joints;
}

// Returns the ZXY Euler angles (radians) of R = Rz(a) Rx(b) Ry(c), each as near as possible to
// `previous` by whole turns (continuity for players and retargeters).
Eigen::Vector3d EulerZxy(const Eigen::Matrix3d& r, const Eigen::Vector3d& previous) {
  const double b = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  double a, c;
  if (std::abs(r(2, 1)) < 1 - 1e-12) {
    a = std::atan2(-r(0, 1), r(1, 1));
    c = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: only a + c (or a - c) is defined
    a = std::atan2(r(1, 0), r(0, 0));
    c = 0;
  }
  auto near = [](double angle, double reference) {
    return angle + 2 * M_PI * std::round((reference - angle) / (2 * M_PI));
  };
  return {near(a, previous[0]), b, near(c, previous[2])};
}

}  // namespace

std::string ExportBvh(const BodyModel& model,
                      const std::vector<BodyPose>& poses,
                      double fps,
                      BvhPoseFrame poses_frame) {
  VMOCAP_CHECK(std::isfinite(fps) && fps > 0) << "fps " << fps;
  const std::vector<ExportJoint> skeleton = ExportSkeleton(model);

  BvhFile file;
  file.frame_time_s = 1.0 / fps;
  for (const ExportJoint& joint : skeleton) {
    BvhJoint out;
    out.parent = joint.parent;
    out.end_site = joint.end_site;
    if (joint.parent >= 0) {
      const ExportJoint& parent = skeleton[joint.parent];
      // The joint's position in the parent's part frame, relative to the parent joint.
      const Eigen::Vector3d in_parent_part =
          (joint.part == parent.part ? joint.point_in_part : model.joint_in_parent(joint.part)) -
          parent.point_in_part;
      out.offset =
          kCentimetresPerMetre * kBvhFromBody * TPoseFromRest(parent.part) * in_parent_part;
    }
    if (!joint.end_site) {
      out.name = joint.name;
      if (joint.parent < 0) {
        out.channels = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition};
      }
      for (BvhChannel c :
           {BvhChannel::kZrotation, BvhChannel::kXrotation, BvhChannel::kYrotation}) {
        out.channels.push_back(c);
      }
      out.first_channel = file.num_channels;
      file.num_channels += static_cast<int>(out.channels.size());
    }
    file.joints.push_back(std::move(out));
  }

  // Placement: kCamera puts the lowest ankle/toe on Y = 0 and the first pelvis above the origin.
  BodyKinematics kinematics;
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  // BVH axes, metres
  if (poses_frame == BvhPoseFrame::kCamera && !poses.empty()) {
    double floor = std::numeric_limits<double>::infinity();
    for (const BodyPose& pose : poses) {
      ForwardKinematics(model, pose, &kinematics);
      const Landmarks3d landmarks = LandmarkPositions(model, kinematics);
      for (Landmark l : {Landmark::kLAnkle, Landmark::kRAnkle, Landmark::kLToe, Landmark::kRToe}) {
        floor = std::min(floor, (kBvhFromBody * landmarks[Index(l)]).y());
      }
    }
    const Eigen::Vector3d pelvis0 = kBvhFromBody * poses[0].root_position;
    shift = Eigen::Vector3d(-pelvis0.x(), -floor, -pelvis0.z());
  }

  file.values.reserve(poses.size() * file.num_channels);
  std::vector<Eigen::Vector3d> previous(skeleton.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> bvh_world_from_joint(skeleton.size());
  for (const BodyPose& pose : poses) {
    ForwardKinematics(model, pose, &kinematics);
    const Eigen::Vector3d root = kCentimetresPerMetre * (kBvhFromBody * pose.root_position + shift);
    for (size_t j = 0; j < skeleton.size(); ++j) {
      const ExportJoint& joint = skeleton[j];
      if (joint.end_site) continue;
      // BVH world_from_joint = bvh_from_body * camera_from_part * (T-pose rest)^-1 * body_from_bvh.
      const Eigen::Matrix3d& camera_from_part = kinematics.camera_from_part[Index(joint.part)];
      bvh_world_from_joint[j] = kBvhFromBody * camera_from_part *
                                TPoseFromRest(joint.part).transpose() * kBvhFromBody.transpose();
      const Eigen::Matrix3d local =
          joint.parent < 0
              ? bvh_world_from_joint[j]
              : bvh_world_from_joint[joint.parent].transpose() * bvh_world_from_joint[j];
      if (joint.parent < 0) {
        for (int a = 0; a < 3; ++a) file.values.push_back(root[a]);
      }
      previous[j] = EulerZxy(local, previous[j]);
      for (double angle : previous[j]) file.values.push_back(angle * kRadToDeg);
    }
  }
  return FormatBvh(file);
}

void WriteBvhFile(const std::filesystem::path& path,
                  const BodyModel& model,
                  const std::vector<BodyPose>& poses,
                  double fps,
                  BvhPoseFrame poses_frame) {
  WriteFileAtomically(path, ExportBvh(model, poses, fps, poses_frame));
}

}  // namespace vmocap
