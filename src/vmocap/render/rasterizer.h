// Rasteriser of the body model's part shapes: for a pose and a camera, which part covers each
// pixel, the 3D surface point under it and its depth (z-buffer, so self-occlusion is right). The
// synthetic renderer shades these pixels; the gradient tracker takes one equation per covered
// pixel. It runs every solver iteration, so it allocates nothing once the buffers have their size.
//
// Shapes. Each part is a tapered elliptic capsule along its segment (joint -> end_in_part): the
// convex hull of two ellipsoids centred on the joint and on the segment end, whose half-widths
// across the segment are BodyDimensions::radius_start and radius_end (x = left-right, z =
// front-back; for the foot, whose segment runs forward, "z" is the vertical half-thickness). The
// end ellipsoids make neighbouring parts overlap at their joints, so the figure has no gaps. The
// head is one ellipsoid spanning its segment (neck end to the crown). Rays are cast exactly through
// pixel centres (integer pixel coordinates).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"

namespace vmocap {

// Per-pixel output of the rasteriser, all width x height.
struct PartRaster {
  cv::Mat part;   // CV_8S: part index 0..15 covering the pixel, -1 for background
  cv::Mat depth;  // CV_32F: camera z of the visible surface point, metres (+inf for background)
  cv::Mat
      surface;     // CV_32FC3: visible surface point in the camera frame, metres (0 for background)
  cv::Mat normal;  // CV_32FC3: outward unit surface normal in the camera frame (0 for background)
  cv::Rect bounds;  // bounding box of covered pixels (empty when nothing is covered)
};

// Shapes of the parts: each part is a tapered elliptic solid along its segment, sized by the
// model's BodyDimensions radii; the head is an ellipsoid.
class Rasterizer {
 public:
  // Rasterises `model` posed as `kinematics`, seen by `camera`, into `raster` (resized to the
  // camera's image size on first use). Parts whose bit is clear in `part_mask` (bit i = part i) are
  // not drawn and do not occlude. Only each part's projected bounding box is visited, and only the
  // previous `bounds` are cleared: pixels outside `raster->bounds` are background (do not write
  // into a raster you reuse).
  void Render(const BodyModel& model,
              const BodyKinematics& kinematics,
              const PinholeCamera& camera,
              PartRaster* raster,
              std::uint32_t part_mask = 0xFFFF);

  // Returns the camera z (metres) where the ray through `pixel` first enters `part`'s shape alone
  // (ignoring every other part), or +inf when the ray misses it. Used for per-landmark visibility.
  static double PartEntryDepth(const BodyModel& model,
                               const BodyKinematics& kinematics,
                               const PinholeCamera& camera,
                               Part part,
                               const Eigen::Vector2d& pixel);

  // Returns the surface point's coordinates in `part`'s own frame (to attach texture or appearance
  // to it).
  static Eigen::Vector3d PointInPart(const BodyKinematics& kinematics,
                                     Part part,
                                     const Eigen::Vector3d& p_camera) {
    return kinematics.camera_from_part[Index(part)].transpose() *
           (p_camera - kinematics.joint_position[Index(part)]);
  }
};

// Returns per-landmark visibility for one frame: a landmark is visible when it projects inside the
// image and the rendered surface at its (rounded) pixel is not nearer than its own part's surface
// there (the part carrying it, and the part whose segment ends at it) by more than `tolerance_m`.
// `raster` is the full-figure raster of `kinematics` seen by `camera`.
std::array<bool, kNumLandmarks> LandmarkVisibility(const BodyModel& model,
                                                   const BodyKinematics& kinematics,
                                                   const PinholeCamera& camera,
                                                   const PartRaster& raster,
                                                   double tolerance_m = 0.03);

}  // namespace vmocap
