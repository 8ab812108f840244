// The skeleton vmocap's exports share (BVH here, glTF in gltf/): joint names and hierarchy, T-pose
// rest offsets and per-pose local rotations, in "rig axes": X = the subject's left at rest, Y up,
// Z = the subject's front at rest (a subject facing the camera faces +Z); metres.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "vmocap/body/body_model.h"

namespace vmocap {

// One joint of the exported skeleton: a point fixed in one of the model's parts.
struct RigJoint {
  const char* name;  // "Hips", ..., "RightFoot"; for an end site its glTF name ("HeadTop", ...)
  Part part;
  int parent = -1;        // index into the rig, -1 for the root
  bool end_site = false;  // a segment's tip (BVH End Site): no rotation of its own
  Eigen::Vector3d point_in_part = Eigen::Vector3d::Zero();  // metres; zero for a part's own joint
  // Rest (T-pose) offset from the parent joint, rig axes, metres; zero for the root.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

// Returns the rig of `model`, parents before children: Hips (root, at the pelvis: the Waist's
// origin), Spine (the Chest part), Chest (fixed child of Spine halfway up the chest, rotation
// always zero), Neck, Head, HeadTop (end site at the crown), LeftArm, LeftForeArm, LeftHand,
// LeftHandTip (end), RightArm..RightHandTip, LeftUpLeg, LeftLeg, LeftFoot, LeftToe (end),
// RightUpLeg..RightToe. Rest pose: standing, T-pose (arms along +-X, palms forward), facing +Z;
// every joint's rest rotation is the identity in rig axes.
std::vector<RigJoint> MakeRig(const BodyModel& model);

// Returns the rotation from the body frame (x left, y down, z back) or the scene frame to rig axes.
Eigen::Matrix3d RigFromBody();

// Returns the rotation taking `part`'s rest frame to its T-pose frame (the arms turned sideways).
Eigen::Matrix3d TPoseFromRest(Part part);

// Returns each joint's rotation relative to its parent's (the root's relative to rig axes) for the
// posed `kinematics` of the rig's model, rig axes; end sites get the identity. A pose's root
// position p (scene or camera frame) is at RigFromBody() * p in rig axes.
std::vector<Eigen::Matrix3d> RigLocalRotations(const std::vector<RigJoint>& rig,
                                               const BodyKinematics& kinematics);

// Returns the rest (T-pose) position of every rig joint relative to the root, rig axes, metres.
std::vector<Eigen::Vector3d> RigRestPositions(const std::vector<RigJoint>& rig);

}  // namespace vmocap
