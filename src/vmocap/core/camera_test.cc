#include "vmocap/core/camera.h"

#include <gtest/gtest.h>

namespace vmocap {
namespace {

TEST(PinholeCamera, DefaultHasSixtyDegreeFieldOfView) {
  const PinholeCamera c = PinholeCamera::Default(640, 480);
  EXPECT_NEAR(c.fx, 554.2562584, 1e-6);
  EXPECT_DOUBLE_EQ(c.cx, 319.5);
  EXPECT_DOUBLE_EQ(c.cy, 239.5);
  // The image edge (pixel centre -0.5) sits at 30 degrees.
  EXPECT_NEAR(c.Project(Eigen::Vector3d(-std::tan(M_PI / 6), 0, 1)).x(), -0.5, 1e-9);
}

TEST(PinholeCamera, ProjectUnprojectRoundTrip) {
  const PinholeCamera c = PinholeCamera::Default(640, 480);
  const Eigen::Vector2d px(12.25, 400.5);
  EXPECT_LT((c.Project(c.Unproject(px, 3.7)) - px).norm(), 1e-12);
}

TEST(PinholeCamera, ProjectJacobianMatchesFiniteDifferences) {
  const PinholeCamera c = PinholeCamera::Default(640, 480);
  const Eigen::Vector3d p(0.3, -0.4, 2.5);
  const Eigen::Matrix<double, 2, 3> J = c.ProjectJacobian(p);
  for (int a = 0; a < 3; ++a) {
    const Eigen::Vector3d d = 1e-6 * Eigen::Vector3d::Unit(a);
    const Eigen::Vector2d numeric = (c.Project(p + d) - c.Project(p - d)) / 2e-6;
    EXPECT_LT((numeric - J.col(a)).norm(), 1e-5);
  }
}

}  // namespace
}  // namespace vmocap
