#include "vmocap/core/landmarks.h"

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

const std::array<std::string, kNumParts> kPartNames = {"waist",
                                                       "chest",
                                                       "neck",
                                                       "head",
                                                       "l_upper_arm",
                                                       "l_forearm",
                                                       "l_hand",
                                                       "r_upper_arm",
                                                       "r_forearm",
                                                       "r_hand",
                                                       "l_thigh",
                                                       "l_shin",
                                                       "l_foot",
                                                       "r_thigh",
                                                       "r_shin",
                                                       "r_foot"};

const std::array<std::string, kNumLandmarks> kLandmarkNames = {
    "head_top",   "neck",       "chest",  "pelvis",  "l_shoulder", "l_elbow",    "l_wrist",
    "l_hand_tip", "l_hip",      "l_knee", "l_ankle", "l_toe",      "r_shoulder", "r_elbow",
    "r_wrist",    "r_hand_tip", "r_hip",  "r_knee",  "r_ankle",    "r_toe"};

constexpr std::array<int, kNumParts> kParent = {
    -1, 0, 1, 2, 1, 4, 5, 1, 7, 8, 0, 10, 11, 0, 13, 14};

// Landmarks at each part's joint and end.
// The neck's end and the head's joint (the base of the skull) carry no landmark.
constexpr int kNone = -1;
constexpr std::array<int, kNumParts> kJointLandmark = {Index(Landmark::kPelvis),
                                                       Index(Landmark::kChest),
                                                       Index(Landmark::kNeck),
                                                       kNone,
                                                       Index(Landmark::kLShoulder),
                                                       Index(Landmark::kLElbow),
                                                       Index(Landmark::kLWrist),
                                                       Index(Landmark::kRShoulder),
                                                       Index(Landmark::kRElbow),
                                                       Index(Landmark::kRWrist),
                                                       Index(Landmark::kLHip),
                                                       Index(Landmark::kLKnee),
                                                       Index(Landmark::kLAnkle),
                                                       Index(Landmark::kRHip),
                                                       Index(Landmark::kRKnee),
                                                       Index(Landmark::kRAnkle)};
constexpr std::array<int, kNumParts> kEndLandmark = {Index(Landmark::kChest),
                                                     Index(Landmark::kNeck),
                                                     kNone,
                                                     Index(Landmark::kHeadTop),
                                                     Index(Landmark::kLElbow),
                                                     Index(Landmark::kLWrist),
                                                     Index(Landmark::kLHandTip),
                                                     Index(Landmark::kRElbow),
                                                     Index(Landmark::kRWrist),
                                                     Index(Landmark::kRHandTip),
                                                     Index(Landmark::kLKnee),
                                                     Index(Landmark::kLAnkle),
                                                     Index(Landmark::kLToe),
                                                     Index(Landmark::kRKnee),
                                                     Index(Landmark::kRAnkle),
                                                     Index(Landmark::kRToe)};

}  // namespace

std::optional<Part> ParentOf(Part part) {
  const int p = kParent[Index(part)];
  if (p < 0) return std::nullopt;
  return PartAt(p);
}

const std::string& PartName(Part part) { return kPartNames[Index(part)]; }

std::optional<Part> PartFromName(std::string_view name) {
  for (int i = 0; i < kNumParts; ++i) {
    if (kPartNames[i] == name) return PartAt(i);
  }
  return std::nullopt;
}

const std::string& LandmarkName(Landmark landmark) { return kLandmarkNames[Index(landmark)]; }

std::optional<Landmark> LandmarkFromName(std::string_view name) {
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (kLandmarkNames[i] == name) return LandmarkAt(i);
  }
  return std::nullopt;
}

Landmark MirrorLandmark(Landmark landmark) {
  if (OnMidline(landmark)) return landmark;
  const int i = Index(landmark);
  if (i < Index(Landmark::kRShoulder)) return LandmarkAt(i + 8);
  return LandmarkAt(i - 8);
}

std::optional<Landmark> LandmarkAtPartEnd(Part part) {
  const int i = kEndLandmark[Index(part)];
  return i == kNone ? std::nullopt : std::optional<Landmark>(LandmarkAt(i));
}
std::optional<Landmark> LandmarkAtPartJoint(Part part) {
  const int i = kJointLandmark[Index(part)];
  return i == kNone ? std::nullopt : std::optional<Landmark>(LandmarkAt(i));
}

}  // namespace vmocap
