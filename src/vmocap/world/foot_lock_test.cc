// GroundingShifts, ReachWithLeg and LockFeet: feet put on the floor, a planted foot held still,
// pinned frames (keyframes) unchanged.
#include "vmocap/world/foot_lock.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "vmocap/world/testing/world_clips.h"

namespace vmocap {
namespace {

Eigen::Quaterniond RandomTurn(std::mt19937& rng, double max_rad) {
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(max_rad * u(rng), axis));
}

TEST(FootLockTest, GroundingShiftsPutTheLowestRestingPointOnTheFloor) {
  std::vector<FootMeasure> feet(5);
  std::vector<FootContacts> contacts(5, FootContacts{});
  for (int i = 0; i < 5; ++i) feet[i] = {{0.1, 0.1, 0.2, 0.25}, {0, 0, 0, 0}};
  feet[0].height_m = {0.03, 0.05, 0.2, 0.25};
  contacts[0] = {true, true, false, false};  // lowest resting point 0.03
  feet[4].height_m = {0.08, 0.05, 0.2, 0.25};
  contacts[4] = {false, true, false, false};  // 0.05
  feet[2].height_m = {0.01, 0.3, 0.3, 0.3};   // interpolated 0.04, capped at its lowest point
  const std::vector<double> shifts = GroundingShifts(feet, contacts);
  EXPECT_DOUBLE_EQ(shifts[0], 0.03);
  EXPECT_DOUBLE_EQ(shifts[1], 0.035);
  EXPECT_DOUBLE_EQ(shifts[2], 0.01);
  EXPECT_DOUBLE_EQ(shifts[3], 0.045);
  EXPECT_DOUBLE_EQ(shifts[4], 0.05);
  EXPECT_EQ(GroundingShifts(feet, std::vector<FootContacts>(5, FootContacts{})),
            std::vector<double>(5, 0.0));
}

TEST(FootLockTest, ReachWithLegPutsTheAnkleOnTheTargetAndKeepsTheFoot) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  for (int trial = 0; trial < 50; ++trial) {
    BodyPose pose = testing::StandingPose(model);
    for (Part p : {Part::kWaist, Part::kLThigh, Part::kLShin, Part::kLFoot}) {
      pose.rotation[Index(p)] = RandomTurn(rng, 0.3) * pose.rotation[Index(p)];
    }
    pose.rotation[Index(Part::kLShin)] =
        Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitX())) *
        pose.rotation[Index(Part::kLShin)];  // a bent knee
    BodyKinematics before, after;
    ForwardKinematics(model, pose, &before);
    const Eigen::Vector3d target =
        before.joint_position[Index(Part::kLFoot)] + Eigen::Vector3d(u(rng), u(rng), u(rng));
    ASSERT_TRUE(ReachWithLeg(model, Part::kLFoot, target, &pose));
    ForwardKinematics(model, pose, &after);
    EXPECT_NEAR((after.joint_position[Index(Part::kLFoot)] - target).norm(), 0, 1e-9);
    EXPECT_NEAR(
        (after.camera_from_part[Index(Part::kLFoot)] - before.camera_from_part[Index(Part::kLFoot)])
            .norm(),
        0,
        1e-9);
    EXPECT_NEAR(
        (after.joint_position[Index(Part::kLThigh)] - before.joint_position[Index(Part::kLThigh)])
            .norm(),
        0,
        1e-12);
    // The other leg is untouched.
    EXPECT_NEAR(
        (after.joint_position[Index(Part::kRFoot)] - before.joint_position[Index(Part::kRFoot)])
            .norm(),
        0,
        1e-12);
  }
  BodyPose pose = testing::StandingPose(model);
  EXPECT_FALSE(ReachWithLeg(model, Part::kRFoot, Eigen::Vector3d(0, 3, 0), &pose));  // too far
}

std::vector<std::array<Eigen::Vector3d, 4>> PointsOf(const BodyModel& model,
                                                     const std::vector<BodyPose>& poses) {
  std::vector<std::array<Eigen::Vector3d, 4>> points;
  BodyKinematics k;
  for (const BodyPose& pose : poses) {
    ForwardKinematics(model, pose, &k);
    points.push_back(FootPoints(model, k));
  }
  return points;
}

// The walk with its root wobbling along the floor: the stance feet skate.
std::vector<BodyPose> SkatingWalk(const MotionClip& clip) {
  std::vector<BodyPose> poses = clip.poses;
  std::mt19937 rng(11);
  std::normal_distribution<double> wobble(0, 0.01);
  for (BodyPose& pose : poses) {
    pose.root_position.x() += wobble(rng);
    pose.root_position.z() += wobble(rng);
  }
  return poses;
}

