// Tests of ImagePyramid: gradients, level cameras, colour input, bilinear sampling.
#include "vmocap/image/pyramid.h"

#include <gtest/gtest.h>

#include <cmath>

namespace vmocap {
namespace {

// A linear intensity ramp I(x, y) = a x + b y + c on level 0.
cv::Mat Ramp(int cols, int rows, float a, float b, float c) {
  cv::Mat image(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) image.at<float>(y, x) = a * x + b * y + c;
  }
  return image;
}

TEST(ImagePyramid, GradientsOfARampAreItsSlopes) {
  ImagePyramid pyramid;
  pyramid.Build(Ramp(64, 48, 0.75f, -1.5f, 100.0f), 3);
  ASSERT_EQ(pyramid.num_levels(), 3);
  for (int l = 0; l < 3; ++l) {
    const double scale = std::pow(2.0, l);  // a coarse pixel spans 2^l fine pixels
    for (int y = 0; y < pyramid.image(l).rows; y += 3) {
      for (int x = 0; x < pyramid.image(l).cols; x += 5) {
        EXPECT_NEAR(pyramid.gradient_x(l).at<float>(y, x), 0.75 * scale, 1e-3);
        EXPECT_NEAR(pyramid.gradient_y(l).at<float>(y, x), -1.5 * scale, 1e-3);
      }
    }
  }
}

// The level camera must project a 3D point onto the coarse pixel that holds the fine image's value
// there: for a linear ramp the 2x2 box average is exact, so both must agree to rounding.
TEST(ImagePyramid, LevelCameraMatchesDownsampling) {
  const PinholeCamera camera = PinholeCamera::Default(64, 48);
  ImagePyramid pyramid;
  pyramid.Build(Ramp(64, 48, 0.5f, 0.25f, 10.0f), 4);
  ASSERT_EQ(pyramid.num_levels(), 3);  // 64x48 -> 32x24 -> 16x12; 8x6 would be too small
  const Eigen::Vector3d point(0.13, -0.07, 2.0);
  const Eigen::Vector2d fine = camera.Project(point);
  for (int l = 0; l < pyramid.num_levels(); ++l) {
    const PinholeCamera level = LevelCamera(camera, l);
    EXPECT_EQ(level.width, pyramid.image(l).cols);
    EXPECT_EQ(level.height, pyramid.image(l).rows);
    const Eigen::Vector2d coarse = level.Project(point);
    EXPECT_NEAR(SampleBilinear(pyramid.image(l), coarse.x(), coarse.y()),
                0.5 * fine.x() + 0.25 * fine.y() + 10.0,
                1e-3)
        << "level " << l;
  }
}

TEST(ImagePyramid, ColourInputIsConvertedToGrayLevels) {
  cv::Mat bgr(16, 16, CV_8UC3, cv::Scalar(200, 200, 200));
  ImagePyramid pyramid;
  pyramid.Build(bgr, 2);
  EXPECT_FLOAT_EQ(pyramid.image(0).at<float>(5, 5), 200.0f);
  EXPECT_FLOAT_EQ(pyramid.image(1).at<float>(3, 3), 200.0f);
  EXPECT_FLOAT_EQ(pyramid.gradient_x(1).at<float>(3, 3), 0.0f);
}

TEST(SampleBilinear, InterpolatesBetweenPixelCentresAndReachesTheBorder) {
  const cv::Mat image = Ramp(10, 8, 2.0f, 3.0f, 1.0f);
  EXPECT_NEAR(SampleBilinear(image, 3.25, 4.5), 2 * 3.25 + 3 * 4.5 + 1, 1e-5);
  EXPECT_NEAR(SampleBilinear(image, 9.0, 7.0), 2 * 9 + 3 * 7 + 1, 1e-5);
  EXPECT_NEAR(SampleBilinear(image, 0.0, 0.0), 1.0, 1e-6);
}

}  // namespace
}  // namespace vmocap
