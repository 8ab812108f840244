// Gray-level image pyramids with intensity gradients, for the spatio-temporal gradient method
// (METHOD.md equations 2-3): grad(E) at every pixel of every level, and bilinear sampling between
// pixels.
//
// Conventions. Intensities are float gray levels 0..255. Pixel centres sit at integer coordinates
// (origin at the centre of the top-left pixel, CONTRACT.md). Level l+1 is the 2x2 box average of
// level l, so pixel i of level l+1 covers pixels 2i and 2i+1 of level l and its centre sits at 2i +
// 0.5 there; LevelCamera gives the pinhole camera of a level under exactly this mapping.
#pragma once

#include <algorithm>
#include <opencv2/core.hpp>
#include <vector>

#include "vmocap/core/camera.h"

namespace vmocap {

// A coarse-to-fine stack of CV_32F gray images with their x and y gradients (gray levels per
// pixel). Build() reuses the buffers when the size does not change, so a pyramid rebuilt every
// frame allocates nothing after the first frame. Copying shares the pixel buffers (cv::Mat
// semantics): do not Build() into a pyramid whose copies must keep their contents.
class ImagePyramid {
 public:
  // Builds `num_levels` (>= 1) levels from `image`: CV_8UC3 (BGR), CV_8UC1 or CV_32FC1 (gray
  // levels), level 0 unblurred (docs/experiments/refinement.md#R4). Levels stop early when an image
  // would become smaller than 8 pixels on a side.
  void Build(const cv::Mat& image, int num_levels);

  int num_levels() const { return static_cast<int>(levels_.size()); }
  // Returns level `level`'s gray image (CV_32F, gray levels 0..255).
  const cv::Mat& image(int level) const { return levels_[level].image; }
  // Returns d(intensity)/dx at each pixel of `level` (central differences, one-sided at the
  // border).
  const cv::Mat& gradient_x(int level) const { return levels_[level].gradient_x; }
  // Returns d(intensity)/dy at each pixel of `level` (central differences, one-sided at the
  // border).
  const cv::Mat& gradient_y(int level) const { return levels_[level].gradient_y; }

 private:
  struct Level {
    cv::Mat image, gradient_x, gradient_y;
  };
  std::vector<Level> levels_;
  cv::Mat gray_u8_;  // conversion buffer for colour input
};

// Returns the camera of pyramid level `level` (0 = `camera` itself): focal lengths halved per level
// and the principal point mapped by x_{l+1} = (x_l - 0.5) / 2; the image size is that of
// ImagePyramid's levels.
PinholeCamera LevelCamera(const PinholeCamera& camera, int level);

// Returns `image` (CV_32F) bilinearly interpolated at (x, y) pixels. The caller keeps 0 <= x <=
// cols-1 and 0 <= y <= rows-1. Inline: the refinement samples three images per pixel and
// iteration; inline, its frame step is 3% faster (docs/experiments/speed.md#S15).
inline float SampleBilinear(const cv::Mat& image, double x, double y) {
  const int x0 = std::min(static_cast<int>(x), image.cols - 2);
  const int y0 = std::min(static_cast<int>(y), image.rows - 2);
  const float ax = static_cast<float>(x - x0), ay = static_cast<float>(y - y0);
  const float* r0 = image.ptr<float>(y0) + x0;
  const float* r1 = image.ptr<float>(y0 + 1) + x0;
  const float top = r0[0] + ax * (r0[1] - r0[0]);
  const float bottom = r1[0] + ax * (r1[1] - r1[0]);
  return top + ay * (bottom - top);
}

// Fills `gradient_x` and `gradient_y` (CV_32F, resized) with the central-difference gradients of
// `image` (CV_32F), one-sided at the border.
void ComputeGradients(const cv::Mat& image, cv::Mat* gradient_x, cv::Mat* gradient_y);

}  // namespace vmocap
