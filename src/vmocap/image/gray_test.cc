// Tests of ToGray8.
#include "vmocap/image/gray.h"

#include <gtest/gtest.h>

namespace vmocap {
namespace {

TEST(Gray, BgrToLumaUsesRec601Weights) {
  cv::Mat bgr(4, 6, CV_8UC3, cv::Scalar(255, 0, 0));  // pure blue
  bgr.at<cv::Vec3b>(1, 2) = cv::Vec3b(0, 0, 255);     // pure red
  cv::Mat gray;
  ToGray8(bgr, &gray);
  ASSERT_EQ(gray.type(), CV_8UC1);
  ASSERT_EQ(gray.size(), bgr.size());
  EXPECT_EQ(gray.at<uint8_t>(0, 0), 29);  // 0.114 * 255
  EXPECT_EQ(gray.at<uint8_t>(1, 2), 76);  // 0.299 * 255
  cv::Mat again;
  ToGray8(gray, &again);
  EXPECT_EQ(cv::norm(gray, again, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace vmocap
