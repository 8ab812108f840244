// BVH export of the 16-part body model's motion (docs/formats/bvh.md says the same at more
// length; bvh/bvh_import.h reads the result back).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vmocap/body/body_model.h"

namespace vmocap {

// The frame of the poses given to ExportBvh.
enum class BvhPoseFrame {
  // Camera frame (x right, y down, z forward, metres), e.g. a tracked trajectory. The camera is
  // taken
  // to look horizontally: BVH Y = -y, Z = -z (a subject facing the camera faces +Z). The clip is
  // shifted so that the lowest ankle or toe landmark over the clip is at Y = 0 and the first
  // frame's
  // pelvis is at X = Z = 0.
  kCamera,
  // Scene frame of body/motion.h (y down, floor at y = 0), e.g. an imported MotionClip. Same axes
  // as
  // kCamera (Y = -y, Z = -z), positions kept: the floor stays at Y = 0.
  kScene,
};

// The length unit of the exported BVH.
enum class BvhUnits {
  kCentimetres,  // the default: most BVH tools (and CMU's files) expect centimetre-scale numbers
  kMetres,       // Blender imports at scale 1
};

// Returns BVH text for `poses` of `model` at `fps` frames per second (one BVH frame per pose; fps
// finite and > 0, else VMOCAP_CHECK throws). Joints: Hips (root, at the pelvis, the Waist), Spine
// (the Chest part), Chest (fixed child of Spine halfway up the chest, rotation always zero, for
// retargeters that expect the name), Neck, Head (End Site at the head top), LeftArm, LeftForeArm,
// LeftHand (End Site at the hand tip), LeftUpLeg, LeftLeg, LeftFoot (End Site at the toe) and the
// Right... ones. Rest pose: standing, T-pose (arms along +-X, palms forward), Y up, facing +Z.
// Units: `units`. Channels: Xposition Yposition Zposition on Hips, Zrotation Xrotation
// Yrotation (degrees) on every joint, each Euler angle within a half turn of the previous frame's.
// Values with 6 decimals (bvh/bvh_file.h FormatBvh). Importing the result reproduces the landmarks.
std::string ExportBvh(const BodyModel& model,
                      const std::vector<BodyPose>& poses,
                      double fps,
                      BvhPoseFrame poses_frame = BvhPoseFrame::kCamera,
                      BvhUnits units = BvhUnits::kCentimetres);

// Writes ExportBvh(model, poses, fps, poses_frame, units) to `path` atomically (core/files.h).
void WriteBvhFile(const std::filesystem::path& path,
                  const BodyModel& model,
                  const std::vector<BodyPose>& poses,
                  double fps,
                  BvhPoseFrame poses_frame = BvhPoseFrame::kCamera,
                  BvhUnits units = BvhUnits::kCentimetres);

}  // namespace vmocap
