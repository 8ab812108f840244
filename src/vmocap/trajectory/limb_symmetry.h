// Left/right symmetry of the limbs: twins, mirrored rotations, and which limbs copy their twin.
//
// A limb is named by its upper part (l_upper_arm, r_upper_arm, l_thigh, r_thigh); its three parts
// follow it in Part order (upper arm, forearm, hand; thigh, shin, foot). Rotations are the pose's
// parent_from_part quaternions; the mirror is the body's sagittal plane (the body's x, the
// subject's left, negated).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "vmocap/body/body_model.h"

namespace vmocap {

// Returns the other side's upper part of the limb whose upper part is `upper` (l_upper_arm <->
// r_upper_arm, l_thigh <-> r_thigh; VMOCAP_CHECK on any other part).
Part TwinLimb(Part upper);

// Returns rotation `q` mirrored across the body's sagittal plane: rotations about x stay, those
// about y and z turn back. Mirror(a * b) = Mirror(a) * Mirror(b), so a limb's deviation mirrors
// onto its twin.
Eigen::Quaterniond MirrorRotation(const Eigen::Quaterniond& q);

// Returns whether a landmark at the end of one of the three parts of the limb whose upper part is
// `upper` is set in `seen`: the elbow, wrist or hand tip; the knee, ankle or toe.
bool LimbSeen(Part upper, const std::array<bool, kNumLandmarks>& seen);

// Returns whether one of the three parts of the limb whose upper part is `upper` is in `exclude`.
bool LimbExcluded(Part upper, const std::vector<Part>& exclude);

// Returns the upper parts of the limbs that are seen (`seen`, LimbSeen) while their twin is neither
// seen nor has a part in `exclude` (an excluded part is not guessed: it keeps what it has): the
// limbs to pass to CopyToTwinLimb.
std::vector<Part> LimbsWithUnseenTwins(const std::array<bool, kNumLandmarks>& seen,
                                       const std::vector<Part>& exclude);

// Sets the three rotations of the twin of the limb whose upper part is `upper` to the limb's own,
// mirrored (MirrorRotation). For a far limb nothing says anything about (in a side view: hidden
// behind the body) the symmetric pose is a better guess than the rest pose
// (docs/experiments/keyframes.md#K1).
void CopyToTwinLimb(Part upper, BodyPose* pose);

}  // namespace vmocap
