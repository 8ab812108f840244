#include "vmocap/editor/suggest.h"

#include <gtest/gtest.h>

namespace vmocap::editor {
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

TEST(SuggestKeyframes, WorstFirstSpacedApartAndAwayFromKeyframes) {
  //                                  10   11   12   13   14   15   16   17   18   19   20
  const MotionFile m = WithConfidence({0.9, 0.8, 0.2, 0.3, 0.9, 0.9, 0.5, 0.9, 0.1, 0.9, 0.95});
  // 18 is worst, then 12; 13 is too near 12; then 16; 11 is too near 12; of the 0.9 ties the
  // earliest far enough go first: 10, then 14.
  EXPECT_EQ(SuggestKeyframes(m, {}, 5, 2), (std::vector<int>{18, 12, 16, 10, 14}));
  EXPECT_EQ(SuggestKeyframes(m, {}, 2, 2), (std::vector<int>{18, 12}));
  // A keyframe at 19 rules out 18 (and 17, 20) at spacing 2.
  EXPECT_EQ(SuggestKeyframes(m, {19}, 2, 2), (std::vector<int>{12, 16}));
}

TEST(SuggestKeyframes, ResidualRanksFramesWithoutConfidenceAfterTheOthers) {
  MotionFile m = WithConfidence({0.7, -1, -1, 0.6});
  m.frames[1].residual = 9.0;
  m.frames[2].residual = 12.0;
  EXPECT_EQ(SuggestKeyframes(m, {}, 4, 1), (std::vector<int>{13, 10, 12, 11}));
}

TEST(SuggestKeyframes, NothingToSuggestWithoutFigures) {
  EXPECT_TRUE(SuggestKeyframes(WithConfidence({-1, -1, -1}), {}, 3, 1).empty());
  EXPECT_TRUE(SuggestKeyframes(MotionFile{}, {}, 3, 1).empty());
}

}  // namespace
}  // namespace vmocap::editor
