// Finding the BVH joints that carry the 16-part model's landmarks, by joint-name patterns (internal
// to the bvh module: the first step of ImportBvh).
//
// A joint name is reduced to a side and a part word: lower case, the namespace ("mixamorig:") and
// the separators (_ . - space) removed, a "Left"/"Right" or "L"/"R" prefix or suffix taken off
// ("LeftUpLeg", "l_hip", "Hand_R", "LHip"). The part words are those of the CMU "3dsMax" and
// "MotionBuilder" files, FAIR / Mixamo-like names and vmocap's own export.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "vmocap/bvh/bvh_file.h"

namespace vmocap {

// The BVH joints (indices into BvhFile::joints) that carry the landmarks.
struct SkeletonMap {
  // One arm or leg. Legs: hip, knee, ankle, toe tip; arms: shoulder, elbow, wrist, hand tip. The
  // tip is an End Site or a childless joint.
  struct Limb {
    int top = -1, middle = -1, bottom = -1, tip = -1;
  };
  int hips = -1;       // the hips (or pelvis) joint, else the ROOT
  int chest = -1;      // the spine joint nearest the model's chest landmark
  int neck_base = -1;  // the head's nearest ancestor not at the head's own position
  int head = -1, head_top = -1;
  std::array<Limb, 2> leg, arm;  // [0] left, [1] right
};

// Matches the joints of `file`, whose rest pose (BvhForwardKinematics at frame -1) is `rest`. Both
// must outlive the matcher.
class SkeletonMatcher {
 public:
  SkeletonMatcher(const BvhFile& file, const BvhWorldPose& rest, std::string file_name);

  // Returns the landmark joints. Throws InputError naming `file_name`, "HIERARCHY" and the joint
  // not found (e.g. "left wrist (Hand or Wrist) below 'LeftElbow'").
  SkeletonMap Match() const;

  // Returns the joint whose frame carries the segment from `start` towards `target`: the deepest
  // joint on that path still at `start`'s position (CMU's zero-length "lhand" below "LeftWrist",
  // for example).
  int FrameJoint(int start, int target) const;

  enum class Side { kNone, kLeft, kRight };
  // A joint name reduced to its side and part word (see the file comment).
  struct NameParts {
    Side side = Side::kNone;
    std::string word;
  };

 private:
  bool IsAncestor(int ancestor, int joint) const;
  bool Coincident(int a, int b) const;
  // Returns the first joint in file order (below `ancestor` when >= 0) with `side` and a word in
  // `words`, or -1.
  int FirstMatch(int ancestor, Side side, const std::vector<std::string>& words) const;
  // Returns the leaf (End Site or childless joint) below `joint` farthest from it at rest, or -1.
  int FarthestLeaf(int joint) const;
  int Require(int joint, const std::string& expected) const;
  [[noreturn]] void Fail(const std::string& expected) const;

  const BvhFile& file_;
  const BvhWorldPose& rest_;
  std::string file_name_;
  std::vector<NameParts> names_;
  // Depth-first visit times: `a` is an ancestor of (or is) `j` when j's interval lies in a's.
  std::vector<int> enter_, leave_;
};

}  // namespace vmocap
