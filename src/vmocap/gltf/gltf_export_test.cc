// The .glb read back with tinygltf: structure, skin, animation timing, mesh size, and the skinned
// skeleton and mesh following vmocap's own forward kinematics.
#include "vmocap/gltf/gltf_export.h"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <map>

#include "vmocap/core/error.h"
#include "vmocap/export/export_rig.h"

namespace vmocap {
namespace {

constexpr double kFps = 25.0;

// A motion that bends every joint about all three axes, different amounts per part and frame, in
// the scene frame (y down, floor at y = 0).
std::vector<BodyPose> TestMotion(int num_frames) {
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

tinygltf::Model Load(const std::string& glb) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromMemory(&model,
                                              &err,
                                              &warn,
                                              reinterpret_cast<const unsigned char*>(glb.data()),
                                              static_cast<unsigned int>(glb.size()));
  EXPECT_TRUE(ok) << err;
  EXPECT_EQ(warn, "");
  return model;
}

// Returns accessor `index`'s floats (tightly packed, as the export writes them).
std::vector<float> Floats(const tinygltf::Model& m, int index) {
  const tinygltf::Accessor& a = m.accessors.at(index);
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& v = m.bufferViews.at(a.bufferView);
  const int width = tinygltf::GetNumComponentsInType(a.type);
  std::vector<float> out(a.count * width);
  std::memcpy(out.data(),
              m.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset,
              out.size() * sizeof(float));
  return out;
}

int NodeNamed(const tinygltf::Model& m, const std::string& name) {
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    if (m.nodes[i].name == name) return static_cast<int>(i);
  }
  ADD_FAILURE() << "no node " << name;
  return 0;
}

// World transforms of every node at animation frame `frame` (node order has parents first).
std::vector<Eigen::Affine3d> WorldAt(const tinygltf::Model& m, int frame) {
  std::vector<Eigen::Vector3d> translation(m.nodes.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Quaterniond> rotation(m.nodes.size(), Eigen::Quaterniond::Identity());
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    if (m.nodes[i].translation.size() == 3)
      translation[i] = Eigen::Vector3d(m.nodes[i].translation.data());
  }
  for (const tinygltf::AnimationChannel& c : m.animations.at(0).channels) {
    const std::vector<float> out = Floats(m, m.animations[0].samplers.at(c.sampler).output);
    if (c.target_path == "translation") {
      translation[c.target_node] = Eigen::Vector3f(&out[3 * frame]).cast<double>();
    } else {
      const float* q = &out[4 * frame];
      rotation[c.target_node] = Eigen::Quaterniond(q[3], q[0], q[1], q[2]).normalized();
    }
  }
  std::vector<int> parent(m.nodes.size(), -1);
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    for (int c : m.nodes[i].children) parent[c] = static_cast<int>(i);
  }
  std::vector<Eigen::Affine3d> world(m.nodes.size());
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    const Eigen::Affine3d local = Eigen::Translation3d(translation[i]) * rotation[i];
    world[i] = parent[i] < 0 ? local : world[parent[i]] * local;
  }
  return world;
}

class GltfExportTest : public ::testing::Test {
 protected:
  const BodyModel body_{BodyDimensions::ForHeight(1.75)};
  const std::vector<BodyPose> poses_ = TestMotion(12);
  const tinygltf::Model gltf_ = Load(ExportGlb(body_, poses_, kFps, 40));
};

TEST_F(GltfExportTest, HoldsTheRigAndTheMeshNode) {
  ASSERT_EQ(gltf_.nodes.size(), 23u);  // 17 BVH joints, 5 end sites, the mesh
  ASSERT_EQ(gltf_.scenes.size(), 1u);
  EXPECT_EQ(gltf_.scenes[0].nodes, (std::vector<int>{0, 22}));
  EXPECT_EQ(gltf_.nodes[0].name, "Hips");
  EXPECT_EQ(gltf_.nodes[22].name, "Mannequin");
  EXPECT_EQ(gltf_.nodes[22].mesh, 0);
  EXPECT_EQ(gltf_.nodes[22].skin, 0);
  EXPECT_EQ(gltf_.scenes[0].extras.Get("first_frame").GetNumberAsInt(), 40);
  EXPECT_EQ(gltf_.scenes[0].extras.Get("fps").GetNumberAsDouble(), kFps);
  const std::map<std::string, std::string> parent_of = {{"Spine", "Hips"},
                                                        {"Chest", "Spine"},
                                                        {"Neck", "Chest"},
                                                        {"Head", "Neck"},
                                                        {"HeadTop", "Head"},
                                                        {"LeftArm", "Chest"},
                                                        {"LeftForeArm", "LeftArm"},
                                                        {"LeftHand", "LeftForeArm"},
                                                        {"LeftHandTip", "LeftHand"},
                                                        {"RightArm", "Chest"},
                                                        {"RightHandTip", "RightHand"},
                                                        {"LeftUpLeg", "Hips"},
                                                        {"LeftLeg", "LeftUpLeg"},
                                                        {"LeftFoot", "LeftLeg"},
                                                        {"LeftToe", "LeftFoot"},
                                                        {"RightUpLeg", "Hips"},
                                                        {"RightToe", "RightFoot"}};
  for (const auto& [child, parent] : parent_of) {
    const std::vector<int>& children = gltf_.nodes[NodeNamed(gltf_, parent)].children;
    EXPECT_NE(std::find(children.begin(), children.end(), NodeNamed(gltf_, child)), children.end())
        << child << " under " << parent;
  }
}

