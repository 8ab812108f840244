// Writes the inputs of blender_import_test and blender_gltf_test: a BVH or a .glb exported by
// vmocap (a smooth 12-frame motion of a 1.75 m model, scene frame) and the joint positions vmocap's
// own forward kinematics gives for it, in the file's units and axes (BVH: centimetres, glTF:
// metres; X = x, Y = -y, Z = -z), as check_bvh.py and check_gltf.py read them. For the .glb also
// each part's posed segment (joint to end), by the name of the joint its mesh follows. Usage:
// bvh_blender_fixture OUT.bvh|OUT.glb OUT_EXPECTED.json
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string_view>

#include "vmocap/core/files.h"
#include "vmocap/export/bvh_export.h"
#include "vmocap/export/export_rig.h"
#include "vmocap/gltf/gltf_export.h"

namespace vmocap {
namespace {

// A motion that bends every joint about all three axes, different amounts per part and frame.
std::vector<BodyPose> FixtureMotion(int num_frames) {
  std::vector<BodyPose> poses;
  for (int f = 0; f < num_frames; ++f) {
    const double t = f / 11.0;
    BodyPose pose;
    pose.root_position = Eigen::Vector3d(0.3 * t, -0.95 + 0.05 * std::sin(3 * t), 0.2 - 0.4 * t);
    for (int p = 0; p < kNumParts; ++p) {
      const Eigen::Vector3d omega(0.4 * std::sin(1.3 * t + p),
                                  0.5 * std::cos(0.7 * t + 2 * p),
                                  0.6 * std::sin(2.1 * t - p));
      pose.rotation[p] = Eigen::Quaterniond(Eigen::AngleAxisd(omega.norm(), omega.normalized()));
    }
    poses.push_back(pose);
  }
  return poses;
}

constexpr double kFps = 30.0;

// The .glb and its expected joints (every rig joint by name, metres, glTF axes) and segments.
int WriteGltfFixture(const char* glb, const char* expected) {
  const BodyModel model(BodyDimensions::ForHeight(1.75));
  const std::vector<BodyPose> poses = FixtureMotion(12);
  WriteGlbFile(glb, model, poses, kFps);
  const std::vector<RigJoint> rig = MakeRig(model);
  nlohmann::json out = {{"height", model.height()},
                        {"fps", kFps},
                        {"num_frames", poses.size()},
                        {"frames", nlohmann::json::array()},
                        {"bones", nlohmann::json::array()}};
  for (const RigJoint& j : rig) out["bones"].push_back(j.name);
  BodyKinematics kinematics;
  auto json_of = [](const Eigen::Vector3d& scene) {
    const Eigen::Vector3d p = RigFromBody() * scene;
    return nlohmann::json{p.x(), p.y(), p.z()};
  };
  for (int f = 0; f < static_cast<int>(poses.size()); f += 3) {
    ForwardKinematics(model, poses[f], &kinematics);
    nlohmann::json joints, segments;
    for (const RigJoint& j : rig) {
      joints[j.name] = json_of(kinematics.ToCamera(j.part, j.point_in_part));
      if (!j.end_site && j.point_in_part.isZero()) {
        segments[j.name] = {json_of(kinematics.joint_position[Index(j.part)]),
                            json_of(kinematics.ToCamera(j.part, model.end_in_part(j.part)))};
      }
    }
    out["frames"].push_back({{"frame", f}, {"joints", joints}, {"segments", segments}});
  }
  WriteFileAtomically(expected, out.dump(1) + "\n");
  return 0;
}

int Run(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: bvh_blender_fixture OUT.bvh|OUT.glb OUT_EXPECTED.json\n";
    return 2;
  }
  if (std::string_view(argv[1]).ends_with(".glb")) return WriteGltfFixture(argv[1], argv[2]);
  const BodyModel model(BodyDimensions::ForHeight(1.75));
  const std::vector<BodyPose> poses = FixtureMotion(12);
  WriteBvhFile(argv[1], model, poses, kFps, BvhPoseFrame::kScene);

  const Eigen::Matrix3d bvh_from_scene_cm = 100.0 * Eigen::Vector3d(1, -1, -1).asDiagonal();
  const std::pair<const char*, Landmark> joints[] = {
      {"Hips", Landmark::kPelvis},        {"Spine", Landmark::kChest},
      {"Neck", Landmark::kNeck},          {"Head/End Site", Landmark::kHeadTop},
      {"LeftArm", Landmark::kLShoulder},  {"LeftForeArm", Landmark::kLElbow},
      {"LeftHand", Landmark::kLWrist},    {"LeftHand/End Site", Landmark::kLHandTip},
      {"RightArm", Landmark::kRShoulder}, {"RightForeArm", Landmark::kRElbow},
      {"RightHand", Landmark::kRWrist},   {"RightHand/End Site", Landmark::kRHandTip},
      {"LeftUpLeg", Landmark::kLHip},     {"LeftLeg", Landmark::kLKnee},
      {"LeftFoot", Landmark::kLAnkle},    {"LeftFoot/End Site", Landmark::kLToe},
      {"RightUpLeg", Landmark::kRHip},    {"RightLeg", Landmark::kRKnee},
      {"RightFoot", Landmark::kRAnkle},   {"RightFoot/End Site", Landmark::kRToe}};
  nlohmann::json out = {{"height", 100.0 * model.height()}, {"frames", nlohmann::json::array()}};
  BodyKinematics kinematics;
  for (int f = 0; f < static_cast<int>(poses.size()); f += 3) {
    ForwardKinematics(model, poses[f], &kinematics);
    const Landmarks3d landmarks = LandmarkPositions(model, kinematics);
    nlohmann::json frame_joints;
    auto put = [&](const char* name, const Eigen::Vector3d& scene) {
      const Eigen::Vector3d p = bvh_from_scene_cm * scene;
      frame_joints[name] = {p.x(), p.y(), p.z()};
    };
    for (const auto& [name, landmark] : joints) put(name, landmarks[Index(landmark)]);
    put("Head", kinematics.joint_position[Index(Part::kHead)]);
    put("Chest", kinematics.ToCamera(Part::kChest, 0.5 * model.end_in_part(Part::kChest)));
    out["frames"].push_back({{"frame", f}, {"joints", frame_joints}});
  }
  WriteFileAtomically(argv[2], out.dump(1) + "\n");
  return 0;
}

}  // namespace
}  // namespace vmocap

int main(int argc, char** argv) { return vmocap::Run(argc, argv); }
