// Tests of the detector runs kept between runs (detect_run.h): the key and the cache.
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

DetectionsFile Detections(int frames) {
  DetectionsFile d;
  d.video = "clip.mp4";
  d.width = 64;
  d.height = 48;
  d.detector = "mediapipe-pose";
  d.package = "@mediapipe/pose@test";
  d.model = "full";
  for (int f = 0; f < frames; ++f) {
    FrameDetection frame;
    frame.frame = f;
    frame.joints[Index(Landmark::kLWrist)] = DetectedPoint{Eigen::Vector2d(f + 0.25, 7), 0.5};
    d.frames.push_back(frame);
  }
  return d;
}

TEST_F(DetectionKeyTest, TheCacheGivesBackTheRunOfTheKeyOnly) {
  const VideoSource source(video_);
  const DetectionKey a = KeyOfDetection(source, TrackDetectOptions(Keys({0, 9})), 9);
  const DetectionKey b = KeyOfDetection(source, TrackDetectOptions(Keys({0, 5})), 9);
  const DetectionCache cache(dir_ / "cache");
  EXPECT_FALSE(cache.Find(a));  // no folder yet
  cache.Keep(a, Detections(10));
  const std::optional<DetectionsFile> found = cache.Find(a);
  ASSERT_TRUE(found);
  EXPECT_EQ(DetectionsToJson(*found), DetectionsToJson(Detections(10)));
  EXPECT_FALSE(cache.Find(b));
  cache.Keep(b, Detections(6));
  EXPECT_EQ(cache.Find(b)->frames.size(), 6u);
  EXPECT_EQ(cache.Find(a)->frames.size(), 10u);  // both kept
  // A file cut short is no run (and a new run replaces it).
  for (const auto& entry : fs::directory_iterator(dir_ / "cache"))
    fs::resize_file(entry.path(), 20);
  EXPECT_FALSE(cache.Find(a));
  EXPECT_FALSE(cache.Find(b));
}

TEST_F(DetectionKeyTest, TheCacheKeepsTheMostRecentlyUsedRuns) {
  const VideoSource source(video_);
  const DetectionCache cache(dir_ / "cache", 2);
  std::vector<DetectionKey> keys;
  for (int last : {3, 4, 5}) {
    keys.push_back(KeyOfDetection(source, TrackDetectOptions(Keys({0, last})), 9));
    cache.Keep(keys.back(), Detections(last + 1));
    // Every run kept so far an hour older: the order of use is strict on any file system.
    for (const auto& entry : fs::directory_iterator(dir_ / "cache"))
      fs::last_write_time(entry.path(), fs::last_write_time(entry.path()) - std::chrono::hours(1));
  }
  EXPECT_FALSE(cache.Find(keys[0]));  // the oldest of three went
  EXPECT_TRUE(cache.Find(keys[1]));
  EXPECT_TRUE(cache.Find(keys[2]));
}

// MediaPipe's extra landmarks become the observations' head middle (the ears'), nose and knuckles.
TEST(Observations, TakeTheHeadTheNoseAndTheKnucklesFromTheDetectorsOtherLandmarks) {
  DetectionsFile detections;
  FrameDetection frame;
  frame.frame = 7;
  frame.joints[Index(Landmark::kLWrist)] = DetectedPoint{Eigen::Vector2d(10, 20), 0.9};
  frame.extra_joints["left_ear"] = DetectedPoint{Eigen::Vector2d(100, 50), 0.8};
  frame.extra_joints["right_ear"] = DetectedPoint{Eigen::Vector2d(120, 54), 0.6};
  frame.extra_joints["nose"] = DetectedPoint{Eigen::Vector2d(108, 60), 0.95};
  frame.extra_joints["left_index"] = DetectedPoint{Eigen::Vector2d(30, 40), 0.7};
  frame.extra_joints["left_pinky"] = DetectedPoint{Eigen::Vector2d(34, 44), 0.5};
  detections.frames = {frame, FrameDetection{}};
  detections.frames[1].frame = 8;
  const std::vector<LandmarkObservation> o = Observations(detections);
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].frame, 7);
  ASSERT_TRUE(o[0].head && o[0].nose && o[0].joints[Index(Landmark::kLHandTip)]);
  EXPECT_EQ(o[0].head->pixel, Eigen::Vector2d(110, 52));
  EXPECT_EQ(o[0].head->score, 0.6);
  EXPECT_EQ(o[0].nose->pixel, Eigen::Vector2d(108, 60));
  EXPECT_EQ(o[0].nose->score, 0.95);
  EXPECT_EQ(o[0].joints[Index(Landmark::kLHandTip)]->pixel, Eigen::Vector2d(32, 42));
  EXPECT_EQ(o[0].joints[Index(Landmark::kLHandTip)]->score, 0.5);
  EXPECT_FALSE(o[0].joints[Index(Landmark::kRHandTip)]);
  EXPECT_EQ(o[0].joints[Index(Landmark::kLWrist)]->pixel, Eigen::Vector2d(10, 20));
  EXPECT_FALSE(o[1].head || o[1].nose);
}

}  // namespace
}  // namespace vmocap::cli
