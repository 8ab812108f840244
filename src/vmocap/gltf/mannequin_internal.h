// The mannequin mesh of the glTF export: the body model's own part shapes (render/part_shape.h)
// as triangles, in the rig's T-pose (export/export_rig.h), each vertex bound to one rig joint.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/export/export_rig.h"

namespace vmocap {

struct MannequinMesh {
  // Per vertex: position relative to the rig's root at rest, rig axes, metres; unit normal; colour
  // (linear RGB 0..1); the rig joint it follows (weight 1).
  std::vector<Eigen::Vector3f> positions, normals, colours;
  std::vector<std::uint16_t> joints;
  std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from outside
};

// Returns the mesh of every part of `model` posed at the rest of `rig` (MakeRig(model)).
MannequinMesh MakeMannequinMesh(const BodyModel& model, const std::vector<RigJoint>& rig);

}  // namespace vmocap
