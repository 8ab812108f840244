// BVH import onto the 16-part body model (docs/formats/bvh.md says the same at more length).
//
// ImportBvh maps a BVH of a human (CMU "3dsMax" and "MotionBuilder" joint names, FAIR / Mixamo-like
// names, and vmocap's own export, export/bvh_export.h) onto the body model by joint-name patterns,
// reads the up axis and the unit from the data, and returns a MotionClip in the scene frame of
// body/motion.h. The file format itself is bvh_file.h.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <string>

#include "vmocap/body/motion.h"
#include "vmocap/core/landmarks.h"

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
// along +x). fps = 1 / the file's Frame Time. Dimensions: segment lengths are the BVH joint
// distances averaged over the frames, widths are BodyDimensions::ForHeight proportions. Unit: the
// known unit that gives the rest pose the most adult-like height; where none is plausible the
// figure is scaled to the default height ("fitted"; the bounds are in docs/formats/bvh.md, BVH
// import). Throws InputError (file, line or joint, expectation) for a missing, unreadable,
// truncated or non-BVH file, NaN or infinite values, a frame with the wrong number of values, no
// frames, and a hierarchy without a recognisable human joint (it names which one).
MotionClip ImportBvh(const std::filesystem::path& path, BvhImportInfo* info = nullptr);

}  // namespace vmocap
