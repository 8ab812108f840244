#include "vmocap/render/rasterizer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

namespace vmocap {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A standing person facing the camera, pelvis 3 m in front of it.
BodyPose FacingCamera() {
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0, 0, 3.0);
  return pose;
}

Eigen::Quaterniond AboutAxis(double angle_rad, const Eigen::Vector3d& axis) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle_rad, axis.normalized()));
}

int CountPart(const PartRaster& raster, Part part) {
  int n = 0;
  for (int y = 0; y < raster.part.rows; ++y) {
    for (int x = 0; x < raster.part.cols; ++x)
      n += raster.part.at<std::int8_t>(y, x) == Index(part);
  }
  return n;
}

TEST(RasterizerTest, SphericalHeadProjectsToTheAnalyticDisc) {
  BodyDimensions d = BodyDimensions::ForHeight(1.75);
  const double radius = 0.5 * d.head;  // head radii equal to half its length: a sphere
  d.radius_start[Index(Part::kHead)] = d.radius_end[Index(Part::kHead)] =
      Eigen::Vector2d(radius, radius);
  const BodyModel model(d);
  BodyPose pose = FacingCamera();
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  // Move the body so the head's centre sits on the optical axis at 2.5 m.
  const Eigen::Vector3d centre = k.ToCamera(Part::kHead, 0.5 * model.end_in_part(Part::kHead));
  pose.root_position += Eigen::Vector3d(0, 0, 2.5) - centre;
  ForwardKinematics(model, pose, &k);

  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Rasterizer rasterizer;
  PartRaster raster;
  rasterizer.Render(model, k, camera, &raster, 1u << Index(Part::kHead));
  // Tangent cone of a sphere of radius R at distance Z on the axis: image radius f R / sqrt(Z^2 -
  // R^2).
  const double radius_px = camera.fx * radius / std::sqrt(2.5 * 2.5 - radius * radius);
  int checked = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const double r = std::hypot(x - camera.cx, y - camera.cy);
      const int part = raster.part.at<std::int8_t>(y, x);
      if (r < radius_px - 1e-3) {
        EXPECT_EQ(part, Index(Part::kHead)) << x << "," << y;
        ++checked;
      } else if (r > radius_px + 1e-3) {
        EXPECT_EQ(part, -1) << x << "," << y;
      }
      if (part == Index(Part::kHead)) {
        const cv::Vec3f s = raster.surface.at<cv::Vec3f>(y, x);
        const cv::Vec3f n = raster.normal.at<cv::Vec3f>(y, x);
        const Eigen::Vector3d p(s[0], s[1], s[2]);
        EXPECT_NEAR((p - Eigen::Vector3d(0, 0, 2.5)).norm(), radius, 1e-5);
        const Eigen::Vector3d expected_normal = (p - Eigen::Vector3d(0, 0, 2.5)).normalized();
        EXPECT_NEAR((Eigen::Vector3d(n[0], n[1], n[2]) - expected_normal).norm(), 0, 1e-4);
        EXPECT_FLOAT_EQ(raster.depth.at<float>(y, x), s[2]);
      }
    }
  }
  EXPECT_GT(checked, 100);
  EXPECT_NEAR(CountPart(raster, Part::kHead), kPi * radius_px * radius_px, 2 * kPi * radius_px);
}

TEST(RasterizerTest, SurfacePointsProjectOntoTheirPixel) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose pose = FacingCamera();
  pose.rotation[Index(Part::kWaist)] = AboutAxis(0.6, Eigen::Vector3d::UnitY());
  pose.rotation[Index(Part::kLUpperArm)] = AboutAxis(-0.8, Eigen::Vector3d(1, 0, 0.3));
  pose.rotation[Index(Part::kRThigh)] = AboutAxis(0.5, Eigen::Vector3d::UnitX());
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Rasterizer rasterizer;
  PartRaster raster;
  rasterizer.Render(model, k, camera, &raster);
  int covered = 0;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      if (raster.part.at<std::int8_t>(y, x) < 0) {
        EXPECT_TRUE(std::isinf(raster.depth.at<float>(y, x)));
        continue;
      }
      ++covered;
      EXPECT_TRUE(raster.bounds.contains(cv::Point(x, y)));
      const cv::Vec3f s = raster.surface.at<cv::Vec3f>(y, x);
      const Eigen::Vector2d pixel = camera.Project(Eigen::Vector3d(s[0], s[1], s[2]));
      EXPECT_LT((pixel - Eigen::Vector2d(x, y)).norm(), 1e-3);
      const cv::Vec3f n = raster.normal.at<cv::Vec3f>(y, x);
      EXPECT_NEAR(std::sqrt(n.dot(n)), 1.0, 1e-5);
      EXPECT_LT(n.dot(s), 0) << "a visible surface faces the camera";
    }
  }
  EXPECT_GT(covered, 2000);
}

