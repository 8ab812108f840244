// Test support of the refinement's tests (not part of the library): a standing pose, landmark
// distances and a fixture with a 1.7 m body seen by a 320x240 camera.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <numeric>
#include <utility>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/landmarks.h"

namespace vmocap::testing {

inline constexpr int kWidth = 320, kHeight = 240;

// A pose 3 m in front of the camera with the limbs turned in the image plane.
inline BodyPose StandingPose() {
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0.05, -0.02, 3.0);
  auto rot_z = [](double a) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
  };
  pose.rotation[Index(Part::kLUpperArm)] = rot_z(-0.45);
  pose.rotation[Index(Part::kRUpperArm)] = rot_z(0.5);
  pose.rotation[Index(Part::kLForearm)] = rot_z(-0.3);
  pose.rotation[Index(Part::kRForearm)] = rot_z(0.35);
  pose.rotation[Index(Part::kLThigh)] = rot_z(-0.12);
  pose.rotation[Index(Part::kRThigh)] = rot_z(0.1);
  pose.rotation[Index(Part::kLShin)] = rot_z(0.08);
  return pose;
}

// Returns the mean and max landmark distance between two poses, pixels.
inline std::pair<double, double> LandmarkError(const BodyModel& model,
                                               const PinholeCamera& camera,
                                               const BodyPose& a,
                                               const BodyPose& b) {
  const std::array<double, kNumLandmarks> d = LandmarkDistancesPx(model, camera, a, b);
  return {std::accumulate(d.begin(), d.end(), 0.0) / kNumLandmarks,
          *std::max_element(d.begin(), d.end())};
}

// A 1.7 m body model seen by the default kWidth x kHeight camera.
class RefineTest : public ::testing::Test {
 protected:
  RefineTest()
      : model_(BodyDimensions::ForHeight(1.7)), camera_(PinholeCamera::Default(kWidth, kHeight)) {}
  BodyModel model_;
  PinholeCamera camera_;
};

}  // namespace vmocap::testing
