// Rasteriser speed: a full body at 640x480, as the gradient tracker renders it every iteration.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>

#include "vmocap/render/rasterizer.h"

namespace vmocap {
namespace {

void BM_RasterizeBody640x480(benchmark::State& state) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0, 0, 2.6);  // the figure fills most of the image height
  pose.rotation[Index(Part::kWaist)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitY()));
  pose.rotation[Index(Part::kLUpperArm)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.6, Eigen::Vector3d::UnitX()));
  pose.rotation[Index(Part::kRUpperArm)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  pose.rotation[Index(Part::kLThigh)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX()));
  pose.rotation[Index(Part::kLShin)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  BodyKinematics kinematics;
  ForwardKinematics(model, pose, &kinematics);
  const PinholeCamera camera = PinholeCamera::Default(640, 480);
  Rasterizer rasterizer;
  PartRaster raster;
  rasterizer.Render(model, kinematics, camera, &raster);
  for (auto _ : state) {
    rasterizer.Render(model, kinematics, camera, &raster);
    benchmark::DoNotOptimize(raster.depth.data);
  }
  state.counters["covered_px"] = cv::countNonZero(raster.part >= 0);
}
BENCHMARK(BM_RasterizeBody640x480)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vmocap
