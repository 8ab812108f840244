// glTF export: the rig as nodes, the mannequin as a skinned mesh, the poses as one animation, all
// in one buffer, written by tinygltf as .glb.
#include "vmocap/gltf/gltf_export.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/export/export_rig.h"
#include "vmocap/gltf/mannequin_internal.h"

namespace vmocap {
namespace {

// Appends typed arrays to the model's one buffer as accessors.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model* model) : model_(model) { model_->buffers.emplace_back(); }

  // Adds `count` elements of `type` (TINYGLTF_TYPE_*) with `component` (TINYGLTF_COMPONENT_TYPE_*)
  // from `data`; `target` is the buffer view's target (0: none); min/max when given.
  int Add(const void* data,
          size_t bytes,
          int component,
          int type,
          size_t count,
          int target,
          std::vector<double> min = {},
          std::vector<double> max = {}) {
    std::vector<unsigned char>& buffer = model_->buffers[0].data;
    buffer.resize((buffer.size() + 3) / 4 * 4, 0);  // 4-byte alignment of every view
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buffer.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* bytes_in = static_cast<const unsigned char*>(data);
    buffer.insert(buffer.end(), bytes_in, bytes_in + bytes);
    model_->bufferViews.push_back(view);
    tinygltf::Accessor accessor;
    accessor.bufferView = static_cast<int>(model_->bufferViews.size()) - 1;
    accessor.componentType = component;
    accessor.type = type;
    accessor.count = count;
    accessor.minValues = std::move(min);
    accessor.maxValues = std::move(max);
    model_->accessors.push_back(accessor);
    return static_cast<int>(model_->accessors.size()) - 1;
  }

  // Adds float vectors of dimension N (VEC3, VEC4) or scalars (N = 1), with min/max when asked.
  template <int N>
  int AddFloats(const std::vector<Eigen::Matrix<float, N, 1>>& values,
                int target,
                bool bounds = false) {
    std::vector<double> min, max;
    if (bounds && !values.empty()) {
      Eigen::Matrix<float, N, 1> lo = values[0], hi = values[0];
      for (const auto& v : values) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      min.assign(lo.data(), lo.data() + N);
      max.assign(hi.data(), hi.data() + N);
    }
    const int type = N == 1   ? TINYGLTF_TYPE_SCALAR
                     : N == 3 ? TINYGLTF_TYPE_VEC3
                              : TINYGLTF_TYPE_VEC4;
    return Add(values.data(),
               values.size() * sizeof(float) * N,
               TINYGLTF_COMPONENT_TYPE_FLOAT,
               type,
               values.size(),
               target,
               std::move(min),
               std::move(max));
  }

