#include "vmocap/synth/figure_renderer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace vmocap {
namespace {

BodyPose TurnedPose(double x_m) {
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(x_m, -0.1, 2.5);
  pose.rotation[Index(Part::kWaist)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  pose.rotation[Index(Part::kLUpperArm)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitZ()));
  return pose;
}

cv::Mat Gray(const cv::Mat& bgr) {
  cv::Mat gray, out;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(out, CV_64F);
  return out;
}

TEST(FigureRendererTest, DeterministicAndTextured) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  const cv::Mat a = RenderFrame(model, TurnedPose(0), camera);
  const cv::Mat b = RenderFrame(model, TurnedPose(0), camera);
  ASSERT_EQ(a.type(), CV_8UC3);
  ASSERT_EQ(a.size(), cv::Size(320, 240));
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);

  Rasterizer rasterizer;
  PartRaster raster;
  BodyKinematics k;
  ForwardKinematics(model, TurnedPose(0), &k);
  rasterizer.Render(model, k, camera, &raster);
  cv::Mat body = raster.part >= 0, head = raster.part == Index(Part::kHead);
  cv::Mat chest = raster.part == Index(Part::kChest);
  cv::erode(body, body, cv::Mat(), cv::Point(-1, -1), 2);
  cv::Scalar mean, stddev;
  cv::meanStdDev(Gray(a), mean, stddev, chest);
  EXPECT_GT(stddev[0], 15) << "the shirt carries texture";
  cv::meanStdDev(Gray(a), mean, stddev, ~(raster.part >= 0));
  EXPECT_GT(stddev[0], 8) << "the background carries texture";
  const cv::Scalar head_bgr = cv::mean(a, head);
  EXPECT_GT(head_bgr[2], head_bgr[1]) << "skin: red above green";
  EXPECT_GT(head_bgr[1], head_bgr[0]) << "skin: green above blue";
}

// The texture is attached to the parts: a small motion moves the image as the rigid motion
// predicts, so brightness constancy (the gradient method's equation) holds on the body.
TEST(FigureRendererTest, TextureMovesRigidlyWithTheBody) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  const double dx_m = 0.004;
  const cv::Mat e0 = Gray(RenderFrame(model, TurnedPose(0), camera));
  const cv::Mat e1 = Gray(RenderFrame(model, TurnedPose(dx_m), camera));
  Rasterizer rasterizer;
  PartRaster raster;
  BodyKinematics k;
  ForwardKinematics(model, TurnedPose(0), &k);
  rasterizer.Render(model, k, camera, &raster);
  cv::Mat interior = raster.part >= 0;
  cv::erode(interior, interior, cv::Mat(), cv::Point(-1, -1), 3);
  double sum_dt2 = 0, sum_residual2 = 0, sum_cross = 0, sum_predicted2 = 0;
  int n = 0;
  for (int y = 1; y + 1 < camera.height; ++y) {
    for (int x = 1; x + 1 < camera.width; ++x) {
      if (!interior.at<std::uint8_t>(y, x)) continue;
      // Gradient of the mean of both frames (second-order accurate for the step between them).
      const double gx = 0.25 * (e0.at<double>(y, x + 1) - e0.at<double>(y, x - 1) +
                                e1.at<double>(y, x + 1) - e1.at<double>(y, x - 1));
      const double flow_px = camera.fx * dx_m / raster.depth.at<float>(y, x);
      const double dt = e1.at<double>(y, x) - e0.at<double>(y, x);
      const double predicted = -gx * flow_px;
      sum_dt2 += dt * dt;
      sum_predicted2 += predicted * predicted;
      sum_cross += dt * predicted;
      sum_residual2 += (dt - predicted) * (dt - predicted);
      ++n;
    }
  }
  ASSERT_GT(n, 1000);
  EXPECT_GT(sum_dt2 / n, 1.0) << "the motion changes the image";
  // 8-bit rounding of a sub-pixel step limits the agreement.
  EXPECT_GT(sum_cross / std::sqrt(sum_dt2 * sum_predicted2), 0.8)
      << "correlation of E_t and -grad(E).u";
  EXPECT_LT(sum_residual2, 0.4 * sum_dt2);
}

// After a larger motion every body point keeps its colour: the pixel of a surface point in the
// second frame matches the pixel where the same part-frame point was in the first frame.
TEST(FigureRendererTest, SurfacePointsKeepTheirColour) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  BodyPose moved = TurnedPose(0.05);
  moved.root_position.y() += 0.03;
  const cv::Mat e0 = Gray(RenderFrame(model, TurnedPose(0), camera));
  const cv::Mat e1 = Gray(RenderFrame(model, moved, camera));
  Rasterizer rasterizer;
  PartRaster raster0, raster1;
  BodyKinematics k0, k1;
  ForwardKinematics(model, TurnedPose(0), &k0);
  ForwardKinematics(model, moved, &k1);
  rasterizer.Render(model, k0, camera, &raster0);
  rasterizer.Render(model, k1, camera, &raster1);
  cv::Mat interior0 = raster0.part >= 0, interior1 = raster1.part >= 0;
  cv::erode(interior0, interior0, cv::Mat(), cv::Point(-1, -1), 2);
  cv::erode(interior1, interior1, cv::Mat(), cv::Point(-1, -1), 2);
  std::vector<double> differences;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      if (!interior1.at<std::uint8_t>(y, x)) continue;
      const Part part = PartAt(raster1.part.at<std::int8_t>(y, x));
      const cv::Vec3f s = raster1.surface.at<cv::Vec3f>(y, x);
      const Eigen::Vector3d in_part =
          Rasterizer::PointInPart(k1, part, Eigen::Vector3d(s[0], s[1], s[2]));
      const Eigen::Vector3d before = k0.ToCamera(part, in_part);
      const Eigen::Vector2d pixel = camera.Project(before);
      const int px = static_cast<int>(std::floor(pixel.x())),
                py = static_cast<int>(std::floor(pixel.y()));
      if (px < 0 || py < 0 || px + 1 >= camera.width || py + 1 >= camera.height) continue;
      const int rx = static_cast<int>(std::lround(pixel.x())),
                ry = static_cast<int>(std::lround(pixel.y()));
      if (!interior0.at<std::uint8_t>(ry, rx) ||
          raster0.part.at<std::int8_t>(ry, rx) != Index(part) ||
          std::abs(raster0.depth.at<float>(ry, rx) - before.z()) > 0.01) {
        continue;  // hidden or at an edge in the first frame
      }
      const double ax = pixel.x() - px, ay = pixel.y() - py;
      const double bilinear =
          (1 - ay) * ((1 - ax) * e0.at<double>(py, px) + ax * e0.at<double>(py, px + 1)) +
          ay * ((1 - ax) * e0.at<double>(py + 1, px) + ax * e0.at<double>(py + 1, px + 1));
      differences.push_back(std::abs(bilinear - e1.at<double>(y, x)));
    }
  }
  ASSERT_GT(differences.size(), 1000u);
  std::sort(differences.begin(), differences.end());
  EXPECT_LT(differences[differences.size() / 2], 3.0) << "median grey-level difference";
  EXPECT_LT(differences[differences.size() * 9 / 10], 15.0)
      << "90th percentile (bilinear resampling of fine texture)";
}

}  // namespace
}  // namespace vmocap
