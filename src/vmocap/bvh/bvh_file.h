// The BVH file format itself (Biovision hierarchy): a parsed file (joint tree, channels, frame
// values), its reader with line-numbered errors, its writer, and plain forward kinematics in the
// file's own units and axes. bvh_import.h maps BVH onto the 16-part body model and
// export/bvh_export.h writes the model's motion through FormatBvh; this layer knows nothing of the
// body model.
//
// Conventions (those of Blender's importer and the CMU, MotionBuilder and FAIR files): a joint's
// local transform is translation then rotation; the rotation channels compose in the order listed,
// each about the joint's own (parent-rotated) axes, i.e. "Zrotation Xrotation Yrotation" is Rz * Rx
// * Ry; angles are in degrees. A joint's position channels replace its OFFSET on the axes they name
// (a root's OFFSET is normally zero). With every channel zero the figure is in its rest pose and
// every joint frame is parallel to the file's world axes.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace vmocap {

// Limits of a BVH file (docs/FORMATS.md, "Input limits"): larger files are bad input (InputError
// naming the line and the limit), refused before the work or memory they would take.
inline constexpr int kMaxBvhJoints = 10000;          // joints and End Sites
inline constexpr int kMaxBvhFrames = 1000000;        // 'Frames:'
inline constexpr long kMaxBvhFrameJoints = 5000000;  // frames x joints (import holds every pose)
inline constexpr double kMaxBvhValue = 1e7;          // |OFFSET| and |frame value|, file units
inline constexpr double kMaxBvhFrameTimeS = 60;      // 'Frame Time:', seconds

// One channel of a BVH joint.
enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

// A joint (or an End Site) of the hierarchy.
struct BvhJoint {
  std::string name;  // an End Site is named "<parent name>/End Site"
  int parent = -1;   // index into BvhFile::joints, -1 for the root
  bool end_site = false;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // in the parent's frame, file units
  std::vector<BvhChannel> channels;
  int first_channel = 0;  // column of channels[0] in a frame's values
  int line = 0;           // 1-based line of the joint's name in the file
};

// A whole BVH file. Joints are in file order, so every parent precedes its children.
struct BvhFile {
  std::vector<BvhJoint> joints;
  double frame_time_s = 1.0 / 30.0;
  int num_channels = 0;        // values per frame
  std::vector<double> values;  // num_frames() x num_channels, row-major; angles in degrees

  int num_frames() const {
    return num_channels == 0 ? 0 : static_cast<int>(values.size()) / num_channels;
  }
  const double* frame(int index) const {
    return values.data() + static_cast<size_t>(index) * num_channels;
  }
  // Returns the index of the joint named `name` (exact), or -1.
  int Find(const std::string& name) const;
};

// Returns the parsed file. `file_name` is only used in error messages. Throws InputError naming the
// file, the line and what was expected for: a text that does not start with HIERARCHY (a UTF-8
// byte order mark before it is skipped), an unknown keyword, a missing or non-numeric value, a
// truncated hierarchy or motion section, a frame line with the wrong number of values, NaN or
// infinite values, and a file beyond the kMaxBvh* limits.
BvhFile ParseBvh(const std::string& text, const std::string& file_name);
// Reads and parses `path` (InputError when missing or unreadable, as ParseBvh otherwise).
BvhFile ReadBvhFile(const std::filesystem::path& path);
// Returns the BVH text of `file`, tab-indented, values with 6 decimals.
std::string FormatBvh(const BvhFile& file);

// World placement of every joint for one frame, in file units and the file's world axes.
struct BvhWorldPose {
  std::vector<Eigen::Matrix3d> world_from_joint;  // rotation of each joint frame
  std::vector<Eigen::Vector3d> position;          // joint origin
};

// Fills `pose` for frame `frame` of `file`, or for the rest pose (every channel zero) when frame <
// 0.
void BvhForwardKinematics(const BvhFile& file, int frame, BvhWorldPose* pose);

}  // namespace vmocap
