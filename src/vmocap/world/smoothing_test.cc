// SmoothTrajectory: jitter lowered, the smooth motion kept, pinned (key) frames exact.
#include "vmocap/world/smoothing.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace vmocap {
namespace {

// A smooth swing of the root and the left forearm, and the same with jitter added.
struct Swing {
  Trajectory clean, noisy;
};

Swing MakeSwing(int n) {
  Swing s;
  s.clean.first_frame = s.noisy.first_frame = 10;
  std::mt19937 rng(5);
  std::normal_distribution<double> jitter(0, 0.005);
  for (int i = 0; i < n; ++i) {
    const double t = i / 30.0;
    BodyPose pose;
    pose.root_position = Eigen::Vector3d(0.5 * std::sin(2 * t), 0.1 * std::cos(3 * t), 3 + t);
    pose.rotation[Index(Part::kLForearm)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * std::sin(4 * t), Eigen::Vector3d::UnitZ()));
    s.clean.poses.push_back(pose);
    pose.root_position += Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    pose.rotation[Index(Part::kLForearm)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(10 * jitter(rng), Eigen::Vector3d::UnitX())) *
        pose.rotation[Index(Part::kLForearm)];
    s.noisy.poses.push_back(pose);
  }
  return s;
}

double Jitter(const Trajectory& t) {
  double sum = 0;
  for (size_t i = 1; i + 1 < t.poses.size(); ++i) {
    sum +=
        (t.poses[i - 1].root_position - 2 * t.poses[i].root_position + t.poses[i + 1].root_position)
            .norm();
  }
  return sum / (t.poses.size() - 2);
}

double RootError(const Trajectory& a, const Trajectory& b) {
  double sum = 0;
  for (size_t i = 0; i < a.poses.size(); ++i)
    sum += (a.poses[i].root_position - b.poses[i].root_position).norm();
  return sum / a.poses.size();
}

double ForearmError(const Trajectory& a, const Trajectory& b) {
  double sum = 0;
  for (size_t i = 0; i < a.poses.size(); ++i) {
    sum += a.poses[i].rotation[Index(Part::kLForearm)].angularDistance(
        b.poses[i].rotation[Index(Part::kLForearm)]);
  }
  return sum / a.poses.size();
}

TEST(SmoothingTest, WeightHalvesTheGainAtTheCutoff) {
  const double lambda = SmoothingWeight(6, 30);
  const double w = 2 * std::numbers::pi * 6 / 30;
  const double g = 2 - 2 * std::cos(w);
  EXPECT_NEAR(1 / (1 + lambda * g * g), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(SmoothingWeight(20, 30), 1.0 / 16);  // above Nyquist: w = pi
}

TEST(SmoothingTest, LowersJitterKeepsTheMotionAndPinsKeyframes) {
  const Swing s = MakeSwing(120);
  const std::vector<int> keys = {10, 50, 129};  // video frames (first_frame is 10)
  const Trajectory smoothed = SmoothTrajectory(s.noisy, keys, 30);
  ASSERT_EQ(smoothed.poses.size(), s.noisy.poses.size());
  EXPECT_EQ(smoothed.first_frame, 10);
  for (int frame : keys) {
    const BodyPose& a = smoothed.at(frame);
    const BodyPose& b = s.noisy.at(frame);
    EXPECT_EQ(a.root_position, b.root_position);
    for (int p = 0; p < kNumParts; ++p) EXPECT_EQ(a.rotation[p].coeffs(), b.rotation[p].coeffs());
  }
  EXPECT_LT(Jitter(smoothed), 0.3 * Jitter(s.noisy));
  EXPECT_LT(RootError(smoothed, s.clean), 0.7 * RootError(s.noisy, s.clean));
  EXPECT_LT(ForearmError(smoothed, s.clean), 0.7 * ForearmError(s.noisy, s.clean));
  for (const BodyPose& pose : smoothed.poses) {
    for (const Eigen::Quaterniond& q : pose.rotation) EXPECT_NEAR(q.norm(), 1, 1e-12);
  }
}

TEST(SmoothingTest, QuaternionSignFlipsDoNotTurnTheBody) {
  Swing s = MakeSwing(60);
  for (size_t i = 0; i < s.noisy.poses.size(); i += 2) {
    auto& q = s.noisy.poses[i].rotation[Index(Part::kLForearm)];
    q.coeffs() = -q.coeffs();  // the same rotation
  }
  const Trajectory smoothed = SmoothTrajectory(s.noisy, {}, 30);
  EXPECT_LT(ForearmError(smoothed, s.clean), ForearmError(s.noisy, s.clean));
}

TEST(SmoothingTest, ShortTrajectoriesAreUnchanged) {
  const Swing s = MakeSwing(2);
  const Trajectory smoothed = SmoothTrajectory(s.noisy, {}, 30);
  EXPECT_EQ(smoothed.poses[1].root_position, s.noisy.poses[1].root_position);
}

TEST(SmoothingTest, BadOptionsAreProgrammingErrors) {
  EXPECT_THROW(SmoothingOptions{0}.Check(), std::logic_error);
  EXPECT_THROW(SmoothingOptions{NAN}.Check(), std::logic_error);
}

}  // namespace
}  // namespace vmocap
