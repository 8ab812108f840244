// Tests of SAD and SSDA matching: same minimum as the exhaustive search, masks, penalty, fits.
#include "vmocap/track/sad_match.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <random>

#include "vmocap/image/gray.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

// The plainest possible R(a, b) of equation 4, to check the vectorised sums against.
uint32_t NaiveSad(const cv::Mat& search, const cv::Mat& templ, int a, int b) {
  uint32_t sum = 0;
  for (int m = 0; m < templ.rows; ++m) {
    for (int n = 0; n < templ.cols; ++n) {
      sum += std::abs(int{search.at<uint8_t>(b + m, a + n)} - int{templ.at<uint8_t>(m, n)});
    }
  }
  return sum;
}

cv::Mat RandomImage(int rows, int cols, std::mt19937* rng) {
  cv::Mat image(rows, cols, CV_8UC1);
  std::uniform_int_distribution<int> value(0, 255);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) image.at<uint8_t>(y, x) = static_cast<uint8_t>(value(*rng));
  }
  return image;
}

void ExpectSameBest(const cv::Mat& search,
                    const cv::Mat& templ,
                    const Eigen::Vector2i& predicted,
                    const std::string& what) {
  const SadMatch reference = ExhaustiveSad(search, templ);
  const SadMatch ssda = SsdaMatch(search, templ, predicted);
  EXPECT_EQ(ssda.a, reference.a) << what;
  EXPECT_EQ(ssda.b, reference.b) << what;
  EXPECT_EQ(ssda.sad, reference.sad) << what;
  EXPECT_EQ(reference.sad, NaiveSad(search, templ, reference.a, reference.b)) << what;
  EXPECT_EQ(ssda.refined, reference.refined) << what;
  EXPECT_LE(ssda.pixels_compared, reference.pixels_compared) << what;
}

TEST(SadMatch, SadAtEqualsNaiveSumForAllWidths) {
  std::mt19937 rng(7);
  for (int n = 1; n <= 70; ++n) {
    const cv::Mat search = RandomImage(n + 3, n + 5, &rng);
    const cv::Mat templ = RandomImage(n, n, &rng);
    EXPECT_EQ(SadAt(search, templ, 5, 3), NaiveSad(search, templ, 5, 3)) << "N " << n;
    EXPECT_EQ(SadAt(search, templ, 0, 0), NaiveSad(search, templ, 0, 0)) << "N " << n;
  }
}

TEST(SadMatch, SsdaFindsExhaustiveBestOnRandomImages) {
  std::mt19937 rng(11);
  for (int n : {5, 8, 13, 16, 24, 32, 41}) {
    for (int m : {n, n + 1, 2 * n, 3 * n}) {
      const cv::Mat search = RandomImage(m, m, &rng);
      // Pure noise (no planted match) and a planted noisy copy, with predictions near and far.
      const cv::Mat noise_template = RandomImage(n, n, &rng);
      const int range = m - n;
      ExpectSameBest(
          search, noise_template, {range / 2, range / 2}, "noise N " + std::to_string(n));
      cv::Mat planted = search(cv::Rect(range / 3, (2 * range) / 3, n, n)).clone();
      cv::Mat noise(n, n, CV_8UC1);
      cv::randu(noise, 0, 20);
      planted = planted + noise;
      ExpectSameBest(search,
                     planted,
                     {range, 0},
                     "planted N " + std::to_string(n) + " M " + std::to_string(m));
      ExpectSameBest(search, planted, {range / 2, range / 2}, "planted centre");
    }
  }
}

TEST(SadMatch, TiesGoToFirstCandidateInRasterOrder) {
  cv::Mat search(40, 40, CV_8UC1, cv::Scalar(100));
  const cv::Mat templ(8, 8, CV_8UC1, cv::Scalar(100));
  const SadMatch ssda = SsdaMatch(search, templ, {20, 20});
  EXPECT_EQ(ssda.a, 0);
  EXPECT_EQ(ssda.b, 0);
  EXPECT_EQ(ssda.sad, 0u);
  ExpectSameBest(search, templ, {20, 20}, "flat");
}

