// The exported skeleton: joint table, T-pose offsets and local rotations (export_rig.h).
#include "vmocap/export/export_rig.h"

#include <Eigen/Geometry>

namespace vmocap {
namespace {

Eigen::Matrix3d MinimalRotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

}  // namespace

Eigen::Matrix3d RigFromBody() { return Eigen::Vector3d(1, -1, -1).asDiagonal(); }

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

std::vector<RigJoint> MakeRig(const BodyModel& model) {
  std::vector<RigJoint> joints;
  auto add = [&](const char* name, Part part, int parent, bool end_site, Eigen::Vector3d point) {
    joints.push_back({name, part, parent, end_site, point});
    return static_cast<int>(joints.size()) - 1;
  };
  auto joint = [&](const char* name, Part part, int parent) {
    return add(name, part, parent, false, Eigen::Vector3d::Zero());
  };
  auto end_site = [&](const char* name, Part part, int parent) {
    add(name, part, parent, true, model.end_in_part(part));
  };
  const int hips = joint("Hips", Part::kWaist, -1);
  const int spine = joint("Spine", Part::kChest, hips);
  const int chest = add("Chest", Part::kChest, spine, false, 0.5 * model.end_in_part(Part::kChest));
  const int neck = joint("Neck", Part::kNeck, chest);
  const int head = joint("Head", Part::kHead, neck);
  end_site("HeadTop", Part::kHead, head);
  const struct {
    const char* names[4];
    Part first;
    int parent;
  } limbs[] = {{{"LeftArm", "LeftForeArm", "LeftHand", "LeftHandTip"}, Part::kLUpperArm, chest},
               {{"RightArm", "RightForeArm", "RightHand", "RightHandTip"}, Part::kRUpperArm, chest},
               {{"LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToe"}, Part::kLThigh, hips},
               {{"RightUpLeg", "RightLeg", "RightFoot", "RightToe"}, Part::kRThigh, hips}};
  for (const auto& limb : limbs) {
    int parent = limb.parent;
    for (int k = 0; k < 3; ++k)
      parent = joint(limb.names[k], PartAt(Index(limb.first) + k), parent);
    end_site(limb.names[3], PartAt(Index(limb.first) + 2), parent);
  }
  for (RigJoint& j : joints) {
    if (j.parent < 0) continue;
    const RigJoint& parent = joints[j.parent];
    // The joint's position in the parent's part frame, relative to the parent joint.
    const Eigen::Vector3d in_parent_part =
        (j.part == parent.part ? j.point_in_part : model.joint_in_parent(j.part)) -
        parent.point_in_part;
    j.offset = RigFromBody() * TPoseFromRest(parent.part) * in_parent_part;
  }
  return joints;
}

std::vector<Eigen::Matrix3d> RigLocalRotations(const std::vector<RigJoint>& rig,
                                               const BodyKinematics& kinematics) {
  std::vector<Eigen::Matrix3d> world(rig.size()), local(rig.size());
  for (size_t j = 0; j < rig.size(); ++j) {
    const RigJoint& joint = rig[j];
    // rig world_from_joint = rig_from_body * camera_from_part * (T-pose rest)^-1 * body_from_rig.
    world[j] = RigFromBody() * kinematics.camera_from_part[Index(joint.part)] *
               TPoseFromRest(joint.part).transpose() * RigFromBody().transpose();
    if (joint.end_site) {
      local[j] = Eigen::Matrix3d::Identity();
      world[j] = world[joint.parent];
    } else {
      local[j] = joint.parent < 0 ? world[j] : world[joint.parent].transpose() * world[j];
    }
  }
  return local;
}

std::vector<Eigen::Vector3d> RigRestPositions(const std::vector<RigJoint>& rig) {
  std::vector<Eigen::Vector3d> rest(rig.size(), Eigen::Vector3d::Zero());
  for (size_t j = 0; j < rig.size(); ++j) {
    if (rig[j].parent >= 0) rest[j] = rest[rig[j].parent] + rig[j].offset;
  }
  return rest;
}

}  // namespace vmocap
