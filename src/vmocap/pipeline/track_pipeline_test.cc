#include "vmocap/pipeline/track_pipeline.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "vmocap/core/error.h"
#include "vmocap/trajectory/keyframe_fit.h"
#include "vmocap/video/video_io.h"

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

TEST(MotionFromTrajectory, MarksWhatTheModelHides) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  Trajectory t;
  t.poses.resize(2);
  // A side view facing image left: the subject's right side is the far side.
  t.poses[0].root_position = Eigen::Vector3d(0, 0.1, 4.0);
  t.poses[0].rotation[0] = Eigen::Quaterniond(FacingRotation(Facing::kImageLeft));
  // The same pose beside the image.
  t.poses[1] = t.poses[0];
  t.poses[1].root_position.x() = 10.0;
  const MotionFile m = MotionFromTrajectory(model, camera, t, "v.mp4", 25);
  ASSERT_TRUE(m.frames[0].visible.has_value() && m.frames[1].visible.has_value());
  const auto& side = *m.frames[0].visible;
  for (Landmark l : {Landmark::kHeadTop, Landmark::kLShoulder, Landmark::kLElbow, Landmark::kLKnee})
    EXPECT_TRUE(side[Index(l)]) << LandmarkName(l);
  for (Landmark l : {Landmark::kRShoulder, Landmark::kRElbow, Landmark::kRHip, Landmark::kRKnee})
    EXPECT_FALSE(side[Index(l)]) << LandmarkName(l);
  for (bool v : *m.frames[1].visible) EXPECT_FALSE(v);
}

TEST(RefinementLevels, DeepensThePyramidWithTheBodysSize) {
  // A body at most 64 px tall on the coarsest level, and never fewer than the minimum.
  auto levels = [](double body_px, int min_levels) {
    return RefinementLevels(body_px, 64, 400, min_levels).levels;
  };
  EXPECT_EQ(levels(310, 4), 4);  // the 640x480 clips
  EXPECT_EQ(levels(512, 4), 4);
  EXPECT_EQ(levels(513, 4), 5);
  EXPECT_EQ(levels(870, 4), 5);  // the shelf reach at 1920x1440: levels 1..4 solved
  EXPECT_EQ(levels(1500, 4), 6);
  EXPECT_EQ(levels(100, 1), 2);
  EXPECT_EQ(levels(0, 1), 1);
  EXPECT_EQ(RefinementLevels(1e9, 64, 400, 4).levels, 8);  // the tracker's limit
}

TEST(RefinementLevels, StopsWhereTheBodyIsStillLargeEnough) {
  auto finest = [](double body_px) { return RefinementLevels(body_px, 64, 400, 4).finest_level; };
  EXPECT_EQ(finest(310), 0);  // the 640x480 clips
  EXPECT_EQ(finest(436), 0);  // the walk at 1920x1440
  EXPECT_EQ(finest(799), 0);
  EXPECT_EQ(finest(800), 1);
  EXPECT_EQ(finest(870), 1);  // the shelf reach at 1920x1440
  EXPECT_EQ(finest(1600), 2);
  // At least min_levels levels are solved from the finest one.
  const RefinementPyramid p = RefinementLevels(1600, 64, 400, 4);
  EXPECT_EQ(p.levels - p.finest_level, 4);
  EXPECT_EQ(p.levels, 6);
  // A finest level asked for stays where the body would allow a finer one.
  const RefinementPyramid asked = RefinementLevels(310, 64, 400, 2, 2);
  EXPECT_EQ(asked.finest_level, 2);
  EXPECT_EQ(asked.levels, 4);
}

TEST(ParseInitialTrajectory, NamesAndErrors) {
  EXPECT_EQ(ParseInitialTrajectory("linear"), InitialTrajectoryKind::kLinear);
  EXPECT_EQ(ParseInitialTrajectory("template-ik"), InitialTrajectoryKind::kTemplateIk);
  EXPECT_THROW(ParseInitialTrajectory("spline"), InputError);
}

// A grey 160x120 clip of `frames` frames and keys with the landmarks of a standing body at
// `keyframes`.
struct TinyClip {
  std::filesystem::path video;
  KeysFile keys;
  TinyClip(const std::string& name, int frames, const std::vector<int>& keyframes) {
    video = std::filesystem::path(testing::TempDir()) / (name + ".mp4");
    VideoWriter writer(video, 160, 120, 25);
    for (int i = 0; i < frames; ++i)
      writer.Write(cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 100, 110)));
    writer.Close();
    const BodyModel model(BodyDimensions::ForHeight(1.7));
    const PinholeCamera camera = PinholeCamera::Default(160, 120);
    BodyPose pose;
    pose.root_position = Eigen::Vector3d(0, 0.1, 3.5);
    BodyKinematics k;
    ForwardKinematics(model, pose, &k);
    const Landmarks3d p = LandmarkPositions(model, k);
    for (int frame : keyframes) {
      Keyframe kf;
      kf.frame = frame;
      for (int l = 0; l < kNumLandmarks; ++l) kf.joints[l] = camera.Project(p[l]);
      keys.keyframes.push_back(kf);
    }
  }
  ~TinyClip() { std::filesystem::remove(video); }
};

TEST(RunTrack, OneKeyframeCoversTheRestOfTheVideo) {
  const TinyClip clip("vmocap_pipeline_one_key", 8, {3});
  TrackOptions options;
  options.init = InitialTrajectoryKind::kLinear;
  options.refine = false;
  const TrackResult result = RunTrack(clip.video, clip.keys, "keys.json", options);
  ASSERT_EQ(result.motion.frames.size(), 5u);  // frames 3..7
  EXPECT_EQ(result.motion.frames.front().frame, 3);
  EXPECT_EQ(result.motion.frames.back().frame, 7);
  EXPECT_LT(result.fit.rms_px, 0.5);
  EXPECT_EQ(result.motion.width, 160);
}

TEST(RunTrack, KeyframeBeyondTheVideoIsAnInputErrorNamingTheKeys) {
  const TinyClip clip("vmocap_pipeline_beyond", 4, {0, 9});
  try {
    RunTrack(clip.video, clip.keys, "my_keys.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "my_keys.json");
  }
}

}  // namespace
}  // namespace vmocap
