#include "vmocap/synth/synthesize.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/synth/builtin_motions.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("vmocap_synth_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  return dir;
}

TEST(SynthesizeTest, ParsesOptionsAndRejectsBadOnes) {
  EXPECT_EQ(ParseFrameRange("3:17"), std::make_pair(3, 17));
  EXPECT_EQ(ParseFrameRange("0:0"), std::make_pair(0, 0));
  for (const char* bad : {"", "5", "a:b", "3:1", "-1:4", "1:2:3", "1.5:4", ":4"}) {
    EXPECT_THROW(ParseFrameRange(bad), InputError) << bad;
  }
  EXPECT_EQ(ParseImageSize("320x240"), std::make_pair(320, 240));
  for (const char* bad : {"", "320", "321x240", "0x0", "16x16", "axb", "320x240x2", "99999x480"}) {
    EXPECT_THROW(ParseImageSize(bad), InputError) << bad;
  }
  EXPECT_EQ(ParseCameraView("three-quarter"), CameraView::kThreeQuarter);
  EXPECT_THROW(ParseCameraView("top"), InputError);
  EXPECT_THROW(LoadMotion("builtin:nothing"), InputError);
}

TEST(SynthesizeTest, LoadsBvhMotions) {
  EXPECT_THROW(LoadMotion("/nonexistent/motion.bvh"), InputError);
  const fs::path bvh = fs::path(VMOCAP_SHARED_DIR) / "data/bvh/cmu_131_01_walk.bvh";
  if (!fs::exists(bvh)) GTEST_SKIP() << "shared data absent: " << bvh;
  const MotionClip clip = LoadMotion(bvh.string());
  EXPECT_GT(clip.poses.size(), 100u);
  const PlacedCamera placed = PlaceCamera(clip, CameraView::kSide, 320, 240);
  EXPECT_TRUE(placed.camera.IsValid());
}

TEST(SynthesizeTest, ResamplingInterpolatesBetweenFrames) {
  const MotionClip clip = BuiltinMotion("shelf");
  const MotionClip same = ResampleClip(clip, 5, 15, 30.0, "shelf");
  ASSERT_EQ(same.poses.size(), 11u);
  EXPECT_TRUE(same.poses[3].root_position.isApprox(clip.poses[8].root_position));
  const MotionClip doubled = ResampleClip(clip, 5, 15, 60.0, "shelf");
  ASSERT_EQ(doubled.poses.size(), 21u);
  const BodyPose middle = InterpolatePoses(clip.poses[6], clip.poses[7], 0.5);
  EXPECT_TRUE(doubled.poses[3].root_position.isApprox(middle.root_position));
  EXPECT_TRUE(doubled.poses[3].rotation[Index(Part::kLUpperArm)].isApprox(
      middle.rotation[Index(Part::kLUpperArm)]));
  EXPECT_THROW(ResampleClip(clip, 0, 500, 30.0, "shelf"), InputError);
  EXPECT_THROW(ResampleClip(clip, 0, 10, 0.0, "shelf"), InputError);
}

TEST(SynthesizeTest, EveryViewFramesTheWholeMotion) {
  const MotionClip clip = BuiltinMotion("walk");
  const BodyModel model(clip.dimensions);
  BodyKinematics k;
  for (CameraView view : {CameraView::kSide, CameraView::kFront, CameraView::kThreeQuarter}) {
    const PlacedCamera placed = PlaceCamera(clip, view, 320, 240);
    EXPECT_NEAR(placed.camera_from_scene.linear().row(1).dot(Eigen::Vector3d::UnitY()), 1.0, 1e-12)
        << "level";
    for (const BodyPose& pose : clip.poses) {
      ForwardKinematics(model, TransformPose(placed.camera_from_scene, pose), &k);
      for (const Eigen::Vector3d& p : LandmarkPositions(model, k)) {
        const Eigen::Vector2d pixel = placed.camera.Project(p);
        EXPECT_GT(pixel.x(), 0.05 * 320);
        EXPECT_LT(pixel.x(), 0.95 * 320);
        EXPECT_GT(pixel.y(), 0.05 * 240);
        EXPECT_LT(pixel.y(), 0.95 * 240);
      }
    }
  }
}

// Side view of the walk: travel shows right to left; the far (right) arm's wrist goes behind the
// body and comes out again; the near shoulder is always seen, the far one mostly hidden.
TEST(SynthesizeTest, SideViewWalkVisibility) {
  const MotionClip clip = BuiltinMotion("walk");
  const BodyModel model(clip.dimensions);
  const PlacedCamera placed = PlaceCamera(clip, CameraView::kSide, 320, 240);
  Rasterizer rasterizer;
  PartRaster raster;
  BodyKinematics k;
  std::array<int, kNumLandmarks> seen{};
  std::vector<double> pelvis_x;
  for (const BodyPose& pose : clip.poses) {
    ForwardKinematics(model, TransformPose(placed.camera_from_scene, pose), &k);
    rasterizer.Render(model, k, placed.camera, &raster);
    const auto visible = LandmarkVisibility(model, k, placed.camera, raster);
    for (int l = 0; l < kNumLandmarks; ++l) seen[l] += visible[l];
    pelvis_x.push_back(
        placed.camera.Project(LandmarkPositions(model, k)[Index(Landmark::kPelvis)]).x());
  }
  const int n = static_cast<int>(clip.poses.size());
  EXPECT_GT(pelvis_x.front() - pelvis_x.back(), 0.5 * 320) << "walks right to left";
  EXPECT_GT(seen[Index(Landmark::kRWrist)], n / 10) << "far wrist visible in some frames";
  EXPECT_LT(seen[Index(Landmark::kRWrist)], n - n / 10) << "far wrist hidden in some frames";
  EXPECT_EQ(seen[Index(Landmark::kLShoulder)], n);
  EXPECT_GE(seen[Index(Landmark::kLWrist)], n * 9 / 10);
  EXPECT_LT(seen[Index(Landmark::kRShoulder)], n / 5);
  EXPECT_EQ(seen[Index(Landmark::kHeadTop)], n);
}

