// Skeleton matching for BVH import: joint names reduced to side and part word, and the search of
// the hierarchy for the joints that carry the 16-part model's landmarks.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>

#include "vmocap/bvh/skeleton_match_internal.h"
#include "vmocap/core/error.h"

namespace vmocap {
namespace {

using Side = SkeletonMatcher::Side;
using NameParts = SkeletonMatcher::NameParts;

// Our model's chest landmark sits this fraction of the way from the pelvis to the neck base
// (BodyDimensions::ForHeight: waist / (waist + chest) = 0.130 / 0.288).
constexpr double kChestFraction = 0.130 / 0.288;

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

}  // namespace

SkeletonMatcher::SkeletonMatcher(const BvhFile& file,
                                 const BvhWorldPose& rest,
                                 std::string file_name)
    : file_(file), rest_(rest), file_name_(std::move(file_name)) {
  for (const BvhJoint& joint : file.joints) names_.push_back(SplitName(joint.name));
  // Each joint's visit interval in a depth-first walk: IsAncestor in constant time, so that the
  // searches stay linear in the joints however deep the hierarchy (no recursion either).
  const int n = static_cast<int>(file.joints.size());
  std::vector<std::vector<int>> children(n);
  for (int j = 0; j < n; ++j) {
    if (file.joints[j].parent >= 0) children[file.joints[j].parent].push_back(j);
  }
  enter_.assign(n, 0);
  leave_.assign(n, 0);
  int clock = 0;
  std::vector<std::pair<int, size_t>> stack;  // joint, next child to visit
  for (int root = 0; root < n; ++root) {
    if (file.joints[root].parent >= 0) continue;
    stack.push_back({root, 0});
    enter_[root] = clock++;
    while (!stack.empty()) {
      auto& [joint, next] = stack.back();
      if (next < children[joint].size()) {
        const int child = children[joint][next++];
        enter_[child] = clock++;
        stack.push_back({child, 0});
      } else {
        leave_[joint] = clock++;
        stack.pop_back();
      }
    }
  }
}

SkeletonMap SkeletonMatcher::Match() const {
  SkeletonMap map;
  map.hips = FirstMatch(-1, Side::kNone, kHipsWords);
  if (map.hips < 0) map.hips = 0;  // the ROOT
  for (int s = 0; s < 2; ++s) {
    const Side side = s == 0 ? Side::kLeft : Side::kRight;
    const std::string side_name = s == 0 ? "left" : "right";
    SkeletonMap::Limb& leg = map.leg[s];
    leg.top = Require(FirstMatch(-1, side, kThighWords), side_name + " hip (UpLeg, Thigh or Hip)");
    leg.middle =
        Require(FirstMatch(leg.top, side, kKneeWords),
                side_name + " knee (Leg, Knee or Shin) below '" + file_.joints[leg.top].name + "'");
    leg.bottom =
        Require(FirstMatch(leg.middle, side, kAnkleWords),
                side_name + " ankle (Foot or Ankle) below '" + file_.joints[leg.middle].name + "'");
    leg.tip = Require(FarthestLeaf(leg.bottom),
                      "a toe joint or End Site below '" + file_.joints[leg.bottom].name + "'");
    SkeletonMap::Limb& arm = map.arm[s];
    arm.top = FirstMatch(-1, side, kUpperArmWords);
    if (arm.top < 0) arm.top = FirstMatch(-1, side, kShoulderWords);
    Require(arm.top, side_name + " shoulder (Arm, UpperArm or Shoulder)");
    arm.middle =
        Require(FirstMatch(arm.top, side, kElbowWords),
                side_name + " elbow (ForeArm or Elbow) below '" + file_.joints[arm.top].name + "'");
    arm.bottom =
        Require(FirstMatch(arm.middle, side, kWristWords),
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

int SkeletonMatcher::FrameJoint(int start, int target) const {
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

bool SkeletonMatcher::IsAncestor(int ancestor, int joint) const {
  return joint >= 0 && enter_[ancestor] <= enter_[joint] && leave_[joint] <= leave_[ancestor];
}

bool SkeletonMatcher::Coincident(int a, int b) const {
  return (rest_.position[a] - rest_.position[b]).norm() <= 1e-9 * (1 + rest_.position[a].norm());
}

int SkeletonMatcher::FirstMatch(int ancestor,
                                Side side,
                                const std::vector<std::string>& words) const {
  for (size_t j = 0; j < file_.joints.size(); ++j) {
    const int i = static_cast<int>(j);
    if (file_.joints[j].end_site || i == ancestor) continue;
    if (ancestor >= 0 && !IsAncestor(ancestor, i)) continue;
    if (names_[j].side == side && Contains(words, names_[j].word)) return i;
  }
  return -1;
}

int SkeletonMatcher::FarthestLeaf(int joint) const {
  int best = -1;
  double best_distance = 0;
  for (size_t j = 0; j < file_.joints.size(); ++j) {
    const int i = static_cast<int>(j);
    if (leave_[j] != enter_[j] + 1 || i == joint || !IsAncestor(joint, i)) continue;
    const double distance = (rest_.position[j] - rest_.position[joint]).norm();
    if (distance > best_distance) {
      best_distance = distance;
      best = i;
    }
  }
  return best;
}

int SkeletonMatcher::Require(int joint, const std::string& expected) const {
  if (joint < 0) Fail(expected);
  return joint;
}

void SkeletonMatcher::Fail(const std::string& expected) const {
  throw InputError(file_name_,
                   "HIERARCHY",
                   "no joint found for " + expected +
                       "; expected a human skeleton "
                       "with CMU, MotionBuilder, Mixamo or FAIR style joint names");
}

}  // namespace vmocap
