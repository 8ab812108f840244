// Rasteriser of the body model's part shapes: for a pose and a camera, which part covers each pixel, the
// 3D surface point under it and its depth (z-buffer, so self-occlusion is right). The synthetic renderer
// shades these pixels; the gradient tracker takes one equation per covered pixel. It runs every solver
// iteration, so it allocates nothing once the buffers have their size.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"

namespace vmocap {

// Per-pixel output of the rasteriser, all width x height.
struct PartRaster {
  cv::Mat part;     // CV_8S: part index 0..15 covering the pixel, -1 for background
  cv::Mat depth;    // CV_32F: camera z of the visible surface point, metres (+inf for background)
  cv::Mat surface;  // CV_32FC3: visible surface point in the camera frame, metres
  cv::Mat normal;   // CV_32FC3: outward unit surface normal in the camera frame
  cv::Rect bounds;  // bounding box of covered pixels (empty when nothing is covered)
};

// Shapes of the parts: each part is a tapered elliptic solid along its segment, sized by the model's
// BodyDimensions radii; the head is an ellipsoid.
class Rasterizer {
 public:
  // Rasterises `model` posed as `kinematics`, seen by `camera`, into `raster` (resized to the camera's
  // image size on first use). Parts whose bit is clear in `part_mask` (bit i = part i) are not drawn and
  // do not occlude.
  void Render(const BodyModel& model,
              const BodyKinematics& kinematics,
              const PinholeCamera& camera,
              PartRaster* raster,
              std::uint32_t part_mask = 0xFFFF);

  // Returns the surface point's coordinates in `part`'s own frame (to attach texture or appearance to it).
  static Eigen::Vector3d PointInPart(const BodyKinematics& kinematics, Part part, const Eigen::Vector3d& p_camera) {
    return kinematics.camera_from_part[Index(part)].transpose() * (p_camera - kinematics.joint_position[Index(part)]);
  }
};

}  // namespace vmocap