TEST(SynthesizeTest, FrontViewStandingShowsEveryLandmarkAndOffImageIsHidden) {
  const MotionClip clip = BuiltinMotion("shelf");
  const BodyModel model(clip.dimensions);
  PlacedCamera placed = PlaceCamera(clip, CameraView::kFront, 320, 240);
  Rasterizer rasterizer;
  PartRaster raster;
  BodyKinematics k;
  ForwardKinematics(model, TransformPose(placed.camera_from_scene, clip.poses[0]), &k);
  rasterizer.Render(model, k, placed.camera, &raster);
  auto visible = LandmarkVisibility(model, k, placed.camera, raster);
  for (int l = 0; l < kNumLandmarks; ++l) EXPECT_TRUE(visible[l]) << LandmarkName(LandmarkAt(l));
  // Moved 3 m to the right the figure leaves the image: nothing is visible.
  BodyPose away = TransformPose(placed.camera_from_scene, clip.poses[0]);
  away.root_position.x() += 3.0;
  ForwardKinematics(model, away, &k);
  rasterizer.Render(model, k, placed.camera, &raster);
  visible = LandmarkVisibility(model, k, placed.camera, raster);
  for (int l = 0; l < kNumLandmarks; ++l) EXPECT_FALSE(visible[l]) << LandmarkName(LandmarkAt(l));
}

TEST(SynthesizeTest, WritesConsistentTruthKeysAndVideoDeterministically) {
  const MotionClip clip = BuiltinMotion("walk");
  SynthOptions options;
  options.width = 320;
  options.height = 240;
  options.frames = std::make_pair(10, 25);
  options.source = "builtin:walk";
  const fs::path dir = TempDir("walk");
  const SynthResult result = SynthesizeClip(clip, options, dir);

  const MotionFile truth = ReadMotionFile(dir / "truth.json");
  const KeysFile keys = ReadKeysFile(dir / "keys.json");
  ASSERT_EQ(truth.frames.size(), 16u);
  EXPECT_EQ(truth.width, 320);
  EXPECT_EQ(truth.height, 240);
  ASSERT_TRUE(truth.camera);
  const PinholeCamera camera = CameraFor(keys, 320, 240);
  EXPECT_DOUBLE_EQ(truth.camera->fx, camera.fx);
  EXPECT_DOUBLE_EQ(camera.fx, PinholeCamera::Default(320, 240).fx);
  for (const MotionFrame& f : truth.frames) {
    ASSERT_TRUE(f.joints3d && f.visible);
    for (int l = 0; l < kNumLandmarks; ++l) {
      EXPECT_LT((camera.Project((*f.joints3d)[l]) - f.joints[l]).norm(), 1e-6);
    }
  }
  ASSERT_EQ(keys.keyframes.size(), 2u);
  for (const Keyframe& key : keys.keyframes) {
    const MotionFrame& f = truth.frames.at(key.frame);
    EXPECT_TRUE(key.frame == 0 || key.frame == 15);
    for (int l = 0; l < kNumLandmarks; ++l) {
      EXPECT_EQ(key.joints[l].has_value(), KeyedBySynth(LandmarkAt(l), (*f.visible)[l]))
          << LandmarkName(LandmarkAt(l));
      if (key.joints[l]) {
        EXPECT_LT((*key.joints[l] - f.joints[l]).norm(), 1e-9);
      }
    }
  }
  VideoReader video(dir / "video.mp4");
  EXPECT_EQ(video.num_frames(), 16);
  EXPECT_EQ(video.width(), 320);
  cv::Mat first;
  video.Read(0, &first);

  // The same run again writes the same files.
  const fs::path again = TempDir("walk_again");
  SynthesizeClip(clip, options, again);
  EXPECT_EQ(ReadTextFile(dir / "truth.json"), ReadTextFile(again / "truth.json"));
  EXPECT_EQ(ReadTextFile(dir / "keys.json"), ReadTextFile(again / "keys.json"));
  VideoReader video_again(again / "video.mp4");
  cv::Mat first_again;
  video_again.Read(0, &first_again);
  EXPECT_EQ(cv::norm(first, first_again, cv::NORM_INF), 0);
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "video.mp4" || name == "truth.json" || name == "keys.json")
        << "left over: " << name;
  }
  fs::remove_all(dir.parent_path());
}

TEST(SynthesizeTest, BadRangeIsAnInputErrorAndWritesNothing) {
  const MotionClip clip = BuiltinMotion("shelf");
  SynthOptions options;
  options.width = 320;
  options.height = 240;
  options.frames = std::make_pair(0, 400);
  const fs::path dir = TempDir("bad");
  EXPECT_THROW(SynthesizeClip(clip, options, dir), InputError);
  EXPECT_FALSE(fs::exists(dir / "video.mp4"));
  EXPECT_FALSE(fs::exists(dir / "truth.json"));
  fs::remove_all(dir.parent_path());
}

}  // namespace
}  // namespace vmocap