TEST_F(GltfExportTest, InverseBindMatricesUndoTheRestPose) {
  ASSERT_EQ(gltf_.skins.size(), 1u);
  const tinygltf::Skin& skin = gltf_.skins[0];
  ASSERT_EQ(skin.joints.size(), 22u);
  EXPECT_EQ(skin.skeleton, 0);
  const std::vector<float> ibm = Floats(gltf_, skin.inverseBindMatrices);
  ASSERT_EQ(ibm.size(), 16u * skin.joints.size());
  // The rest pose: node transforms without the animation.
  std::vector<Eigen::Affine3d> rest(gltf_.nodes.size(), Eigen::Affine3d::Identity());
  for (size_t i = 0; i < gltf_.nodes.size(); ++i) {
    if (gltf_.nodes[i].translation.size() == 3)
      rest[i] = Eigen::Translation3d(Eigen::Vector3d(gltf_.nodes[i].translation.data()));
    EXPECT_TRUE(gltf_.nodes[i].rotation.empty()) << "rest rotations are the identity";
  }
  for (size_t i = 0; i < gltf_.nodes.size(); ++i) {
    for (int c : gltf_.nodes[i].children) rest[c] = rest[i] * rest[c];
  }
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    const Eigen::Matrix4d inverse_bind =
        Eigen::Map<const Eigen::Matrix4f>(&ibm[16 * j]).cast<double>();
    EXPECT_TRUE((inverse_bind * rest[skin.joints[j]].matrix()).isIdentity(1e-6))
        << gltf_.nodes[skin.joints[j]].name;
  }
  // The rest pose stands on the floor: the lowest toe at Y = 0, the crown at the person's height.
  const double toe = rest[NodeNamed(gltf_, "LeftToe")].translation().y();
  EXPECT_NEAR(std::min(toe, rest[NodeNamed(gltf_, "LeftFoot")].translation().y()), 0, 1e-6);
  EXPECT_NEAR(rest[NodeNamed(gltf_, "HeadTop")].translation().y(), body_.height(), 1e-5);
}

TEST_F(GltfExportTest, AnimationHasAFramePerPoseAtTheVideoRate) {
  ASSERT_EQ(gltf_.animations.size(), 1u);
  const tinygltf::Animation& a = gltf_.animations[0];
  EXPECT_EQ(a.samplers.size(), 18u);  // the 17 BVH joints' rotations and the root's translation
  EXPECT_EQ(a.channels.size(), 18u);
  for (const tinygltf::AnimationSampler& s : a.samplers) {
    EXPECT_EQ(s.interpolation, "LINEAR");
    const std::vector<float> times = Floats(gltf_, s.input);
    ASSERT_EQ(times.size(), poses_.size());
    for (size_t i = 0; i < times.size(); ++i) EXPECT_NEAR(times[i], i / kFps, 1e-6);
    EXPECT_EQ(gltf_.accessors[s.output].count, poses_.size());
  }
}

TEST_F(GltfExportTest, MeshIsAsTallAsThePerson) {
  const tinygltf::Primitive& p = gltf_.meshes.at(0).primitives.at(0);
  for (const char* attribute : {"POSITION", "NORMAL", "COLOR_0", "JOINTS_0", "WEIGHTS_0"})
    EXPECT_EQ(p.attributes.count(attribute), 1u) << attribute;
  const tinygltf::Accessor& position = gltf_.accessors[p.attributes.at("POSITION")];
  ASSERT_EQ(position.maxValues.size(), 3u);
  const double height = position.maxValues[1] - position.minValues[1];
  // The crown tops the mesh; the foot's sole reaches a little below the lowest joint.
  EXPECT_NEAR(position.maxValues[1], body_.height(), 1e-4);
  EXPECT_NEAR(height, body_.height(), 0.03 * body_.height());
  EXPECT_LT(position.minValues[1], 0);
}

