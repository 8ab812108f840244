// Pinhole camera. Camera frame (CONTRACT.md): x right, y down, z forward along the optical axis,
// metres. Pixels: x right, y down, origin at the centre of the top-left pixel.
#pragma once

#include <Eigen/Core>

namespace vmocap {

// Intrinsics of an ideal pinhole camera (no distortion), focal lengths and principal point in
// pixels.
struct PinholeCamera {
  double fx = 0, fy = 0;      // focal lengths, pixels
  double cx = 0, cy = 0;      // principal point, pixels
  int width = 0, height = 0;  // image size, pixels

  // Returns the camera for a `width` x `height` image with the default 60 degree horizontal field
  // of view and the principal point at the image centre ((width-1)/2, (height-1)/2).
  static PinholeCamera Default(int width, int height);

  // Returns the pixel of camera-frame point `p_camera` (z > 0 expected).
  Eigen::Vector2d Project(const Eigen::Vector3d& p_camera) const {
    return {fx * p_camera.x() / p_camera.z() + cx, fy * p_camera.y() / p_camera.z() + cy};
  }
  // Returns d(pixel)/d(p_camera), 2x3, at camera-frame point `p_camera`.
  Eigen::Matrix<double, 2, 3> ProjectJacobian(const Eigen::Vector3d& p_camera) const;
  // Returns the camera-frame point at depth `z_m` (metres) that projects to `pixel`.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel, double z_m) const {
    return {(pixel.x() - cx) / fx * z_m, (pixel.y() - cy) / fy * z_m, z_m};
  }
  // Returns true when the intrinsics are finite and positive where they must be.
  bool IsValid() const;
};

}  // namespace vmocap
