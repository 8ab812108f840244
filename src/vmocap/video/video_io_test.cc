#include "vmocap/video/video_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "vmocap/core/error.h"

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

}  // namespace
}  // namespace vmocap
