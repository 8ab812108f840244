// The 16 body parts and the 20 landmarks of the contract (../shared/docs/CONTRACT.md), by the
// subject's own left and right. Indices are stable: files and arrays use them.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace vmocap {

// The 16 rigid parts of the body model, in tree order (every parent precedes its children).
enum class Part : int {
  kWaist = 0,
  kChest,
  kNeck,
  kHead,
  kLUpperArm,
  kLForearm,
  kLHand,
  kRUpperArm,
  kRForearm,
  kRHand,
  kLThigh,
  kLShin,
  kLFoot,
  kRThigh,
  kRShin,
  kRFoot,
};
inline constexpr int kNumParts = 16;

// The 20 landmarks of the contract.
enum class Landmark : int {
  kHeadTop = 0,
  kNeck,
  kChest,
  kPelvis,
  kLShoulder,
  kLElbow,
  kLWrist,
  kLHandTip,
  kLHip,
  kLKnee,
  kLAnkle,
  kLToe,
  kRShoulder,
  kRElbow,
  kRWrist,
  kRHandTip,
  kRHip,
  kRKnee,
  kRAnkle,
  kRToe,
};
inline constexpr int kNumLandmarks = 20;

// The 12 limb joints the 3D errors (PA-MPJPE, root-aligned MPJPE) are measured over.
inline constexpr std::array<Landmark, 12> kLimbJoints = {Landmark::kLShoulder,
                                                         Landmark::kRShoulder,
                                                         Landmark::kLElbow,
                                                         Landmark::kRElbow,
                                                         Landmark::kLWrist,
                                                         Landmark::kRWrist,
                                                         Landmark::kLHip,
                                                         Landmark::kRHip,
                                                         Landmark::kLKnee,
                                                         Landmark::kRKnee,
                                                         Landmark::kLAnkle,
                                                         Landmark::kRAnkle};

// Returns the parent of `part`, or std::nullopt for the root (Waist).
std::optional<Part> ParentOf(Part part);
// Returns the contract name of a part ("waist", "l_upper_arm", ...).
const std::string& PartName(Part part);
// Returns the part with contract name `name`, or std::nullopt.
std::optional<Part> PartFromName(std::string_view name);
// Returns the contract name of a landmark ("head_top", "l_wrist", ...).
const std::string& LandmarkName(Landmark landmark);
// Returns the landmark with contract name `name`, or std::nullopt.
std::optional<Landmark> LandmarkFromName(std::string_view name);
// Returns the same landmark on the other side (l_wrist <-> r_wrist); centre landmarks map to
// themselves.
Landmark MirrorLandmark(Landmark landmark);
// Returns the landmark at the end of a part's segment (head -> head_top, l_forearm -> l_wrist,
// ...).
std::optional<Landmark> LandmarkAtPartEnd(Part part);  // nullopt for the neck (its end is unmarked)
// Returns the landmark at a part's joint with its parent (waist -> pelvis, l_forearm -> l_elbow,
// ...).
std::optional<Landmark> LandmarkAtPartJoint(Part part);  // nullopt for the head

constexpr int Index(Part part) { return static_cast<int>(part); }
constexpr int Index(Landmark landmark) { return static_cast<int>(landmark); }
// Whether `landmark` lies on the body's midline: head_top, neck, chest, pelvis (the first four).
constexpr bool OnMidline(Landmark landmark) {
  return Index(landmark) < Index(Landmark::kLShoulder);
}
constexpr Part PartAt(int index) { return static_cast<Part>(index); }

// Adds each part's value into its ancestors' (indexed by Part), so that each entry becomes the sum
// over the part's subtree (parts are ordered parents first).
template <typename T>
void SumOverSubtrees(std::array<T, kNumParts>* per_part) {
  for (int i = kNumParts - 1; i > 0; --i)
    (*per_part)[Index(*ParentOf(PartAt(i)))] += (*per_part)[i];
}
constexpr Landmark LandmarkAt(int index) { return static_cast<Landmark>(index); }

}  // namespace vmocap
