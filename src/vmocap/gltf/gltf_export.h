// glTF 2.0 binary (.glb) export of the body model's motion: a skinned mannequin with the skeleton
// and the animation (docs/FORMATS.md, "glTF", says the same at more length).
//
// Contents. Nodes: the rig of export/export_rig.h (Hips the root; the BVH export's joints plus the
// end sites HeadTop, LeftHandTip, RightHandTip, LeftToe, RightToe as nodes), one skin over all of
// them, and a node "Mannequin" holding the mesh: the 16 part shapes of render/part_shape.h, each
// part's vertices bound to its own joint with weight 1, in the T-pose (the bind pose), standing
// with the lowest ankle or toe joint on the floor. One animation "vmocap": per frame i at time
// i / fps seconds, a LINEAR rotation of every joint but the end sites and the translation of Hips.
// Axes and units: glTF's own, metres, Y up, the subject's rest front +Z (a subject facing the
// camera faces +Z), X the subject's left at rest; the floor at Y = 0.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vmocap/body/body_model.h"

namespace vmocap {

// Returns the .glb bytes of `poses` of `model` in the scene frame of body/motion.h (y down, floor
// at y = 0; e.g. WorldMotion::poses): glTF X = x, Y = -y, Z = -z, positions kept. One frame per
// pose at `fps` (finite, > 0) frames per second; `first_frame` (the video frame of poses[0]) is
// recorded in the scene's extras as "first_frame", with "fps". VMOCAP_CHECK: poses not empty.
std::string ExportGlb(const BodyModel& model,
                      const std::vector<BodyPose>& poses,
                      double fps,
                      int first_frame = 0);

// Writes ExportGlb(...) to `path` atomically (core/files.h).
void WriteGlbFile(const std::filesystem::path& path,
                  const BodyModel& model,
                  const std::vector<BodyPose>& poses,
                  double fps,
                  int first_frame = 0);

}  // namespace vmocap
