// Test and benchmark support (not part of the library): a textured, anti-aliased image of the posed
// body model over a static textured background, so the gradient method has exact ground truth to
// recover.
#pragma once

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/render/rasterizer.h"

namespace vmocap::testing {

// Gray level of the texture fixed in `part`'s frame at `p` (metres, part frame).
inline double BodyTexture(int part, const Eigen::Vector3d& p) {
  // Stays within 8 bits: 128 +- 30 (part offset) +- 40 +- 30 +- 15.
  return 128 + 4 * (part - 8) + 40 * std::sin(70 * p.x() + 13 * p.y() + part) +
         30 * std::sin(55 * p.y() - 40 * p.z() + 2 * part) + 15 * std::sin(90 * p.z() + 30 * p.x());
}
// Gray level of the static background at pixel (u, v).
inline double BackgroundTexture(double u, double v) {
  return 90 + 30 * std::sin(0.21 * u + 0.05 * v) + 20 * std::sin(0.17 * v - 0.08 * u);
}

// Returns the CV_8U gray image of `model` posed as `pose`, rendered at `supersample` times the
// resolution and box-averaged down, so silhouettes are anti-aliased as a real camera's are.
inline cv::Mat RenderTexturedBody(const BodyModel& model,
                                  const BodyPose& pose,
                                  const PinholeCamera& camera,
                                  int supersample = 4) {
  PinholeCamera fine = camera;
  fine.fx *= supersample;
  fine.fy *= supersample;
  fine.cx = (camera.cx + 0.5) * supersample - 0.5;
  fine.cy = (camera.cy + 0.5) * supersample - 0.5;
  fine.width *= supersample;
  fine.height *= supersample;
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  Rasterizer rasterizer;
  PartRaster raster;
  rasterizer.Render(model, k, fine, &raster);
  cv::Mat image(fine.height, fine.width, CV_32F);
  for (int y = 0; y < fine.height; ++y) {
    for (int x = 0; x < fine.width; ++x) {
      const int part = raster.part.at<std::int8_t>(y, x);
      if (part < 0) {
        image.at<float>(y, x) = static_cast<float>(
            BackgroundTexture((x + 0.5) / supersample - 0.5, (y + 0.5) / supersample - 0.5));
      } else {
        const cv::Vec3f s = raster.surface.at<cv::Vec3f>(y, x);
        const Eigen::Vector3d p =
            Rasterizer::PointInPart(k, PartAt(part), Eigen::Vector3d(s[0], s[1], s[2]));
        image.at<float>(y, x) = static_cast<float>(BodyTexture(part, p));
      }
    }
  }
  cv::Mat small, out;
  cv::resize(image, small, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  small.convertTo(out, CV_8U);
  return out;
}

}  // namespace vmocap::testing
