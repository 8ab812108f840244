#include "vmocap/core/landmarks.h"

#include <gtest/gtest.h>

namespace vmocap {
namespace {

TEST(Landmarks, NamesRoundTrip) {
  for (int i = 0; i < kNumLandmarks; ++i) {
    EXPECT_EQ(LandmarkFromName(LandmarkName(LandmarkAt(i))), LandmarkAt(i));
  }
  for (int i = 0; i < kNumParts; ++i) EXPECT_EQ(PartFromName(PartName(PartAt(i))), PartAt(i));
  EXPECT_EQ(LandmarkFromName("l_hand"), std::nullopt);
  EXPECT_EQ(LandmarkName(Landmark::kRHandTip), "r_hand_tip");
}

TEST(Landmarks, TreeParentsPrecedeChildren) {
  EXPECT_EQ(ParentOf(Part::kWaist), std::nullopt);
  for (int i = 1; i < kNumParts; ++i) EXPECT_LT(Index(*ParentOf(PartAt(i))), i);
  EXPECT_EQ(ParentOf(Part::kLUpperArm), Part::kChest);
  EXPECT_EQ(ParentOf(Part::kRThigh), Part::kWaist);
}

TEST(Landmarks, MirrorAndPartEnds) {
  EXPECT_EQ(MirrorLandmark(Landmark::kLWrist), Landmark::kRWrist);
  EXPECT_EQ(MirrorLandmark(Landmark::kRToe), Landmark::kLToe);
  EXPECT_EQ(MirrorLandmark(Landmark::kNeck), Landmark::kNeck);
  EXPECT_EQ(LandmarkAtPartEnd(Part::kLForearm), Landmark::kLWrist);
  EXPECT_EQ(LandmarkAtPartJoint(Part::kRShin), Landmark::kRKnee);
  EXPECT_EQ(LandmarkAtPartEnd(Part::kNeck), std::nullopt);
}

}  // namespace
}  // namespace vmocap