TEST(SadMatch, SsdaStopsEarlyOnARealisticMatch) {
  std::mt19937 rng(3);
  cv::Mat texture = RandomImage(96, 96, &rng);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 1.5);
  const cv::Mat templ = texture(cv::Rect(40, 30, 32, 32)).clone();
  const SadMatch ssda = SsdaMatch(texture, templ, {32, 32});
  EXPECT_EQ(ssda.a, 40);
  EXPECT_EQ(ssda.b, 30);
  EXPECT_EQ(ssda.sad, 0u);
  const int64_t full = 65 * 65 * 32 * 32;
  EXPECT_LT(ssda.pixels_compared, full / 5) << "the bound should cut most candidates short";
}

// A smooth texture shifted by a known sub-pixel amount: both fits recover it.
TEST(SadMatch, SubpixelFitRecoversFractionalShift) {
  std::mt19937 rng(5);
  cv::Mat base = RandomImage(200, 200, &rng);
  base.convertTo(base, CV_32F);
  cv::GaussianBlur(base, base, cv::Size(0, 0), 2.5);
  cv::normalize(base, base, 0, 255, cv::NORM_MINMAX);
  double parabola_error = 0, equiangular_error = 0;
  int count = 0;
  for (double dx : {-0.4, -0.25, 0.1, 0.3}) {
    for (double dy : {-0.3, 0.2, 0.45}) {
      const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
      cv::Mat shifted;
      cv::warpAffine(base, shifted, shift, base.size(), cv::INTER_CUBIC);
      cv::Mat search8, shifted8;
      shifted.convertTo(search8, CV_8U);
      base.convertTo(shifted8, CV_8U);
      const cv::Mat templ = shifted8(cv::Rect(80, 80, 24, 24)).clone();
      const cv::Mat search = search8(cv::Rect(60, 60, 64, 64));
      // The template's content sits at (20, 20) of the search image in `base`, so at (20+dx, 20+dy)
      // here.
      const SadMatch p = SsdaMatch(search, templ, {20, 20}, SubpixelFit::kParabola);
      const SadMatch v = SsdaMatch(search, templ, {20, 20}, SubpixelFit::kEquiangular);
      parabola_error += (p.refined - Eigen::Vector2d(20 + dx, 20 + dy)).norm();
      equiangular_error += (v.refined - Eigen::Vector2d(20 + dx, 20 + dy)).norm();
      ++count;
    }
  }
  parabola_error /= count;
  equiangular_error /= count;
  // Measured 0.037 px (parabola) and 0.070 px (V): on smooth (blurred, like video) texture the SAD
  // surface is rounded at its minimum, which is why the parabola is the default.
  EXPECT_LT(parabola_error, 0.06);
  EXPECT_LT(equiangular_error, 0.1);
  EXPECT_LT(parabola_error, equiangular_error);
}

TEST(SadMatch, SsdaFindsExhaustiveBestOnRealFrames) {
  const fs::path video_path = fs::path(VMOCAP_SHARED_DIR) / "data/video/pose2sim_cam01_balance.mp4";
  if (!fs::exists(video_path)) GTEST_SKIP() << "no " << video_path << " (../shared/data absent)";
  VideoReader video(video_path);
  cv::Mat frame, gray0, gray1;
  video.Read(20, &frame);
  ToGray8(frame, &gray0);
  video.Read(21, &frame);
  ToGray8(frame, &gray1);
  // Patches over the person and over the plain lab floor and wall (flat areas make near-ties).
  const std::vector<cv::Point> centres = {
      {540, 600}, {560, 1000}, {500, 1500}, {200, 300}, {900, 1800}};
  for (const cv::Point& c : centres) {
    for (int n : {9, 16, 32, 48}) {
      for (int m : {2 * n, 3 * n}) {
        const cv::Mat templ = gray0(cv::Rect(c.x - n / 2, c.y - n / 2, n, n));
        const cv::Mat search = gray1(cv::Rect(c.x - m / 2, c.y - m / 2, m, m));
        ExpectSameBest(search,
                       templ,
                       {(m - n) / 2, (m - n) / 2},
                       "real at " + std::to_string(c.x) + "," + std::to_string(c.y) + " N " +
                           std::to_string(n) + " M " + std::to_string(m));
      }
    }
  }
}

