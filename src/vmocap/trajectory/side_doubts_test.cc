// Tests of the detector's sides: limbs keyed on the other side from the detector's (the side
// doubts), and the detector's frames relabelled between keyframes (MatchSides).
#include "vmocap/trajectory/side_doubts.h"

#include <gtest/gtest.h>

#include "vmocap/trajectory/testing/walk_scene.h"

namespace vmocap {
namespace {

constexpr int kFrames = 31;

// A side-view walk, its detections exact in every frame, keyframes at frames 5 and 25 (the limbs
// apart there); the body about 150 px tall.
struct Scene {
  BodyModel model{BodyDimensions::ForHeight(1.7)};
  PinholeCamera camera = PinholeCamera::Default(320, 240);
  std::vector<FittedKeyframe> keyframes;
  std::vector<std::optional<DetectedLandmarks>> detected;
  double body_px = 0;

  Scene() {
    for (int f = 0; f < kFrames; ++f) {
      const auto pixels = LandmarkPixels(model, camera, testing::WalkPose(f, kFrames));
      DetectedLandmarks d;
      for (int i = 0; i < kNumLandmarks; ++i) d[i] = ObservedLandmark{pixels[i], 0.9, std::nullopt};
      detected.push_back(d);
    }
    for (int f : {5, 25})
      keyframes.push_back(testing::ExactKeyframe(model, camera, f, testing::WalkPose(f, kFrames)));
    const auto& p = keyframes[0].pixel;
    body_px = p[Index(Landmark::kRToe)].y() - p[Index(Landmark::kHeadTop)].y();
  }
  std::vector<KeyframeSideDoubt> Doubts(double min_score = 0) const {
    return KeyframeSideDoubts(keyframes, detected, 0, body_px, min_score);
  }
};

template <typename Joints>
void Swap(Joints& joints, const std::vector<Landmark>& left) {
  for (Landmark l : left) std::swap(joints[Index(l)], joints[Index(MirrorLandmark(l))]);
}

const std::vector<Landmark> kLeg = {Landmark::kLKnee, Landmark::kLAnkle, Landmark::kLToe};
const std::vector<Landmark> kArm = {Landmark::kLElbow, Landmark::kLWrist};

TEST(KeyframeSideDoubts, NamesTheLimbsKeyedOnTheOtherSide) {
  Scene scene;
  ASSERT_GT(scene.body_px, 100);
  EXPECT_TRUE(scene.Doubts().empty());
  Swap(scene.keyframes[0].pixel, kLeg);
  Swap(scene.keyframes[1].pixel, kArm);
  const std::vector<KeyframeSideDoubt> found = scene.Doubts();
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].frame, 5);
  EXPECT_TRUE(found[0].legs);
  EXPECT_EQ(found[1].frame, 25);
  EXPECT_FALSE(found[1].legs);
  for (const KeyframeSideDoubt& d : found) {
    EXPECT_LT(d.swapped_px, 1e-6);  // exact detections
    EXPECT_GT(d.keyed_px, 0.05 * scene.body_px);
  }
  // Detections scored below min_score are not used: nothing to compare.
  EXPECT_TRUE(scene.Doubts(0.95).empty());
}

TEST(KeyframeSideDoubts, LeavesTheTrunkCloseLimbsAndSingleLandmarksAlone) {
  // Only the far joints count: the hips alone swapped raise no doubt.
  Scene hips;
  Swap(hips.keyframes[0].pixel, {Landmark::kLHip});
  EXPECT_TRUE(hips.Doubts().empty());
  // Limbs swapped where they are within 5% of the body's height of each other: the body taken as
  // 40 times taller, the same swap is no doubt.
  Scene close;
  Swap(close.keyframes[0].pixel, kLeg);
  close.body_px *= 40;
  EXPECT_TRUE(close.Doubts().empty());
  // One keyed landmark of the pair is too few.
  Scene one;
  Swap(one.keyframes[0].pixel, kLeg);
  for (Landmark l : kLeg) one.keyframes[0].measured[Index(MirrorLandmark(l))] = false;
  one.keyframes[0].measured[Index(Landmark::kLKnee)] = false;
  one.keyframes[0].measured[Index(Landmark::kLAnkle)] = false;
  EXPECT_TRUE(one.Doubts().empty());  // the left toe alone
  one.keyframes[0].measured[Index(Landmark::kLAnkle)] = true;
  EXPECT_EQ(one.Doubts().size(), 1u);  // the left ankle and toe
}

TEST(KeyframeSideDoubts, ADetectorFlippingTheKeyframesFrameAloneIsItsOwnError) {
  Scene scene;
  Swap(*scene.detected[25], kLeg);
  EXPECT_TRUE(scene.Doubts().empty());
  // Seeing them so in the frames either side too, it doubts the keys.
  for (int f : {24, 26}) Swap(*scene.detected[f], kLeg);
  const std::vector<KeyframeSideDoubt> consistent = scene.Doubts();
  ASSERT_EQ(consistent.size(), 1u);
  EXPECT_EQ(consistent[0].frame, 25);
  EXPECT_TRUE(consistent[0].legs);
  // Neighbours undetected within 4 frames (a sparse detector run): the keyframe's frame alone.
  Scene sparse;
  Swap(*sparse.detected[25], kLeg);
  for (int f = 21; f <= 29; ++f)
    if (f != 25) sparse.detected[f].reset();
  EXPECT_EQ(sparse.Doubts().size(), 1u);
}

// The detector swaps the legs in three frames between the keyframes where they are well apart:
// MatchSides swaps those three back and no other, from either keyframe alone or both; the arms,
// never swapped, stay.
TEST(MatchSides, SwapsBackTheFramesTheDetectorSwapped) {
  const Scene scene;
  std::vector<int> apart;
  for (int f = 6; f < 25; ++f) {
    const auto& d = *scene.detected[f];
    if ((d[Index(Landmark::kLAnkle)]->pixel - d[Index(Landmark::kRAnkle)]->pixel).norm() >
        0.15 * scene.body_px)
      apart.push_back(f);
  }
  // Three frames with two apart frames on either side (a clear labelling around them).
  std::vector<int> swapped;
  for (size_t k = 2; k + 4 < apart.size() && swapped.empty(); ++k)
    if (apart[k + 4] - apart[k - 2] == 6) swapped = {apart[k], apart[k + 1], apart[k + 2]};
  ASSERT_EQ(swapped.size(), 3u);
  const std::vector<Landmark> leg = {
      Landmark::kLHip, Landmark::kLKnee, Landmark::kLAnkle, Landmark::kLToe};
  const auto* first = &scene.keyframes[0].pixel;
  const auto* last = &scene.keyframes[1].pixel;
  for (const auto& [start, end] : {std::pair{first, last}, {first, nullptr}, {nullptr, last}}) {
    std::vector<std::optional<DetectedLandmarks>> detected = scene.detected;
    for (int f : swapped) Swap(*detected[f], leg);
    std::vector<DetectedLandmarks*> frames;
    for (int f = 6; f < 25; ++f) frames.push_back(&*detected[f]);
    EXPECT_EQ(MatchSides(LimbPair::kLegs, start, end, scene.body_px, 0.05, frames), 3);
    EXPECT_EQ(MatchSides(LimbPair::kArms, start, end, scene.body_px, 0.05, frames), 0);
    for (int f = 6; f < 25; ++f)
      for (int i = 0; i < kNumLandmarks; ++i)
        EXPECT_EQ((*detected[f])[i]->pixel, (*scene.detected[f])[i]->pixel) << f << " " << i;
  }
}

}  // namespace
}  // namespace vmocap
