// BVH in and out for the 16-part body model (docs/FORMATS.md, "BVH", says the same at more length).
//
// Import maps a BVH of a human (CMU "3dsMax" and "MotionBuilder" joint names, FAIR / Mixamo-like
// names, and vmocap's own export) onto the body model by joint-name patterns, reads the up axis and
// the unit from the data, and returns a MotionClip in the scene frame of body/motion.h. Export
// writes the model's motion as a BVH with conventional joint names, Y up, a T-pose rest facing +Z,
// in centimetres.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/body/motion.h"

namespace vmocap {

// How ImportBvh read a file (for reports and tests).
struct BvhImportInfo {
  std::string unit;            // "m", "cm", "mm", "inch", "foot", "cmu" (1/0.45 inch) or "fitted"
  double metres_per_unit = 1;  // metres = file units * metres_per_unit
  char up_axis_sign = '+';     // the file's up axis, e.g. '+' 'Y'
  char up_axis = 'Y';
  // scene position (metres, MotionClip frame) = scene_from_file * (metres_per_unit * file position)
  Eigen::Isometry3d scene_from_file = Eigen::Isometry3d::Identity();
  // The BVH joint used for each landmark; the pelvis is the midpoint of the two hip joints, named
  // "<left hip>+<right hip>".
  std::array<std::string, kNumLandmarks> landmark_joint;
};

// Imports a BVH file onto the 16-part model. The clip is in the scene frame of body/motion.h (y
// down, metres), placed so that the lowest ankle or toe landmark over the clip is on the floor y =
// 0, the first frame's pelvis is at x = z = 0 and the subject faces -z at the first frame (its left
// along +x). Dimensions: segment lengths are the BVH joint distances averaged over the frames,
// widths are BodyDimensions::ForHeight proportions. Throws InputError (file, line or joint,
// expectation) for a missing, unreadable, truncated or non-BVH file, NaN or infinite values, a
// frame with the wrong number of values, no frames, and a hierarchy without a recognisable human
// joint (it names which one).
MotionClip ImportBvh(const std::filesystem::path& path, BvhImportInfo* info = nullptr);

// The frame of the poses given to ExportBvh.
enum class BvhPoseFrame {
  // Camera frame (x right, y down, z forward, metres), e.g. a tracked trajectory. The camera is
  // taken to
  // look horizontally: BVH Y = -y, Z = -z (a subject facing the camera faces +Z). The clip is
  // shifted so
  // that the lowest ankle or toe landmark over the clip is at Y = 0 and the first frame's pelvis is
  // at
  // X = Z = 0.
  kCamera,
  // Scene frame of body/motion.h (y down, floor at y = 0), e.g. an imported MotionClip. Same axes
  // as
  // kCamera (Y = -y, Z = -z), positions kept: the floor stays at Y = 0.
  kScene,
};

// Returns BVH text for `poses` of `model` at `fps` frames per second (one BVH frame per pose).
// Joints: Hips (root, at the pelvis, the Waist), Spine (the Chest part), Chest (fixed child of
// Spine halfway up the chest, rotation always zero, for retargeters that expect the name), Neck,
// Head (End Site at the head top), LeftArm, LeftForeArm, LeftHand (End Site at the hand tip),
// LeftUpLeg, LeftLeg, LeftFoot (End Site at the toe) and the Right... ones. Rest pose: standing,
// T-pose (arms along +-X, palms forward), Y up, facing +Z. Units: centimetres. Channels: Xposition
// Yposition Zposition on Hips, Zrotation Xrotation Yrotation (degrees) on every joint. Importing
// the result reproduces the landmarks.
std::string ExportBvh(const BodyModel& model,
                      const std::vector<BodyPose>& poses,
                      double fps,
                      BvhPoseFrame poses_frame = BvhPoseFrame::kCamera);

// Writes ExportBvh(model, poses, fps, poses_frame) to `path` atomically (core/files.h).
void WriteBvhFile(const std::filesystem::path& path,
                  const BodyModel& model,
                  const std::vector<BodyPose>& poses,
                  double fps,
                  BvhPoseFrame poses_frame = BvhPoseFrame::kCamera);

}  // namespace vmocap
