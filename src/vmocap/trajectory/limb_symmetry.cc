// Left/right limb symmetry: twins, mirrored rotations, the limbs that copy their unseen twin.
#include "vmocap/trajectory/limb_symmetry.h"

#include <algorithm>

#include "vmocap/core/error.h"

namespace vmocap {

Part TwinLimb(Part upper) {
  // Parts of a side are three apart: l_upper_arm, l_forearm, l_hand, r_upper_arm, ...
  switch (upper) {
    case Part::kLUpperArm:
      return Part::kRUpperArm;
    case Part::kRUpperArm:
      return Part::kLUpperArm;
    case Part::kLThigh:
      return Part::kRThigh;
    case Part::kRThigh:
      return Part::kLThigh;
    default:
      break;
  }
  VMOCAP_CHECK(false) << PartName(upper) << " is not a limb's upper part";
  return upper;
}

Eigen::Quaterniond MirrorRotation(const Eigen::Quaterniond& q) {
  return Eigen::Quaterniond(q.w(), q.x(), -q.y(), -q.z());
}

bool LimbExcluded(Part upper, const std::vector<Part>& exclude) {
  for (int k = 0; k < 3; ++k) {
    if (std::find(exclude.begin(), exclude.end(), PartAt(Index(upper) + k)) != exclude.end())
      return true;
  }
  return false;
}

std::vector<Part> LimbsWithUnseenTwins(const std::array<bool, kNumLandmarks>& seen,
                                       const std::vector<Part>& exclude) {
  std::vector<Part> limbs;
  for (Part upper : {Part::kLUpperArm, Part::kRUpperArm, Part::kLThigh, Part::kRThigh}) {
    const Part twin = TwinLimb(upper);
    if (!LimbExcluded(twin, exclude) && LimbSeen(upper, seen) && !LimbSeen(twin, seen))
      limbs.push_back(upper);
  }
  return limbs;
}

bool LimbSeen(Part upper, const std::array<bool, kNumLandmarks>& seen) {
  for (int k = 0; k < 3; ++k) {
    const auto end = LandmarkAtPartEnd(PartAt(Index(upper) + k));
    if (end && seen[Index(*end)]) return true;
  }
  return false;
}

void CopyToTwinLimb(Part upper, BodyPose* pose) {
  const Part twin = TwinLimb(upper);
  for (int k = 0; k < 3; ++k)
    pose->rotation[Index(twin) + k] = MirrorRotation(pose->rotation[Index(upper) + k]);
}

}  // namespace vmocap