TEST(RasterizerTest, ForearmSurfaceLiesOnTheTaperedCapsule) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose pose = FacingCamera();
  pose.root_position.z() = 1.5;
  pose.rotation[Index(Part::kLUpperArm)] =
      AboutAxis(-1.2, Eigen::Vector3d::UnitZ());  // arm raised sideways
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Rasterizer rasterizer;
  PartRaster raster;
  rasterizer.Render(model, k, camera, &raster, 1u << Index(Part::kLForearm));
  const Part forearm = Part::kLForearm;
  const Eigen::Vector3d a = k.joint_position[Index(forearm)];
  const Eigen::Vector3d b = k.ToCamera(forearm, model.end_in_part(forearm));
  // The forearm's cross sections are circles, so its shape is the union of the balls centred on the
  // segment with linearly varying radius; a surface point is at distance 0 from that union's
  // boundary.
  const double ra = model.dimensions().radius_start[Index(forearm)].x();
  const double rb = model.dimensions().radius_end[Index(forearm)].x();
  int checked = 0;
  for (int y = 0; y < camera.height; y += 2) {
    for (int x = 0; x < camera.width; x += 2) {
      if (raster.part.at<std::int8_t>(y, x) != Index(forearm)) continue;
      const cv::Vec3f s = raster.surface.at<cv::Vec3f>(y, x);
      const Eigen::Vector3d p(s[0], s[1], s[2]);
      double inside = -1e9;
      for (int i = 0; i <= 4000; ++i) {
        const double u = i / 4000.0;
        inside = std::max(inside, (1 - u) * ra + u * rb - (p - ((1 - u) * a + u * b)).norm());
      }
      EXPECT_NEAR(inside, 0, 2e-5) << x << "," << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
}

TEST(RasterizerTest, LandmarksProjectOntoTheirParts) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose pose = FacingCamera();
  pose.rotation[Index(Part::kLUpperArm)] = AboutAxis(-0.5, Eigen::Vector3d::UnitZ());
  pose.rotation[Index(Part::kRUpperArm)] = AboutAxis(0.5, Eigen::Vector3d::UnitZ());
  pose.rotation[Index(Part::kLThigh)] = AboutAxis(-0.2, Eigen::Vector3d::UnitZ());
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  Rasterizer rasterizer;
  PartRaster raster;
  rasterizer.Render(model, k, camera, &raster);
  const Landmarks3d landmarks = LandmarkPositions(model, k);
  for (Landmark l : {Landmark::kLElbow,
                     Landmark::kRElbow,
                     Landmark::kLWrist,
                     Landmark::kLKnee,
                     Landmark::kRKnee,
                     Landmark::kPelvis,
                     Landmark::kChest,
                     Landmark::kLAnkle}) {
    const Eigen::Vector2d pixel = camera.Project(landmarks[Index(l)]);
    const int part = raster.part.at<std::int8_t>(static_cast<int>(std::lround(pixel.y())),
                                                 static_cast<int>(std::lround(pixel.x())));
    const Part own = model.anchor(l).part;
    const int parent = Index(ParentOf(own).value_or(own));
    EXPECT_TRUE(part == Index(own) || part == parent) << LandmarkName(l) << " on part " << part;
  }
  // The body is connected: every pixel along the projected left arm, shoulder to hand tip, is
  // covered.
  const Eigen::Vector2d from = camera.Project(landmarks[Index(Landmark::kLShoulder)]);
  const Eigen::Vector2d to = camera.Project(landmarks[Index(Landmark::kLHandTip)]);
  for (int i = 0; i <= 100; ++i) {
    const Eigen::Vector2d p = from + (to - from) * (i / 100.0);
    EXPECT_GE(raster.part.at<std::int8_t>(static_cast<int>(std::lround(p.y())),
                                          static_cast<int>(std::lround(p.x()))),
              0)
        << i;
  }
}

