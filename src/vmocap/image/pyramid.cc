// ImagePyramid: the 2x2 box-average levels and their central-difference gradients; LevelCamera;
// bilinear sampling.
#include "vmocap/image/pyramid.h"

#include <algorithm>

#include "vmocap/core/error.h"
#include "vmocap/image/gray.h"

namespace vmocap {
namespace {

constexpr int kMinLevelSize = 8;

// 2x2 box average: pixel i of `coarse` is the mean of pixels 2i, 2i+1 of `fine` in each direction.
void Downsample(const cv::Mat& fine, cv::Mat* coarse) {
  const int cols = fine.cols / 2, rows = fine.rows / 2;
  coarse->create(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) {
    const float* a = fine.ptr<float>(2 * y);
    const float* b = fine.ptr<float>(2 * y + 1);
    float* out = coarse->ptr<float>(y);
    for (int x = 0; x < cols; ++x) {
      out[x] = 0.25f * (a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1]);
    }
  }
}

}  // namespace

void ComputeGradients(const cv::Mat& image, cv::Mat* gradient_x, cv::Mat* gradient_y) {
  VMOCAP_CHECK(image.type() == CV_32F && image.cols >= 2 && image.rows >= 2)
      << "type " << image.type() << " size " << image.cols << "x" << image.rows;
  const int cols = image.cols, rows = image.rows;
  gradient_x->create(rows, cols, CV_32F);
  gradient_y->create(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y) {
    const float* row = image.ptr<float>(y);
    const float* up = image.ptr<float>(std::max(y - 1, 0));
    const float* down = image.ptr<float>(std::min(y + 1, rows - 1));
    const float y_scale = (y == 0 || y == rows - 1) ? 1.0f : 0.5f;
    float* gx = gradient_x->ptr<float>(y);
    float* gy = gradient_y->ptr<float>(y);
    gx[0] = row[1] - row[0];
    for (int x = 1; x < cols - 1; ++x) gx[x] = 0.5f * (row[x + 1] - row[x - 1]);
    gx[cols - 1] = row[cols - 1] - row[cols - 2];
    for (int x = 0; x < cols; ++x) gy[x] = y_scale * (down[x] - up[x]);
  }
}

void ImagePyramid::Build(const cv::Mat& image, int num_levels) {
  VMOCAP_CHECK(num_levels >= 1) << "num_levels " << num_levels;
  VMOCAP_CHECK(image.cols >= kMinLevelSize && image.rows >= kMinLevelSize)
      << "image " << image.cols << "x" << image.rows;
  int count = 1;
  for (int w = image.cols / 2, h = image.rows / 2;
       count < num_levels && w >= kMinLevelSize && h >= kMinLevelSize;
       w /= 2, h /= 2) {
    ++count;
  }
  levels_.resize(count);
  cv::Mat& base = levels_[0].image;
  switch (image.type()) {
    case CV_8UC3:
      ToGray8(image, &gray_u8_);
      gray_u8_.convertTo(base, CV_32F);
      break;
    case CV_8UC1:
      image.convertTo(base, CV_32F);
      break;
    case CV_32FC1:
      image.copyTo(base);
      break;
    default:
      VMOCAP_CHECK(false) << "unsupported image type " << image.type();
  }
  for (int l = 0; l < count; ++l) {
    if (l > 0) Downsample(levels_[l - 1].image, &levels_[l].image);
    ComputeGradients(levels_[l].image, &levels_[l].gradient_x, &levels_[l].gradient_y);
  }
}

PinholeCamera LevelCamera(const PinholeCamera& camera, int level) {
  PinholeCamera out = camera;
  for (int l = 0; l < level; ++l) {
    out.fx *= 0.5;
    out.fy *= 0.5;
    out.cx = (out.cx - 0.5) * 0.5;
    out.cy = (out.cy - 0.5) * 0.5;
    out.width /= 2;
    out.height /= 2;
  }
  return out;
}

}  // namespace vmocap