// A capsule-like convex mask: per row, a span that widens then narrows.
TemplateSpans DiamondSpans(int n) {
  TemplateSpans spans;
  for (int r = 0; r < n; ++r) {
    const int half = std::min(r, n - 1 - r) / 2 + 1;
    spans.begin.push_back(std::max(0, n / 2 - half));
    spans.end.push_back(std::min(n, n / 2 + half));
  }
  return spans;
}

uint32_t NaiveMaskedSad(
    const cv::Mat& search, const cv::Mat& templ, const TemplateSpans& spans, int a, int b) {
  uint32_t sum = 0;
  for (int m = 0; m < templ.rows; ++m) {
    for (int n = spans.begin[m]; n < spans.end[m]; ++n) {
      sum += std::abs(int{search.at<uint8_t>(b + m, a + n)} - int{templ.at<uint8_t>(m, n)});
    }
  }
  return sum;
}

TEST(SadMatch, MaskedSsdaWithMotionPenaltyFindsTheExhaustiveBest) {
  std::mt19937 rng(23);
  for (int n : {7, 16, 33}) {
    const TemplateSpans spans = DiamondSpans(n);
    for (int m : {n + 4, 2 * n, 3 * n}) {
      const cv::Mat search = RandomImage(m, m, &rng);
      const int range = m - n;
      cv::Mat planted = search(cv::Rect(range / 4, range / 2, n, n)).clone();
      cv::Mat noise(n, n, CV_8UC1);
      cv::randu(noise, 0, 30);
      planted = planted + noise;
      for (double penalty : {0.0, 2.0, 50.0}) {
        for (const Eigen::Vector2i& predicted :
             {Eigen::Vector2i(range / 2, range / 2), Eigen::Vector2i(range, 0)}) {
          const std::string what = "N " + std::to_string(n) + " M " + std::to_string(m) +
                                   " penalty " + std::to_string(penalty);
          const SadMatch reference = ExhaustiveSad(search, planted, spans, predicted, penalty);
          const SadMatch ssda = SsdaMatch(search, planted, spans, predicted, penalty);
          EXPECT_EQ(ssda.a, reference.a) << what;
          EXPECT_EQ(ssda.b, reference.b) << what;
          EXPECT_EQ(ssda.score, reference.score) << what;
          EXPECT_EQ(ssda.refined, reference.refined) << what;
          EXPECT_EQ(reference.sad, NaiveMaskedSad(search, planted, spans, reference.a, reference.b))
              << what;
          EXPECT_LE(ssda.pixels_compared, reference.pixels_compared) << what;
          if (penalty == 0) {  // without a prior the planted copy wins wherever it is predicted
            EXPECT_EQ(reference.a, range / 4) << what;
            EXPECT_EQ(reference.b, range / 2) << what;
          }
        }
      }
    }
  }
}

TEST(SadMatch, MotionPenaltyPrefersThePredictedOfTwoLookAlikes) {
  std::mt19937 rng(5);
  const int n = 12, m = 60;
  cv::Mat search = RandomImage(m, m, &rng);
  const cv::Mat part = RandomImage(n, n, &rng);
  part.copyTo(search(cv::Rect(10, 20, n, n)));  // the part
  part.copyTo(search(cv::Rect(34, 20, n, n)));  // its look-alike, 24 px to the right
  const TemplateSpans spans = DiamondSpans(n);
  cv::Mat templ = part.clone();
  templ.at<uint8_t>(0, n / 2) ^= 1;  // not an exact copy, so neither match is a tie at zero
  const Eigen::Vector2i near_right(31, 21);
  EXPECT_EQ(SsdaMatch(search, templ, spans, near_right, 0.0).a, 10);  // raster order: the first
  EXPECT_EQ(SsdaMatch(search, templ, spans, near_right, 1.0).a, 34);
  EXPECT_EQ(SsdaMatch(search, templ, spans, {12, 20}, 1.0).a, 10);
}

}  // namespace
}  // namespace vmocap
