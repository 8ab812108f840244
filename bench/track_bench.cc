// Template matching speed: SSDA against the exhaustive SAD and OpenCV's TM_SQDIFF, one thread, on
// 8-bit gray from a real frame (template cut from the neighbouring frame, so the match is
// realistic). Without
// ../shared/data the image is a synthetic blurred-noise texture and the label says so.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "vmocap/image/gray.h"
#include "vmocap/track/sad_match.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

struct MatchCase {
  cv::Mat search, templ;
  std::string label;
};

// The search window (M x M) from frame 31, centred on the subject's knee region of the pose2sim
// clip (trousers against the floor), and the template (N x N) from frame 30, cut 3 px right and 2
// px up of the window's centre so that the match lies off the predicted (central) candidate, as
// after a real motion.
MatchCase MakeCase(int n, int m) {
  static cv::Mat gray0, gray1;
  static std::string source;
  if (gray0.empty()) {
    const fs::path path = fs::path(VMOCAP_SHARED_DIR) / "data/video/pose2sim_cam01_balance.mp4";
    if (fs::exists(path)) {
      VideoReader video(path);
      cv::Mat frame;
      video.Read(30, &frame);
      ToGray8(frame, &gray0);
      video.Read(31, &frame);
      ToGray8(frame, &gray1);
      source = "real frames 30/31 of pose2sim_cam01_balance";
    } else {
      cv::Mat noise(1920, 1088, CV_32F);
      cv::randu(noise, 0, 255);
      cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
      cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
      noise.convertTo(gray0, CV_8U);
      const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 1.5, 0, 1, -2.0);
      cv::warpAffine(gray0, gray1, shift, gray0.size());
      source = "SYNTHETIC texture (../shared/data absent)";
    }
  }
  const cv::Point centre(560, 1100);
  MatchCase c;
  c.templ = gray0(cv::Rect(centre.x + 3 - n / 2, centre.y - 2 - n / 2, n, n)).clone();
  c.search = gray1(cv::Rect(centre.x - m / 2, centre.y - m / 2, m, m)).clone();
  c.label = source;
  return c;
}

// The best template top-left by TM_SQDIFF.
cv::Point OpenCvBest(const MatchCase& c) {
  cv::Mat result;
  cv::matchTemplate(c.search, c.templ, result, cv::TM_SQDIFF);
  cv::Point best;
  cv::minMaxLoc(result, nullptr, nullptr, &best, nullptr);
  return best;
}

std::string Label(const MatchCase& c, int a, int b) {
  const cv::Point cv_best = OpenCvBest(c);
  const SadMatch reference = ExhaustiveSad(c.search, c.templ);
  return c.label + "; best (" + std::to_string(a) + "," + std::to_string(b) + ")" +
         (a == reference.a && b == reference.b ? " = exhaustive SAD" : " != EXHAUSTIVE SAD") +
         (a == cv_best.x && b == cv_best.y ? ", = TM_SQDIFF" : ", != TM_SQDIFF");
}

void BM_SsdaSad(benchmark::State& state) {
  const MatchCase c = MakeCase(state.range(0), state.range(1));
  const Eigen::Vector2i centre((c.search.cols - c.templ.cols) / 2,
                               (c.search.rows - c.templ.rows) / 2);
  SadMatch match;
  for (auto _ : state) {
    match = SsdaMatch(c.search, c.templ, centre);
    benchmark::DoNotOptimize(match);
  }
  const double full = double(c.search.cols - c.templ.cols + 1) *
                      (c.search.rows - c.templ.rows + 1) * c.templ.cols * c.templ.rows;
  state.counters["work_fraction"] = match.pixels_compared / full;
  state.SetLabel(Label(c, match.a, match.b));
}

void BM_ExhaustiveSad(benchmark::State& state) {
  const MatchCase c = MakeCase(state.range(0), state.range(1));
  SadMatch match;
  for (auto _ : state) {
    match = ExhaustiveSad(c.search, c.templ);
    benchmark::DoNotOptimize(match);
  }
  state.SetLabel(Label(c, match.a, match.b));
}

void BM_OpenCvSqdiff(benchmark::State& state) {
  cv::setNumThreads(1);
  const MatchCase c = MakeCase(state.range(0), state.range(1));
  cv::Mat result;
  cv::Point best;
  for (auto _ : state) {
    cv::matchTemplate(c.search, c.templ, result, cv::TM_SQDIFF);
    cv::minMaxLoc(result, nullptr, nullptr, &best, nullptr);
    benchmark::DoNotOptimize(best);
  }
  state.SetLabel(Label(c, best.x, best.y));
}

BENCHMARK(BM_SsdaSad)->Args({16, 48})->Args({32, 96});
BENCHMARK(BM_ExhaustiveSad)->Args({16, 48})->Args({32, 96});
BENCHMARK(BM_OpenCvSqdiff)->Args({16, 48})->Args({32, 96});

}  // namespace
}  // namespace vmocap
