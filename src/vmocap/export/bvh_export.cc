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
#include "vmocap/export/export_rig.h"

namespace vmocap {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kCentimetresPerMetre = 100.0;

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
  const std::vector<RigJoint> skeleton = MakeRig(model);

  BvhFile file;
  file.frame_time_s = 1.0 / fps;
  for (const RigJoint& joint : skeleton) {
    BvhJoint out;
    out.parent = joint.parent;
    out.end_site = joint.end_site;
    out.offset = units_per_metre * joint.offset;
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
        floor = std::min(floor, (RigFromBody() * landmarks[Index(l)]).y());
      }
    }
    const Eigen::Vector3d pelvis0 = RigFromBody() * poses[0].root_position;
    shift = Eigen::Vector3d(-pelvis0.x(), -floor, -pelvis0.z());
  }

  file.values.reserve(poses.size() * file.num_channels);
  std::vector<Eigen::Vector3d> previous(skeleton.size(), Eigen::Vector3d::Zero());
  for (const BodyPose& pose : poses) {
    ForwardKinematics(model, pose, &kinematics);
    const Eigen::Vector3d root = units_per_metre * (RigFromBody() * pose.root_position + shift);
    const std::vector<Eigen::Matrix3d> local = RigLocalRotations(skeleton, kinematics);
    for (size_t j = 0; j < skeleton.size(); ++j) {
      if (skeleton[j].end_site) continue;
      if (skeleton[j].parent < 0) {
        for (int a = 0; a < 3; ++a) file.values.push_back(root[a]);
      }
      previous[j] = EulerZxy(local[j], previous[j]);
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
