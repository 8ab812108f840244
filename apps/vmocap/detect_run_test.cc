// Tests of what the editor keeps of a detector run (detect_run.h): the key and the memo.
#include "detect_run.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

namespace vmocap::cli {
namespace {
namespace fs = std::filesystem;

class DetectionKeyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("vmocap_detection_key_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    video_ = dir_ / "clip.mp4";
    std::ofstream(video_) << "not decoded";
  }
  void TearDown() override { fs::remove_all(dir_); }
  KeysFile Keys(std::vector<int> frames) const {
    KeysFile keys;
    for (int f : frames) {
      Keyframe k;
      k.frame = f;
      keys.keyframes.push_back(k);
    }
    return keys;
  }
  fs::path dir_, video_;
};

LandmarkObservation At(int frame) {
  LandmarkObservation o;
  o.frame = frame;
  return o;
}

TEST_F(DetectionKeyTest, SameFramesModelAndFileGiveTheSameKey) {
  const VideoSource source(video_);
  const DetectionKey a = KeyOfDetection(source, TrackDetectOptions(Keys({0, 14, 39})), 39);
  // Another keyframe inside the range detects the same frames.
  EXPECT_EQ(a, KeyOfDetection(source, TrackDetectOptions(Keys({0, 20, 39})), 39));
  EXPECT_EQ(a.frames.size(), 40u);
  // Another range, another stride, another model, another size given to the detector.
  EXPECT_NE(a, KeyOfDetection(source, TrackDetectOptions(Keys({0, 38})), 39));
  EXPECT_NE(a, KeyOfDetection(source, TrackDetectOptions(Keys({0, 39}), 2), 39));
  EXPECT_NE(a, KeyOfDetection(source, TrackDetectOptions(Keys({0, 39}), 1, PoseModel::kHeavy), 39));
  DetectOptions smaller = TrackDetectOptions(Keys({0, 39}));
  smaller.max_side = 320;
  EXPECT_NE(a, KeyOfDetection(source, smaller, 39));
  // One keyframe: to the video's end, which the key follows.
  EXPECT_NE(KeyOfDetection(source, TrackDetectOptions(Keys({5})), 39),
            KeyOfDetection(source, TrackDetectOptions(Keys({5})), 40));
  // The file touched (its modification time alone) or rewritten (another size) is another video.
  fs::last_write_time(video_, fs::last_write_time(video_) + std::chrono::seconds(1));
  const DetectionKey touched = KeyOfDetection(source, TrackDetectOptions(Keys({0, 39})), 39);
  EXPECT_NE(a, touched);
  std::ofstream(video_) << "another clip, longer";
  EXPECT_NE(touched, KeyOfDetection(source, TrackDetectOptions(Keys({0, 39})), 39));
}

TEST_F(DetectionKeyTest, TheMemoGivesBackOnlyTheLastRunsLandmarks) {
  const VideoSource source(video_);
  const DetectionKey a = KeyOfDetection(source, TrackDetectOptions(Keys({0, 9})), 9);
  const DetectionKey b = KeyOfDetection(source, TrackDetectOptions(Keys({0, 5})), 9);
  DetectionMemo memo;
  EXPECT_FALSE(memo.Find(a));
  memo.Keep(a, {At(3)});
  ASSERT_TRUE(memo.Find(a));
  EXPECT_EQ(memo.Find(a)->front().frame, 3);
  EXPECT_FALSE(memo.Find(b));
  memo.Keep(b, {At(4), At(5)});
  EXPECT_FALSE(memo.Find(a));
  EXPECT_EQ(memo.Find(b)->size(), 2u);
}

}  // namespace
}  // namespace vmocap::cli