 private:
  tinygltf::Model* model_;
};

std::vector<double> ToVector(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Adds the mannequin mesh and its material; returns the mesh index.
int AddMesh(const MannequinMesh& mesh, BufferWriter* buffer, tinygltf::Model* model) {
  tinygltf::Material material;
  material.name = "mannequin";
  material.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};  // times the vertex colours
  material.pbrMetallicRoughness.metallicFactor = 0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  model->materials.push_back(material);

  std::vector<std::array<std::uint16_t, 4>> joints;
  std::vector<Eigen::Vector4f> weights;
  for (std::uint16_t j : mesh.joints) {
    joints.push_back({j, 0, 0, 0});
    weights.emplace_back(1, 0, 0, 0);
  }
  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.material = 0;
  primitive.attributes["POSITION"] =
      buffer->AddFloats<3>(mesh.positions, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  primitive.attributes["NORMAL"] = buffer->AddFloats<3>(mesh.normals, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["COLOR_0"] =
      buffer->AddFloats<3>(mesh.colours, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["JOINTS_0"] = buffer->Add(joints.data(),
                                                 joints.size() * sizeof(joints[0]),
                                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                                 TINYGLTF_TYPE_VEC4,
                                                 joints.size(),
                                                 TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.attributes["WEIGHTS_0"] = buffer->AddFloats<4>(weights, TINYGLTF_TARGET_ARRAY_BUFFER);
  primitive.indices = buffer->Add(mesh.indices.data(),
                                  mesh.indices.size() * sizeof(std::uint32_t),
                                  TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                  TINYGLTF_TYPE_SCALAR,
                                  mesh.indices.size(),
                                  TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  tinygltf::Mesh out;
  out.name = "Mannequin";
  out.primitives.push_back(primitive);
  model->meshes.push_back(out);
  return static_cast<int>(model->meshes.size()) - 1;
}

}  // namespace

std::string ExportGlb(const BodyModel& model,
                      const std::vector<BodyPose>& poses,
                      double fps,
                      int first_frame) {
  VMOCAP_CHECK(std::isfinite(fps) && fps > 0) << "fps " << fps;
  VMOCAP_CHECK(!poses.empty()) << "no poses to export";
  const std::vector<RigJoint> rig = MakeRig(model);
  const int num_joints = static_cast<int>(rig.size());
  const std::vector<Eigen::Vector3d> rest = RigRestPositions(rig);
  // The bind pose stands on the floor: the lowest rest joint (a toe or ankle) at Y = 0.
  double lowest = 0;
  for (const Eigen::Vector3d& p : rest) lowest = std::min(lowest, p.y());
  const Eigen::Vector3d hips_rest(0, -lowest, 0);

  tinygltf::Model out;
  out.asset.version = "2.0";
  out.asset.generator = "vmocap";
  BufferWriter buffer(&out);

  // Nodes 0..num_joints-1: the rig at rest (identity rotations), then the mesh node.
  for (int j = 0; j < num_joints; ++j) {
    tinygltf::Node node;
    node.name = rig[j].name;
    node.translation = ToVector(rig[j].parent < 0 ? hips_rest : rig[j].offset);
    out.nodes.push_back(node);
    if (rig[j].parent >= 0) out.nodes[rig[j].parent].children.push_back(j);
  }
  MannequinMesh mesh = MakeMannequinMesh(model, rig);
  for (Eigen::Vector3f& p : mesh.positions) p += hips_rest.cast<float>();
  tinygltf::Node mesh_node;
  mesh_node.name = "Mannequin";
  mesh_node.mesh = AddMesh(mesh, &buffer, &out);
  mesh_node.skin = 0;
  out.nodes.push_back(mesh_node);

  // The skin: every rig node a joint; inverse bind matrices from the rest positions.
  std::vector<Eigen::Matrix4f> inverse_bind;
  for (int j = 0; j < num_joints; ++j) {
    Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
    m.block<3, 1>(0, 3) = -(hips_rest + rest[j]).cast<float>();
    inverse_bind.push_back(m);  // Eigen's default storage is column-major, as glTF's
  }
  tinygltf::Skin skin;
  skin.name = "vmocap";
  skin.skeleton = 0;
  for (int j = 0; j < num_joints; ++j) skin.joints.push_back(j);
  skin.inverseBindMatrices = buffer.Add(inverse_bind.data(),
                                        inverse_bind.size() * sizeof(Eigen::Matrix4f),
                                        TINYGLTF_COMPONENT_TYPE_FLOAT,
                                        TINYGLTF_TYPE_MAT4,
                                        inverse_bind.size(),
                                        0);
  out.skins.push_back(skin);

  // The animation: one time accessor shared by every sampler.
  const int n = static_cast<int>(poses.size());
  std::vector<Eigen::Matrix<float, 1, 1>> times(n);
  for (int i = 0; i < n; ++i) times[i](0) = static_cast<float>(i / fps);
  const int time_accessor = buffer.AddFloats<1>(times, 0, true);
  std::vector<std::vector<Eigen::Vector4f>> rotations(num_joints);
  std::vector<Eigen::Vector3f> translations;
  BodyKinematics kinematics;
  for (const BodyPose& pose : poses) {
    ForwardKinematics(model, pose, &kinematics);
    const std::vector<Eigen::Matrix3d> local = RigLocalRotations(rig, kinematics);
    translations.push_back((RigFromBody() * pose.root_position).cast<float>());
    for (int j = 0; j < num_joints; ++j) {
      Eigen::Vector4f q = Eigen::Quaterniond(local[j]).normalized().coeffs().cast<float>();
      // The sign nearest the previous frame's, so that linear interpolation takes the short way.
      if (!rotations[j].empty() && q.dot(rotations[j].back()) < 0) q = -q;
      rotations[j].push_back(q);  // (x, y, z, w), glTF's order
    }
  }
  tinygltf::Animation animation;
  animation.name = "vmocap";
  auto add_channel = [&](int node, const char* path, int output) {
    tinygltf::AnimationSampler sampler;
    sampler.input = time_accessor;
    sampler.output = output;
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel channel;
    channel.sampler = static_cast<int>(animation.samplers.size()) - 1;
    channel.target_node = node;
    channel.target_path = path;
    animation.channels.push_back(channel);
  };
  add_channel(0, "translation", buffer.AddFloats<3>(translations, 0));
  for (int j = 0; j < num_joints; ++j) {
    if (!rig[j].end_site) add_channel(j, "rotation", buffer.AddFloats<4>(rotations[j], 0));
  }
  out.animations.push_back(animation);

  tinygltf::Scene scene;
  scene.name = "vmocap";
  scene.nodes = {0, num_joints};
  tinygltf::Value::Object extras;
  extras["fps"] = tinygltf::Value(fps);
  extras["first_frame"] = tinygltf::Value(first_frame);
  scene.extras = tinygltf::Value(extras);
  out.scenes.push_back(scene);
  out.defaultScene = 0;
  out.buffers[0].name = "vmocap";

  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  VMOCAP_CHECK(writer.WriteGltfSceneToStream(&out, stream, false, true)) << "tinygltf write failed";
  return stream.str();
}

void WriteGlbFile(const std::filesystem::path& path,
                  const BodyModel& model,
                  const std::vector<BodyPose>& poses,
                  double fps,
                  int first_frame) {
  WriteFileAtomically(path, ExportGlb(model, poses, fps, first_frame));
}

}  // namespace vmocap
