// BVH export: the 16-part model's motion written as a BVH file (joint table, T-pose offsets, ZXY
// Euler channels) through bvh_file.h's writer.
#include "vmocap/export/bvh_export.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "vmocap/bvh/bvh_file.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kCentimetresPerMetre = 100.0;

Eigen::Matrix3d MinimalRotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix();
}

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
  // Whole turns added to `angle` itself (not reference + WrapAngle(angle - reference), which rounds
  // differently), so that an angle already near `previous` keeps its exact value.
  auto near = [](double angle, double reference) {
    return angle + 2 * std::numbers::pi * std::round((reference - angle) / (2 * std::numbers::pi));
  };
  return {near(a, previous[0]), b, near(c, previous[2])};
}

}  // namespace

std::string ExportBvh(const BodyModel& model,
                      const std::vector<BodyPose>& poses,
                      double fps,
                      BvhPoseFrame poses_frame,
                      BvhUnits units) {
  VMOCAP_CHECK(std::isfinite(fps) && fps > 0) << "fps " << fps;
  const double units_per_metre = units == BvhUnits::kCentimetres ? kCentimetresPerMetre : 1.0;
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
      out.offset = units_per_metre * kBvhFromBody * TPoseFromRest(parent.part) * in_parent_part;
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
    const Eigen::Vector3d root = units_per_metre * (kBvhFromBody * pose.root_position + shift);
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
                  BvhPoseFrame poses_frame,
                  BvhUnits units) {
  WriteFileAtomically(path, ExportBvh(model, poses, fps, poses_frame, units));
}

}  // namespace vmocap
