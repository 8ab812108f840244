#include "vmocap/video/video_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/video/video_io_internal.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

fs::path TempDir() {
  const fs::path d =
      fs::temp_directory_path() / ("vmocap_video_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Frame i is a gradient with a bright square at x = 10 + 8 i, so frames can be told apart after
// coding.
cv::Mat TestFrame(int i) {
  cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(40, 40, 40));
  frame(cv::Rect(10 + 8 * i, 40, 24, 24)).setTo(cv::Scalar(230, 230, 230));
  return frame;
}

int SquareX(const cv::Mat& frame) {
  for (int x = 0; x < frame.cols; ++x) {
    if (frame.at<cv::Vec3b>(52, x)[1] > 140) return x;
  }
  return -1;
}

TEST(Video, WriteReadRoundTripWithSeeking) {
  const fs::path dir = TempDir();
  const fs::path path = dir / "clip.mp4";
  {
    VideoWriter writer(path, 160, 120, 25.0);
    for (int i = 0; i < 12; ++i) writer.Write(TestFrame(i));
    writer.Close();
  }
  VideoReader reader(path);
  EXPECT_EQ(reader.num_frames(), 12);
  EXPECT_EQ(reader.width(), 160);
  EXPECT_NEAR(reader.fps(), 25.0, 1e-6);
  cv::Mat frame;
  for (int i : {0, 1, 2, 7, 3, 11}) {
    reader.Read(i, &frame);
    EXPECT_NEAR(SquareX(frame), 10 + 8 * i, 1) << "frame " << i;
  }
  EXPECT_THROW(reader.Read(12, &frame), InputError);
  fs::remove_all(dir);
}

TEST(Video, UnfinishedWriterLeavesNothing) {
  const fs::path dir = TempDir();
  {
    VideoWriter writer(dir / "partial.mp4", 160, 120, 25.0);
    writer.Write(TestFrame(0));
  }
  EXPECT_TRUE(fs::is_empty(dir));
  fs::remove_all(dir);
}

TEST(Video, UnreadableVideoIsInputError) {
  const fs::path dir = TempDir();
  std::ofstream(dir / "junk.mp4") << "this is not a video";
  EXPECT_THROW(VideoReader(dir / "junk.mp4"), InputError);
  EXPECT_THROW(VideoReader(dir / "missing.mp4"), InputError);
  fs::remove_all(dir);
}

// Returns the message of the InputError that opening `source` throws ("" when none).
std::string OpenError(const VideoSource& source) {
  try {
    VideoReader reader(source);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Writes TestFrame(i) as dir/NAME for each name.
void WriteImages(const fs::path& dir, const std::vector<std::pair<int, std::string>>& frames) {
  fs::create_directories(dir);
  for (const auto& [i, name] : frames)
    ASSERT_TRUE(cv::imwrite((dir / name).string(), TestFrame(i)));
}

TEST(Video, ImageFolderInNumericOrder) {
  const fs::path dir = TempDir() / "imgs";
  // 10 sorts before 9 by name, after it by number; other files are ignored.
  WriteImages(dir, {{0, "f8.png"}, {1, "f9.png"}, {2, "f10.png"}, {3, "f11.png"}});
  std::ofstream(dir / "notes.txt") << "not an image";
  VideoReader reader(VideoSource(dir.string() + "/", 24));
  EXPECT_EQ(reader.num_frames(), 4);
  EXPECT_EQ(reader.width(), 160);
  EXPECT_EQ(reader.height(), 120);
  EXPECT_DOUBLE_EQ(reader.fps(), 24);
  EXPECT_EQ(reader.name(), "imgs");
  cv::Mat frame;
  for (int i : {3, 0, 2, 1}) {
    reader.Read(i, &frame);
    EXPECT_EQ(SquareX(frame), 10 + 8 * i) << "frame " << i;
  }
  fs::remove_all(dir.parent_path());
}

TEST(Video, ImagePatternTakesOnlyItsNames) {
  const fs::path dir = TempDir();
  WriteImages(dir,
              {{0, "0001.jpg"}, {1, "0002.jpg"}, {2, "0003.jpg"}, {5, "7.jpg"}, {6, "x0004.jpg"}});
  VideoReader reader(VideoSource(dir / "%04d.jpg", 30));
  EXPECT_EQ(reader.num_frames(), 3);
  EXPECT_EQ(reader.name(), "%04d.jpg");
  cv::Mat frame;
  reader.Read(2, &frame);
  EXPECT_NEAR(SquareX(frame), 10 + 8 * 2, 1);
  fs::remove_all(dir);
}

TEST(Video, ImageSequenceErrorsNameTheProblem) {
  const fs::path dir = TempDir();
  const fs::path empty = dir / "empty", gap = dir / "gap", sizes = dir / "sizes",
                 mixed = dir / "mixed";
  fs::create_directories(empty);
  std::ofstream(empty / "readme.txt") << "no images";
  EXPECT_NE(OpenError({empty, 30}).find("holds no images"), std::string::npos)
      << OpenError({empty, 30});
  WriteImages(gap, {{0, "a_01.png"}, {1, "a_02.png"}, {2, "a_04.png"}});
  EXPECT_NE(OpenError({gap, 30}).find("no image numbered 3 (between a_02.png and a_04.png)"),
            std::string::npos)
      << OpenError({gap, 30});
  EXPECT_NE(OpenError({gap / "a_%02d.png", 30}).find("no image numbered 3"), std::string::npos);
  WriteImages(sizes, {{0, "1.png"}, {1, "2.png"}});
  ASSERT_TRUE(cv::imwrite((sizes / "3.png").string(), cv::Mat(60, 80, CV_8UC3, cv::Scalar(0))));
  EXPECT_NE(OpenError({sizes, 30}).find("3.png: is 80x60, expected the first image's size 160x120"),
            std::string::npos)
      << OpenError({sizes, 30});
  WriteImages(mixed, {{0, "a1.png"}, {1, "b2.png"}});
  EXPECT_NE(OpenError({mixed, 30}).find("b2.png: is not named like a1.png"), std::string::npos)
      << OpenError({mixed, 30});
  WriteImages(dir / "dup", {{0, "a1.png"}, {1, "a01.png"}});
  EXPECT_NE(OpenError({dir / "dup", 30}).find("a1.png: has the number of a01.png (1)"),
            std::string::npos)
      << OpenError({dir / "dup", 30});
  // A pattern takes only the names it prints: a01.png is not "a%d.png" of 1.
  EXPECT_EQ(OpenError({dir / "dup" / "a%d.png", 30}), "");
  EXPECT_NE(OpenError({mixed / "a%x.png", 30}).find("no such video file"), std::string::npos);
  EXPECT_NE(OpenError({mixed / "a%d%d.png", 30}).find("expected one %d or %0Nd"),
            std::string::npos);
  EXPECT_NE(OpenError({dir / "none" / "%04d.png", 30}).find("no such folder"), std::string::npos);
  // The frame rate: required for images, refused for a video.
  EXPECT_NE(OpenError({sizes}).find("--fps: images carry no frame rate"), std::string::npos)
      << OpenError({sizes});
  EXPECT_NE(OpenError({sizes, -1}).find("--fps"), std::string::npos);
  {
    VideoWriter writer(dir / "clip.mp4", 160, 120, 25.0);
    writer.Write(TestFrame(0));
    writer.Close();
  }
  EXPECT_NE(OpenError({dir / "clip.mp4", 30}).find("--fps: is a video file"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Video, FrameTimingFindsTheFarthestOffBeatFrame) {
  // Constant 30 fps with millisecond rounding, the last two frames without a timestamp: on the
  // beat.
  std::vector<double> times;
  for (int i = 0; i < 90; ++i) times.push_back(std::round(1000.0 * i / 30));
  times.push_back(0);
  times.push_back(0);
  EXPECT_EQ(MeasureFrameTiming(times, 30).off_beat_frame, -1);
  // Every timestamp 50 ms late (a stream starting late): on the beat.
  std::vector<double> late;
  for (int i = 0; i < 30; ++i) late.push_back(50 + 1000.0 * i / 30);
  EXPECT_EQ(MeasureFrameTiming(late, 30).off_beat_frame, -1);
  // 30 fps, then 15 fps from frame 30: the last frame is 29 frames late.
  times.clear();
  for (int i = 0; i < 60; ++i)
    times.push_back(i < 30 ? 1000.0 * i / 30 : 1000 + 1000.0 * (i - 30) / 15);
  FrameTiming timing = MeasureFrameTiming(times, 30);
  EXPECT_EQ(timing.off_beat_frame, 59);
  EXPECT_NEAR(timing.off_beat_frames, 29.0, 1e-9);
  EXPECT_NEAR(timing.fast_fps, 30, 1e-9);
  // One dropped frame at 25 fps (frames 0-2 early against the median); timestamps of 25 fps at a
  // nominal 30: the ends are off, the earliest of equals reported.
  timing = MeasureFrameTiming({0, 40, 80, 160, 200, 240, 280}, 25);
  EXPECT_EQ(timing.off_beat_frame, 0);
  EXPECT_NEAR(timing.off_beat_frames, -1.0, 1e-9);
  timing = MeasureFrameTiming({0, 40, 80, 120, 160, 200, 240}, 30);
  EXPECT_EQ(timing.off_beat_frame, 0);
  EXPECT_NEAR(timing.off_beat_frames, -0.6, 1e-9);
  EXPECT_EQ(MeasureFrameTiming({0, 0, 0, 0}, 30).off_beat_frame, -1);
}

}  // namespace
}  // namespace vmocap
