#include "vmocap/synth/builtin_motions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

// Lowest point of each foot shape (scene y is down): the heel and toe ends of the foot.
double FootBottomY(const BodyModel& model, const BodyKinematics& k, Part foot) {
  const BodyDimensions& d = model.dimensions();
  return std::max(k.joint_position[Index(foot)].y() + d.radius_start[Index(foot)].y(),
                  k.ToCamera(foot, model.end_in_part(foot)).y() + d.radius_end[Index(foot)].y());
}

TEST(BuiltinMotionsTest, EveryMotionStandsOnTheFloor) {
  for (const std::string& name : BuiltinMotionNames()) {
    const MotionClip clip = BuiltinMotion(name);
    EXPECT_DOUBLE_EQ(clip.fps, 30.0) << name;
    ASSERT_GE(clip.poses.size(), 30u) << name;
    const BodyModel model(clip.dimensions);
    BodyKinematics k;
    for (size_t f = 0; f < clip.poses.size(); ++f) {
      ForwardKinematics(model, clip.poses[f], &k);
      const double left = FootBottomY(model, k, Part::kLFoot),
                   right = FootBottomY(model, k, Part::kRFoot);
      EXPECT_NEAR(std::max(left, right), 0.0, 1e-9) << name << " frame " << f;
      const Landmarks3d l = LandmarkPositions(model, k);
      EXPECT_LT(l[Index(Landmark::kHeadTop)].y(), -1.0)
          << name << " frame " << f << ": head above 1 m";
    }
  }
}

TEST(BuiltinMotionsTest, WalkTravelsForwardWithSwingingArmsAndLittleFootSlip) {
  const MotionClip clip = BuiltinMotion("walk");
  EXPECT_NEAR(static_cast<double>(clip.poses.size()), 150, 5);
  const BodyModel model(clip.dimensions);
  BodyKinematics k;
  // Forward is the waist's -z; the walk heads along the scene's -z.
  const double travel_m =
      clip.poses.front().root_position.z() - clip.poses.back().root_position.z();
  const double speed = travel_m / ((clip.poses.size() - 1) / clip.fps);
  EXPECT_GT(speed, 0.8);
  EXPECT_LT(speed, 1.6);
  double wrist_min = 1e9, wrist_max = -1e9, slip_sum = 0;
  int grounded = 0;
  Eigen::Vector3d previous_toe;
  for (size_t f = 0; f < clip.poses.size(); ++f) {
    ForwardKinematics(model, clip.poses[f], &k);
    const Landmarks3d l = LandmarkPositions(model, k);
    const double wrist_forward = l[Index(Landmark::kPelvis)].z() - l[Index(Landmark::kLWrist)].z();
    wrist_min = std::min(wrist_min, wrist_forward);
    wrist_max = std::max(wrist_max, wrist_forward);
    const Eigen::Vector3d toe = l[Index(Landmark::kRToe)];
    // A toe on the floor (within 5 mm) should hardly move horizontally (no skating).
    const double toe_bottom = toe.y() + model.dimensions().radius_end[Index(Part::kRFoot)].y();
    if (f > 0 && toe_bottom > -0.005) {
      slip_sum += std::hypot(toe.x() - previous_toe.x(), toe.z() - previous_toe.z()) * clip.fps;
      ++grounded;
    }
    previous_toe = toe;
  }
  EXPECT_GT(wrist_max - wrist_min, 0.25) << "arm swing, metres";
  ASSERT_GT(grounded, 20);
  EXPECT_LT(slip_sum / grounded, 0.1 * speed) << "mean speed of the grounded foot, m/s";
}

TEST(BuiltinMotionsTest, ShelfReachesHighThenLow) {
  const MotionClip clip = BuiltinMotion("shelf");
  EXPECT_NEAR(static_cast<double>(clip.poses.size()), 40, 2);
  const BodyModel model(clip.dimensions);
  BodyKinematics k;
  int high_frame = -1, low_frame = -1;
  for (size_t f = 0; f < clip.poses.size(); ++f) {
    ForwardKinematics(model, clip.poses[f], &k);
    const Landmarks3d l = LandmarkPositions(model, k);
    const double hand = l[Index(Landmark::kLHandTip)].y();
    if (high_frame < 0 && hand < l[Index(Landmark::kHeadTop)].y() - 0.3)
      high_frame = static_cast<int>(f);
    if (high_frame >= 0 && low_frame < 0 && hand > -0.4) low_frame = static_cast<int>(f);
  }
  EXPECT_GE(high_frame, 0) << "the hand never rises 30 cm above the head";
  EXPECT_GT(low_frame, high_frame) << "the hand never comes down below 40 cm after reaching up";
}

TEST(BuiltinMotionsTest, UnknownNameIsAnInputError) {
  EXPECT_THROW(BuiltinMotion("moonwalk"), InputError);
  EXPECT_THROW(BuiltinMotion(""), InputError);
}

}  // namespace
}  // namespace vmocap
