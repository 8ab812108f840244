#include "vmocap/core/camera.h"

#include <cmath>

namespace vmocap {

PinholeCamera PinholeCamera::Default(int width, int height) {
  PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy =
      0.5 * width / std::tan(M_PI / 6.0);  // 60 degrees horizontal field of view
  camera.cx = 0.5 * (width - 1);
  camera.cy = 0.5 * (height - 1);
  return camera;
}

Eigen::Matrix<double, 2, 3> PinholeCamera::ProjectJacobian(const Eigen::Vector3d& p_camera) const {
  const double inv_z = 1.0 / p_camera.z();
  Eigen::Matrix<double, 2, 3> J;
  J << fx * inv_z, 0, -fx * p_camera.x() * inv_z * inv_z,  //
      0, fy * inv_z, -fy * p_camera.y() * inv_z * inv_z;
  return J;
}

bool PinholeCamera::IsValid() const {
  return std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy) &&
         fx > 0 && fy > 0 && width > 0 && height > 0;
}

}  // namespace vmocap