TEST(RasterizerTest, ArmInFrontOfTheTorsoWins) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose pose = FacingCamera();
  // Upper arm down and forward (towards the camera), forearm across the chest.
  pose.rotation[Index(Part::kLUpperArm)] = AboutAxis(-1.0, Eigen::Vector3d::UnitX());
  pose.rotation[Index(Part::kLForearm)] = AboutAxis(kPi / 2, Eigen::Vector3d::UnitZ());
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Part forearm = Part::kLForearm;
  const Eigen::Vector3d middle = k.ToCamera(forearm, 0.5 * model.end_in_part(forearm));
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  const Eigen::Vector2d pixel = camera.Project(middle);
  const int px = static_cast<int>(std::lround(pixel.x())),
            py = static_cast<int>(std::lround(pixel.y()));

  Rasterizer rasterizer;
  PartRaster raster;
  rasterizer.Render(model, k, camera, &raster);
  EXPECT_EQ(raster.part.at<std::int8_t>(py, px), Index(forearm));
  const float arm_depth = raster.depth.at<float>(py, px);
  EXPECT_LT(arm_depth, middle.z());

  // Without the forearm (part_mask), the torso behind it shows, farther away.
  rasterizer.Render(model, k, camera, &raster, 0xFFFFu & ~(1u << Index(forearm)));
  const int behind = raster.part.at<std::int8_t>(py, px);
  EXPECT_TRUE(behind == Index(Part::kChest) || behind == Index(Part::kWaist)) << behind;
  EXPECT_GT(raster.depth.at<float>(py, px), arm_depth + 0.1);
  EXPECT_EQ(CountPart(raster, forearm), 0);
  EXPECT_NEAR(Rasterizer::PartEntryDepth(model, k, camera, forearm, pixel), arm_depth, 1e-3);
  EXPECT_TRUE(std::isinf(Rasterizer::PartEntryDepth(model, k, camera, Part::kHead, pixel)));
}

TEST(RasterizerTest, PartMaskDrawsOnlyTheChosenParts) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyKinematics k;
  ForwardKinematics(model, FacingCamera(), &k);
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Rasterizer rasterizer;
  PartRaster raster;
  const std::uint32_t mask = (1u << Index(Part::kHead)) | (1u << Index(Part::kRShin));
  rasterizer.Render(model, k, camera, &raster, mask);
  for (int i = 0; i < kNumParts; ++i) {
    const int n = CountPart(raster, PartAt(i));
    if (mask & (1u << i)) {
      EXPECT_GT(n, 20) << PartName(PartAt(i));
    } else {
      EXPECT_EQ(n, 0) << PartName(PartAt(i));
    }
  }
  rasterizer.Render(model, k, camera, &raster, 0);
  EXPECT_TRUE(raster.bounds.empty());
  EXPECT_EQ(cv::countNonZero(raster.part + 1), 0);
}

TEST(RasterizerTest, ReusedRasterEqualsFreshRender) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose a = FacingCamera(), b = FacingCamera();
  a.root_position.x() = -0.6;
  b.root_position.x() = 0.5;
  b.rotation[Index(Part::kWaist)] = AboutAxis(kPi / 2, Eigen::Vector3d::UnitY());
  BodyKinematics ka, kb;
  ForwardKinematics(model, a, &ka);
  ForwardKinematics(model, b, &kb);
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Rasterizer rasterizer;
  PartRaster reused, fresh;
  rasterizer.Render(model, ka, camera, &reused);
  rasterizer.Render(model, kb, camera, &reused);
  rasterizer.Render(model, kb, camera, &fresh);
  EXPECT_EQ(reused.bounds, fresh.bounds);
  EXPECT_EQ(cv::norm(reused.part, fresh.part, cv::NORM_INF), 0);
  cv::Mat reused_depth, fresh_depth;
  cv::patchNaNs(reused.depth, 0);
  EXPECT_EQ(cv::countNonZero(reused.depth != fresh.depth), 0);
  EXPECT_EQ(cv::norm(reused.surface, fresh.surface, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(reused.normal, fresh.normal, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace vmocap
