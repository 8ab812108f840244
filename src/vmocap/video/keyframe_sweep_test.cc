// Tests of the keyframe-interval sweep: the intervals, frames decoded once and given in each pass's
// order, the same calls on one thread or two, progress and cancellation.
#include "vmocap/video/keyframe_sweep.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <thread>

namespace vmocap {
namespace {
namespace fs = std::filesystem;

TEST(KeyframeIntervals, CoverTheRangeFromTheNearestKeyframes) {
  EXPECT_EQ(KeyframesInRange(2, 20, {12, 30, 4, 12, 1}), (std::vector<int>{4, 12}));
  using I = SweepInterval;
  EXPECT_EQ(KeyframeIntervals(0, 20, {3, 4, 12}, true),
            (std::vector<I>{{0, 3, false, true}, {4, 12, true, true}, {12, 20, true, false}}));
  // Adjacent keyframes make an interval with no frame between them unless skipped.
  EXPECT_EQ(KeyframeIntervals(3, 12, {3, 4, 12}, false),
            (std::vector<I>{{3, 4, true, true}, {4, 12, true, true}}));
  EXPECT_EQ(KeyframeIntervals(5, 5, {5}, true), std::vector<I>{});
  EXPECT_EQ(KeyframeIntervals(0, 9, {}, true), std::vector<I>{});
  EXPECT_THROW(KeyframeIntervals(0, 9, {4, 2}, true), std::logic_error);
  EXPECT_EQ(SweepSteps(KeyframeIntervals(0, 20, {3, 4, 12}, true)), 3 + 2 * 8 + 8);
}

// A clip whose frame i shows a bright square at x = 10 + 8 i, so decoded frames can be told apart.
class SweepTest : public ::testing::Test {
 protected:
  static constexpr int kFrames = 14;
  void SetUp() override {
    path_ = fs::temp_directory_path() /
            ("vmocap_sweep_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".mp4");
    VideoWriter writer(path_, 160, 120, 25.0);
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(40, 40, 40));
      frame(cv::Rect(10 + 8 * i, 40, 24, 24)).setTo(cv::Scalar(230, 230, 230));
      writer.Write(frame);
    }
    writer.Close();
  }
  void TearDown() override { fs::remove(path_); }

  // The frame index a decoded frame shows.
  static int FrameIndex(const cv::Mat& bgr) {
    for (int x = 0; x < bgr.cols; ++x) {
      if (bgr.at<cv::Vec3b>(52, x)[1] > 140) return static_cast<int>(std::lround((x - 10) / 8.0));
    }
    return -1;
  }

  // What the passes saw: per direction, "s<frame>" for a start and the frame index of each step
  // with the frame it was given ("3=3"); the finished intervals; the decoded frames.
  struct Record {
    std::vector<std::string> forward, backward, finished;
    std::vector<int> decoded;
  };
  SweepPasses<int> Passes(Record* r) {
    SweepPasses<int> p;
    p.decode = [r](const cv::Mat& bgr, int* frame) {
      *frame = FrameIndex(bgr);
      r->decoded.push_back(*frame);
    };
    p.start_forward = [r](const SweepInterval& s, const int& key) {
      r->forward.push_back("s" + std::to_string(s.begin) + "=" + std::to_string(key));
    };
    p.step_forward = [r](int index, const int& frame) {
      r->forward.push_back(std::to_string(index) + "=" + std::to_string(frame));
    };
    p.start_backward = [r](const SweepInterval& s, const int& key) {
      r->backward.push_back("s" + std::to_string(s.end) + "=" + std::to_string(key));
    };
    p.step_backward = [r](int index, const int& frame) {
      r->backward.push_back(std::to_string(index) + "=" + std::to_string(frame));
    };
    p.finish = [r](const SweepInterval& s) {
      r->finished.push_back(std::to_string(s.begin) + ".." + std::to_string(s.end));
    };
    return p;
  }

  fs::path path_;
};

TEST_F(SweepTest, EachFrameIsDecodedOnceAndGivenInEachPassesOrder) {
  const std::vector<SweepInterval> intervals = KeyframeIntervals(1, 13, {3, 4, 8}, true);
  Record sequential, parallel;
  for (bool at_once : {false, true}) {
    Record& r = at_once ? parallel : sequential;
    VideoReader video(path_);
    std::vector<int> progress;
    SweepIntervals<int>(video, intervals, Passes(&r), at_once, [&](int done, int total) {
      progress.push_back(done);
      EXPECT_EQ(total, 2 + 2 * 4 + 5);
    });
    ASSERT_EQ(progress.size(), 15u);
    for (size_t i = 0; i < progress.size(); ++i) EXPECT_EQ(progress[i], int(i) + 1);
  }
  for (const Record* r : {&sequential, &parallel}) {
    EXPECT_EQ(r->decoded, (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13}));
    EXPECT_EQ(r->forward,
              (std::vector<std::string>{"s4=4",
                                        "5=5",
                                        "6=6",
                                        "7=7",
                                        "8=8",
                                        "s8=8",
                                        "9=9",
                                        "10=10",
                                        "11=11",
                                        "12=12",
                                        "13=13"}));
    EXPECT_EQ(r->backward,
              (std::vector<std::string>{"s3=3", "2=2", "1=1", "s8=8", "7=7", "6=6", "5=5", "4=4"}));
    EXPECT_EQ(r->finished, (std::vector<std::string>{"1..3", "4..8", "8..13"}));
  }
}

TEST_F(SweepTest, AFailingPassStopsTheOtherAndItsExceptionComesOut) {
  const std::vector<SweepInterval> intervals = {{0, kFrames - 1, true, true}};
  struct Cancel {};
  for (bool at_once : {false, true}) {
    Record r;
    VideoReader video(path_);
    int calls = 0;
    EXPECT_THROW(SweepIntervals<int>(video,
                                     intervals,
                                     Passes(&r),
                                     at_once,
                                     [&](int, int) {
                                       if (++calls == 5) throw Cancel();
                                     }),
                 Cancel);
    EXPECT_EQ(calls, 5) << "at once " << at_once;  // the other pass stopped at its next step
    EXPECT_TRUE(r.finished.empty());
  }
  // Thrown by the backward pass on its own thread, it still comes out of the sweep.
  Record r;
  SweepPasses<int> passes = Passes(&r);
  const std::thread::id caller = std::this_thread::get_id();
  passes.step_backward = [&](int, const int&) {
    if (std::this_thread::get_id() != caller) throw Cancel();
  };
  VideoReader video(path_);
  EXPECT_THROW(SweepIntervals<int>(video, intervals, passes, true), Cancel);
}

}  // namespace
}  // namespace vmocap
