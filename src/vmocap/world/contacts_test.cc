// DetectContacts: resting feet found, lifted and sliding ones not; short runs and gaps cleaned.
#include "vmocap/world/contacts.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "vmocap/world/testing/world_clips.h"

namespace vmocap {
namespace {

constexpr double kFps = 30;

// A standing pose whose left thigh is turned forward by `degrees` (the left foot off the floor).
BodyPose LeftLegLifted(const BodyModel& model, double degrees) {
  BodyPose pose = testing::StandingPose(model);
  pose.rotation[Index(Part::kLThigh)] = Eigen::Quaterniond(
      Eigen::AngleAxisd(degrees * std::numbers::pi / 180, Eigen::Vector3d::UnitX()));
  return pose;
}

TEST(ContactsTest, StandingFeetRestAndALiftedFootDoesNot) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  std::vector<BodyPose> poses(40, testing::StandingPose(model));
  for (int i = 10; i < 20; ++i) poses[i] = LeftLegLifted(model, 40);
  const std::vector<FootContacts> contacts = DetectContacts(model, poses, kFps);
  ASSERT_EQ(contacts.size(), poses.size());
  for (int i = 0; i < 40; ++i) {
    // The lift is instantaneous: the frames either side of it move (speed), so are not checked.
    if (i == 9 || i == 10 || i == 19 || i == 20) continue;
    const bool lifted = i >= 10 && i < 20;
    EXPECT_EQ(contacts[i][0], !lifted) << "l_heel, frame " << i;
    EXPECT_EQ(contacts[i][1], !lifted) << "l_toe, frame " << i;
    EXPECT_TRUE(contacts[i][2]) << "r_heel, frame " << i;
    EXPECT_TRUE(contacts[i][3]) << "r_toe, frame " << i;
  }
}

TEST(ContactsTest, ShortBlipsAndGapsAreCleaned) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  std::vector<BodyPose> poses(40, testing::StandingPose(model));
  poses[8].root_position.y() -= 0.08;  // one frame up: a gap in a contact, filled
  for (int i = 20; i < 40; ++i) poses[i].root_position.y() -= 0.3;
  poses[30].root_position.y() += 0.3;  // one frame down: a contact too short, dropped
  ContactOptions options;
  options.min_duration_s = 0.1;  // 3 frames
  options.local_floor_quantile = 0;
  options.window_s = 2;
  const std::vector<FootContacts> contacts = DetectContacts(model, poses, kFps, options);
  for (int p = 0; p < kNumFootPoints; ++p) {
    EXPECT_TRUE(contacts[8][p]);
    EXPECT_FALSE(contacts[30][p]);
    EXPECT_FALSE(contacts[25][p]);
  }
}

TEST(ContactsTest, ASlidingFootIsNotInContact) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  std::vector<BodyPose> poses(30, testing::StandingPose(model));
  for (int i = 0; i < 30; ++i) poses[i].root_position.x() += 2.0 * i / kFps;  // 2 m/s
  for (const FootContacts& c : DetectContacts(model, poses, kFps)) {
    for (bool on : c) EXPECT_FALSE(on);
  }
}

TEST(ContactsTest, TheLocalFloorFollowsASlowDrift) {
  // The whole figure drifts 20 cm up over the clip (a floor misjudged): the feet still rest.
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  std::vector<BodyPose> poses(60, testing::StandingPose(model));
  for (int i = 0; i < 60; ++i) poses[i].root_position.y() -= 0.2 * i / 59;
  const std::vector<FootContacts> contacts = DetectContacts(model, poses, kFps);
  for (int i = 0; i < 60; ++i) EXPECT_TRUE(contacts[i][1]) << "frame " << i;
}

TEST(ContactsTest, TheWalksStanceFeetRest) {
  const MotionClip clip = testing::FlatFootWalk();
  const BodyModel model(clip.dimensions);
  const std::vector<FootContacts> contacts = DetectContacts(model, clip.poses, clip.fps);
  const std::vector<FootMeasure> feet = MeasureFeet(model, clip.poses, clip.fps);
  int both_off = 0, resting = 0, found = 0;
  for (size_t i = 0; i < feet.size(); ++i) {
    bool any = false;
    for (int p = 0; p < kNumFootPoints; ++p) {
      any = any || contacts[i][p];
      if (feet[i].height_m[p] < 0.005 && feet[i].speed_mps[p] < 0.3) {
        ++resting;
        found += contacts[i][p];
      }
    }
    both_off += !any;
  }
  EXPECT_EQ(both_off, 0);  // a walk always has a foot down
  EXPECT_GT(found, 0.95 * resting);
}

TEST(ContactsTest, BadOptionsAreProgrammingErrors) {
  ContactOptions options;
  options.local_floor_quantile = 1.5;
  EXPECT_THROW(options.Check(), std::logic_error);
}

}  // namespace
}  // namespace vmocap