TEST(FootLockTest, APlantedFootIsHeldStillAndPinnedFramesStay) {
  const MotionClip clip = testing::FlatFootWalk();
  const BodyModel model(clip.dimensions);
  const std::vector<BodyPose> skating = SkatingWalk(clip);
  const std::vector<FootContacts> contacts = DetectContacts(model, clip.poses, clip.fps);
  const std::vector<int> pinned = {0, 75, 149};
  const std::vector<BodyPose> locked = LockFeet(model, skating, contacts, pinned, clip.fps);
  ASSERT_EQ(locked.size(), skating.size());
  for (int i : pinned) {
    EXPECT_EQ(locked[i].root_position, skating[i].root_position);
    for (int p = 0; p < kNumParts; ++p)
      EXPECT_EQ(locked[i].rotation[p].coeffs(), skating[i].rotation[p].coeffs());
  }
  // Skate per contact frame: the least horizontal move of a point of the foot resting in both
  // frames (the held one moves least), before and after.
  auto skate = [&](const std::vector<BodyPose>& poses) {
    const std::vector<std::array<Eigen::Vector3d, 4>> points = PointsOf(model, poses);
    double sum = 0, worst = 0;
    int n = 0;
    for (size_t i = 1; i < poses.size(); ++i) {
      for (int side = 0; side < 2; ++side) {
        double least = HUGE_VAL;
        for (int p = 2 * side; p < 2 * side + 2; ++p) {
          if (!contacts[i][p] || !contacts[i - 1][p]) continue;
          Eigen::Vector3d d = points[i][p] - points[i - 1][p];
          d.y() = 0;
          least = std::min(least, d.norm());
        }
        if (least == HUGE_VAL) continue;
        sum += least;
        worst = std::max(worst, least);
        ++n;
      }
    }
    return std::make_pair(sum / n, worst);
  };
  const auto [skate_before, worst_before] = skate(skating);
  const auto [skate_after, worst_after] = skate(locked);
  EXPECT_GT(skate_before, 0.01);
  // Where the wobbled hip leaves the held place out of the straightened leg's reach, the foot
  // gives way along the floor (kHeightOverSlide) rather than rising: a little skate remains.
  EXPECT_LT(skate_after, 0.0025);
  // Runs holding a pinned frame move only by what the pinned frame itself allows.
  EXPECT_LT(worst_after, 0.04) << worst_before;
}

// A held place out of the leg's reach: the foot stays nearer the floor than the leg stretched
// straight at the place would hold it, giving way along the floor instead.
TEST(FootLockTest, AnOutOfReachPlaceKeepsTheFootNearTheFloor) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const BodyPose standing = testing::StandingPose(model);
  std::vector<BodyPose> poses(12, standing);
  std::vector<FootContacts> contacts(12, FootContacts{true, true, false, false});
  // The body drifts 20 cm forward over the run while the left foot is held where frame 0 has it.
  for (int i = 0; i < 12; ++i) poses[i].root_position.z() -= 0.2 * i / 11.0;
  const std::vector<BodyPose> locked = LockFeet(model, poses, contacts, {0}, 30);
  const std::vector<std::array<Eigen::Vector3d, 4>> points = PointsOf(model, locked);
  // The plain stretch: the last frame's ankle sent straight at the held place.
  BodyPose stretched = poses[11];
  BodyKinematics k;
  ForwardKinematics(model, stretched, &k);
  const Eigen::Vector3d held = points[0][0];
  EXPECT_FALSE(ReachWithLeg(model,
                            Part::kLFoot,
                            k.joint_position[Index(Part::kLFoot)] + held - FootPoints(model, k)[0],
                            &stretched));
  ForwardKinematics(model, stretched, &k);
  const double stretched_lift = -FootPoints(model, k)[0].y();  // scene y is down
  const double lift = -std::max(points[11][0].y(), points[11][1].y());
  EXPECT_GT(stretched_lift, 0.015);
  EXPECT_LT(lift, 0.8 * stretched_lift);
  for (int i = 0; i < 12; ++i) {
    EXPECT_LT(-std::max(points[i][0].y(), points[i][1].y()), 0.02) << "frame " << i;
  }
  // The far frames could not reach: the foot moved with the body, less than the body.
  const double moved = (points[11][0] - held).norm();
  EXPECT_GT(moved, 0.005);
  EXPECT_LT(moved, 0.2);
}

// A standing pose of `model` with the left foot turned toe-down and its heel on the floor: the
// toe below it.
BodyPose HeelDownToeBelow(const BodyModel& model) {
  BodyPose pose = testing::StandingPose(model);
  pose.rotation[Index(Part::kLFoot)] =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  pose.root_position.y() -= FootPoints(model, k)[0].y();
  return pose;
}

