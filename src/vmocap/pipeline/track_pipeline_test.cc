#include "vmocap/pipeline/track_pipeline.h"

#include <gtest/gtest.h>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

TEST(MotionFromTrajectory, GivesAllLandmarksProjected) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Trajectory t;
  t.first_frame = 5;
  t.poses.resize(3);
  const MotionFile m = MotionFromTrajectory(model, camera, t, "v.mp4", 25, {1, 2, 3}, {});
  ASSERT_EQ(m.frames.size(), 3u);
  EXPECT_EQ(m.frames[0].frame, 5);
  EXPECT_EQ(m.width, 320);
  EXPECT_DOUBLE_EQ(*m.frames[2].residual, 3);
  EXPECT_FALSE(m.frames[0].confidence.has_value());
  ASSERT_TRUE(m.frames[0].joints3d.has_value());
  const Eigen::Vector3d head = (*m.frames[0].joints3d)[Index(Landmark::kHeadTop)];
  EXPECT_LT((m.frames[0].joints[Index(Landmark::kHeadTop)] - camera.Project(head)).norm(), 1e-12);
}

TEST(ParseInitialTrajectory, NamesAndErrors) {
  EXPECT_EQ(ParseInitialTrajectory("linear"), InitialTrajectoryKind::kLinear);
  EXPECT_EQ(ParseInitialTrajectory("template-ik"), InitialTrajectoryKind::kTemplateIk);
  EXPECT_THROW(ParseInitialTrajectory("spline"), InputError);
}

}  // namespace
}  // namespace vmocap
