// SuggestKeyframes on hand-made confidence and residual profiles.
#include "vmocap/eval/suggest.h"

#include <gtest/gtest.h>

namespace vmocap {
namespace {

MotionFile WithConfidence(const std::vector<double>& confidence) {
  MotionFile motion;
  for (size_t i = 0; i < confidence.size(); ++i) {
    MotionFrame f;
    f.frame = static_cast<int>(i) + 10;
    if (confidence[i] >= 0) f.confidence = confidence[i];
    motion.frames.push_back(f);
  }
  return motion;
}

TEST(SuggestKeyframes, AnEvenlyPoorIntervalIsSplitInTheMiddle) {
  // Frames 10..30, keyed at both ends, all equally poor: the middle first, then the middles of the
  // two halves (equal gains: the earlier first).
  const MotionFile m = WithConfidence(std::vector<double>(21, 0.5));
  EXPECT_EQ(SuggestKeyframes(m, {10, 30}, 3, 2), (std::vector<int>{20, 15, 25}));
  EXPECT_EQ(SuggestKeyframes(m, {10, 30}, 1, 2), (std::vector<int>{20}));
  // A keyframe already in the middle: the halves' middles.
  EXPECT_EQ(SuggestKeyframes(m, {10, 20, 30}, 2, 2), (std::vector<int>{15, 25}));
}

TEST(SuggestKeyframes, APoorStretchOutweighsOneWorseFrameNearAKeyframe) {
  // Frames 0..40 keyed at both ends: frame 3 is the single worst, frames 24..32 are poor. Keying 3
  // would fix little (frame 0 is a keyframe); the suggestion lands inside the stretch.
  std::vector<double> confidence(41, 0.9);
  confidence[3] = 0.0;
  for (int f = 24; f <= 32; ++f) confidence[f] = 0.2;
  MotionFile m = WithConfidence(confidence);
  for (size_t i = 0; i < m.frames.size(); ++i) m.frames[i].frame = static_cast<int>(i);
  EXPECT_EQ(SuggestKeyframes(m, {0, 40}, 3, 3), (std::vector<int>{27, 13, 31}));
  // Spacing 12 from the keyframes and from each other leaves room for two.
  EXPECT_EQ(SuggestKeyframes(m, {0, 40}, 10, 12), (std::vector<int>{27, 13}));
}

TEST(SuggestKeyframes, ResidualRatesFramesWithoutConfidence) {
  MotionFile m = WithConfidence({-1, -1, -1, -1, -1});
  for (size_t i = 0; i < m.frames.size(); ++i) m.frames[i].residual = i == 2 ? 10.0 : 1.0;
  // No keyframe in range: the frame the badness is heaviest around, then the nearer end.
  EXPECT_EQ(SuggestKeyframes(m, {}, 2, 1), (std::vector<int>{12, 10}));
}

TEST(SuggestKeyframes, NothingToSuggestWithoutFigures) {
  EXPECT_TRUE(SuggestKeyframes(WithConfidence({-1, -1, -1}), {}, 3, 1).empty());
  EXPECT_TRUE(SuggestKeyframes(MotionFile{}, {}, 3, 1).empty());
}

TEST(SuggestKeyframes, WhyNoSuggestionSaysWhatIsMissing) {
  EXPECT_NE(WhyNoSuggestion(WithConfidence({-1, -1, -1}), {}, 1).find("no per-frame confidence"),
            std::string::npos);
  // Frames 10..30 keyed at 10, 20, 30: none is 10 frames from a keyframe.
  const MotionFile poor = WithConfidence(std::vector<double>(21, 0.5));
  EXPECT_TRUE(SuggestKeyframes(poor, {10, 20, 30}, 3, 10).empty());
  EXPECT_EQ(WhyNoSuggestion(poor, {10, 20, 30}, 10),
            "every frame is within 9 frames of a keyframe (a suggestion is at least 10 from one): "
            "the clip is short or keyed densely");
  // Fully confident frames far from the keyframes.
  const MotionFile sure = WithConfidence(std::vector<double>(21, 1.0));
  EXPECT_TRUE(SuggestKeyframes(sure, {10, 30}, 3, 2).empty());
  EXPECT_NE(WhyNoSuggestion(sure, {10, 30}, 2).find("fully confident"), std::string::npos);
}

}  // namespace
}  // namespace vmocap