// A foot held by its heel and turned toe-down is pitched up about the heel: the toe does not go
// through the floor.
TEST(FootLockTest, AHeldHeelKeepsTheToeOutOfTheFloor) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const BodyPose pose = HeelDownToeBelow(model);
  const std::vector<BodyPose> poses(10, pose);
  const std::vector<std::array<Eigen::Vector3d, 4>> before = PointsOf(model, poses);
  ASSERT_GT(before[0][1].y(), before[0][0].y() + 0.02) << "the toe is the lower point";
  std::vector<FootContacts> contacts(10, FootContacts{true, false, false, false});  // the heel
  const std::vector<BodyPose> locked = LockFeet(model, poses, contacts, {}, 30);
  const std::vector<std::array<Eigen::Vector3d, 4>> after = PointsOf(model, locked);
  for (int i = 0; i < 10; ++i) {
    EXPECT_NEAR(after[i][0].y(), 0, 1e-6) << "the heel on the floor, frame " << i;
    EXPECT_NEAR(after[i][1].y(), 0, 1e-6) << "the toe up to the floor, frame " << i;
    EXPECT_NEAR((after[i][0] - before[i][0]).norm(), 0, 0.01) << "the heel held, frame " << i;
  }
}

// The pitch that keeps a held heel's toe out of the floor eases in and out around the run like
// the held place: the foot's angle has no step at the run's edges.
TEST(FootLockTest, TheFootsPitchEasesInAndOutOfARun) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const BodyPose pose = HeelDownToeBelow(model);
  const int n = 20, first = 8, last = 11;
  std::vector<FootContacts> contacts(n, FootContacts{});
  for (int i = first; i <= last; ++i) contacts[i] = FootContacts{true, false, false, false};
  const std::vector<BodyPose> locked =
      LockFeet(model, std::vector<BodyPose>(n, pose), contacts, {}, 30);
  // The foot's angle below the horizontal, heel to toe (scene y is down).
  std::vector<double> angle;
  for (const auto& p : PointsOf(model, locked)) {
    const Eigen::Vector3d along = p[1] - p[0];
    angle.push_back(std::atan2(along.y(), std::hypot(along.x(), along.z())));
  }
  const double toe_down = angle[0];
  ASSERT_GT(toe_down, 0.1);
  for (int i = first; i <= last; ++i) EXPECT_NEAR(angle[i], 0, 1e-4) << "frame " << i;
  for (int d = 1; d <= 4; ++d) {
    EXPECT_GT(angle[first - d], angle[first - d + 1] + 1e-4) << "eased in, " << d << " before";
    EXPECT_GT(angle[last + d], angle[last + d - 1] + 1e-4) << "eased out, " << d << " after";
  }
  EXPECT_NEAR(angle[first - 6], toe_down, 1e-9);
  EXPECT_NEAR(angle[last + 6], toe_down, 1e-9);
}

TEST(FootLockTest, HeldFeetStandOnTheFloor) {
  const MotionClip clip = testing::FlatFootWalk();
  const BodyModel model(clip.dimensions);
  // Sunk 2 cm into the floor, with a wobble: the held feet come up onto it, the knees bending.
  std::vector<BodyPose> sunk = SkatingWalk(clip);
  for (BodyPose& pose : sunk) pose.root_position.y() += 0.02;
  const std::vector<FootContacts> contacts = DetectContacts(model, clip.poses, clip.fps);
  const std::vector<BodyPose> locked = LockFeet(model, sunk, contacts, {}, clip.fps);
  const std::vector<std::array<Eigen::Vector3d, 4>> points = PointsOf(model, locked);
  for (size_t i = 0; i < locked.size(); ++i) {
    for (int side = 0; side < 2; ++side) {
      // The held point is on the floor; scene y is down. The lowest resting point may be up to the
      // anchor's switching margin (1 cm) below the held one.
      double lowest = -HUGE_VAL;
      for (int p = 2 * side; p < 2 * side + 2; ++p) {
        if (contacts[i][p]) lowest = std::max(lowest, points[i][p].y());
      }
      if (lowest != -HUGE_VAL) {
        EXPECT_NEAR(lowest, 0, 0.015) << "frame " << i << " side " << side;
      }
      // No foot goes through the floor, in contact or swinging between contacts.
      for (int p = 2 * side; p < 2 * side + 2; ++p) {
        EXPECT_LE(points[i][p].y(), 0.001) << "frame " << i << " point " << p;
      }
    }
  }
}

}  // namespace
}  // namespace vmocap