TEST_F(GltfExportTest, SkinnedJointsAndMeshFollowTheModel) {
  const std::map<std::string, Landmark> landmark_of = {
      {"Hips", Landmark::kPelvis},        {"Spine", Landmark::kChest},
      {"Neck", Landmark::kNeck},          {"HeadTop", Landmark::kHeadTop},
      {"LeftArm", Landmark::kLShoulder},  {"LeftForeArm", Landmark::kLElbow},
      {"LeftHand", Landmark::kLWrist},    {"LeftHandTip", Landmark::kLHandTip},
      {"RightArm", Landmark::kRShoulder}, {"RightForeArm", Landmark::kRElbow},
      {"RightHand", Landmark::kRWrist},   {"RightHandTip", Landmark::kRHandTip},
      {"LeftUpLeg", Landmark::kLHip},     {"LeftLeg", Landmark::kLKnee},
      {"LeftFoot", Landmark::kLAnkle},    {"LeftToe", Landmark::kLToe},
      {"RightUpLeg", Landmark::kRHip},    {"RightLeg", Landmark::kRKnee},
      {"RightFoot", Landmark::kRAnkle},   {"RightToe", Landmark::kRToe}};
  const tinygltf::Skin& skin = gltf_.skins.at(0);
  const std::vector<float> ibm = Floats(gltf_, skin.inverseBindMatrices);
  const tinygltf::Primitive& p = gltf_.meshes.at(0).primitives.at(0);
  const std::vector<float> positions = Floats(gltf_, p.attributes.at("POSITION"));
  const tinygltf::Accessor& joints_accessor = gltf_.accessors[p.attributes.at("JOINTS_0")];
  const tinygltf::BufferView& view = gltf_.bufferViews[joints_accessor.bufferView];
  std::vector<std::uint16_t> joints(4 * joints_accessor.count);
  std::memcpy(joints.data(),
              gltf_.buffers[0].data.data() + view.byteOffset,
              joints.size() * sizeof(std::uint16_t));
  const std::vector<RigJoint> rig = MakeRig(body_);
  BodyKinematics k;
  for (int frame : {0, 5, 11}) {
    ForwardKinematics(body_, poses_[frame], &k);
    const Landmarks3d landmarks = LandmarkPositions(body_, k);
    const std::vector<Eigen::Affine3d> world = WorldAt(gltf_, frame);
    for (const auto& [name, landmark] : landmark_of) {
      const Eigen::Vector3d expected = RigFromBody() * landmarks[Index(landmark)];
      EXPECT_LT((world[NodeNamed(gltf_, name)].translation() - expected).norm(), 1e-5)
          << name << " at frame " << frame;
    }
    // Every skinned vertex lies within its part's largest half-width of the posed segment, give or
    // take the few millimetres the end caps of an unevenly tapering part (the feet) bulge past it.
    double worst = 0;
    for (size_t v = 0; v < positions.size() / 3; ++v) {
      const int j = skin.joints[joints[4 * v]];
      const Eigen::Matrix4d inverse_bind =
          Eigen::Map<const Eigen::Matrix4f>(&ibm[16 * joints[4 * v]]).cast<double>();
      const Eigen::Vector3d skinned =
          (world[j].matrix() * inverse_bind *
           Eigen::Vector4d(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2], 1))
              .head<3>();
      const Part part = rig[j].part;
      const Eigen::Vector3d a = RigFromBody() * k.joint_position[Index(part)];
      const Eigen::Vector3d b = RigFromBody() * k.ToCamera(part, body_.end_in_part(part));
      const double t = std::clamp((skinned - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      const double radius = std::max(body_.dimensions().radius_start[Index(part)].maxCoeff(),
                                     body_.dimensions().radius_end[Index(part)].maxCoeff());
      const double out = (skinned - (a + t * (b - a))).norm() - radius;
      worst = std::max(worst, out);
    }
    EXPECT_LT(worst, 0.005) << "frame " << frame;
  }
}

TEST(GltfExport, RefusesNoPosesAndABadRate) {
  const BodyModel body(BodyDimensions::ForHeight(1.7));
  EXPECT_THROW(ExportGlb(body, {}, 30), std::logic_error);
  EXPECT_THROW(ExportGlb(body, {BodyPose{}}, 0), std::logic_error);
}

}  // namespace
}  // namespace vmocap
