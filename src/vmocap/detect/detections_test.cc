// MediaPipe's landmarks mapped onto the contract's names, and detections.json round-tripped and
// validated.
#include "vmocap/detect/detections.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vmocap/core/error.h"
#include "vmocap/detect/pose_detector.h"

namespace vmocap {
namespace {

using ::testing::HasSubstr;

// A pose whose landmark i sits at x = (i + 1) / 64, y = (i + 1) / 40 with visibility i / 40.
MediaPipePose NumberedPose(double world_scale) {
  MediaPipePose pose;
  for (int i = 0; i < kNumMediaPipeLandmarks; ++i) {
    pose[i] = {(i + 1) / 64.0 * world_scale, (i + 1) / 40.0 * world_scale, 0.01 * i, i / 40.0};
  }
  return pose;
}

TEST(MediaPipeLandmarkNames, FollowMediaPipesOrder) {
  const auto& names = MediaPipeLandmarkNames();
  EXPECT_EQ(names[0], "nose");
  EXPECT_EQ(names[11], "left_shoulder");
  EXPECT_EQ(names[24], "right_hip");
  EXPECT_EQ(names[32], "right_foot_index");
}

TEST(FrameFromMediaPipe, MapsTheSubjectsSidesAndConvertsToPixelCentres) {
  const FrameDetection d = FrameFromMediaPipe(7, NumberedPose(1), NumberedPose(0.5), 640, 480);
  EXPECT_EQ(d.frame, 7);
  EXPECT_TRUE(d.found());
  // left_wrist is MediaPipe's 15: x = 16/64 of the width from the image's edge, i.e. 160 - 0.5 in
  // the contract's pixels.
  const auto& wrist = d.joints[Index(Landmark::kLWrist)];
  ASSERT_TRUE(wrist.has_value());
  EXPECT_DOUBLE_EQ(wrist->pixel.x(), 16 / 64.0 * 640 - 0.5);
  EXPECT_DOUBLE_EQ(wrist->pixel.y(), 16 / 40.0 * 480 - 0.5);
  EXPECT_DOUBLE_EQ(wrist->score, 15 / 40.0);
  // right_foot_index (32) is r_toe.
  EXPECT_DOUBLE_EQ(d.joints[Index(Landmark::kRToe)]->pixel.x(), 33 / 64.0 * 640 - 0.5);
  // neck: mid-shoulders (11, 12), the lower score.
  const auto& neck = d.joints[Index(Landmark::kNeck)];
  EXPECT_DOUBLE_EQ(neck->pixel.x(), 12.5 / 64.0 * 640 - 0.5);
  EXPECT_DOUBLE_EQ(neck->score, 11 / 40.0);
  // pelvis: mid-hips (23, 24), in 3D too.
  const auto& pelvis3d = d.joints3d_world[Index(Landmark::kPelvis)];
  ASSERT_TRUE(pelvis3d.has_value());
  EXPECT_DOUBLE_EQ(pelvis3d->x(), 24.5 / 64.0 * 0.5);
  EXPECT_DOUBLE_EQ(pelvis3d->z(), 0.01 * 23.5);
}

TEST(FrameFromMediaPipe, LeavesOutWhatMediaPipeDoesNotMeasureAndKeepsTheRestAsExtra) {
  const FrameDetection d = FrameFromMediaPipe(0, NumberedPose(1), NumberedPose(1), 100, 100);
  for (Landmark l :
       {Landmark::kHeadTop, Landmark::kChest, Landmark::kLHandTip, Landmark::kRHandTip}) {
    EXPECT_FALSE(d.joints[Index(l)].has_value()) << LandmarkName(l);
    EXPECT_FALSE(d.joints3d_world[Index(l)].has_value()) << LandmarkName(l);
  }
  int given = 0;
  for (const auto& p : d.joints) given += p.has_value() ? 1 : 0;
  EXPECT_EQ(given, 16);
  // 33 landmarks - 14 mapped one to one = 19 extras (nose, eyes, ears, mouth, fingers, heels).
  EXPECT_EQ(d.extra_joints.size(), 19u);
  EXPECT_EQ(d.extra_joints.count("left_heel"), 1u);
  EXPECT_EQ(d.extra_joints.count("left_shoulder"), 0u);
  EXPECT_DOUBLE_EQ(d.extra_joints.at("nose").pixel.x(), 1 / 64.0 * 100 - 0.5);
}

DetectionsFile Sample() {
  DetectionsFile d;
  d.video = "clip.mp4";
  d.width = 640;
  d.height = 480;
  d.fps = 29.97;
  d.detector = "mediapipe-pose";
  d.package = "@mediapipe/pose@0.5.1675469404";
  d.model = "lite";
  d.frames.push_back(FrameFromMediaPipe(3, NumberedPose(1), NumberedPose(0.3), 640, 480));
  FrameDetection empty;
  empty.frame = 4;  // no person
  d.frames.push_back(empty);
  return d;
}

TEST(DetectionsJson, RoundTripsExactly) {
  DetectionsFile d = Sample();
  d.input_width = 480;
  d.input_height = 360;
  const std::string text = DetectionsToJson(d);
  const DetectionsFile back = DetectionsFromJson(text, "detections.json");
  EXPECT_EQ(DetectionsToJson(back), text);
  EXPECT_EQ(back.model, "lite");
  EXPECT_EQ(back.width, 640);
  EXPECT_EQ(back.input_width, 480);
  EXPECT_EQ(back.input_height, 360);
  ASSERT_EQ(back.frames.size(), 2u);
  EXPECT_TRUE(back.frames[0].found());
  EXPECT_FALSE(back.frames[1].found());
  EXPECT_EQ(back.frames[0].joints[Index(Landmark::kLKnee)]->pixel,
            d.frames[0].joints[Index(Landmark::kLKnee)]->pixel);
  EXPECT_THAT(text, HasSubstr("\"l_knee\""));
  EXPECT_THAT(text, HasSubstr("\"joints3d_world\""));
}

TEST(DetectedFrames, EveryNthTheLastAndTheAskedForOnce) {
  DetectOptions options;
  options.first_frame = 3;
  EXPECT_EQ(DetectedFrames(options, 6), (std::vector<int>{3, 4, 5, 6}));
  options.every = 3;
  EXPECT_EQ(DetectedFrames(options, 11), (std::vector<int>{3, 6, 9, 11}));
  EXPECT_EQ(DetectedFrames(options, 9), (std::vector<int>{3, 6, 9}));
  options.also = {10, 2, 6, 20, 4};  // the keyframes: those outside 3..11 ignored
  EXPECT_EQ(DetectedFrames(options, 11), (std::vector<int>{3, 4, 6, 9, 10, 11}));
  options.every = 0;
  EXPECT_THROW(options.Check(), std::logic_error);
}

TEST(DetectorInputSize, ScalesTheLongerSideDownKeepingTheAspect) {
  EXPECT_EQ(DetectorInputSize(1080, 1920, 640), std::make_pair(360, 640));
  EXPECT_EQ(DetectorInputSize(1920, 1080, 640), std::make_pair(640, 360));
  EXPECT_EQ(DetectorInputSize(1280, 720, 960), std::make_pair(960, 540));
  EXPECT_EQ(DetectorInputSize(1088, 1920, 640), std::make_pair(363, 640));  // 362.67 rounded
  EXPECT_EQ(DetectorInputSize(640, 480, 640), std::make_pair(640, 480));    // no larger: kept
  EXPECT_EQ(DetectorInputSize(320, 240, 640), std::make_pair(320, 240));    // never scaled up
  EXPECT_EQ(DetectorInputSize(1080, 1920, 0), std::make_pair(1080, 1920));  // 0: no limit
  EXPECT_EQ(DetectorInputSize(4000, 2, 100), std::make_pair(100, 1));       // at least 1
}

void ExpectBad(const std::string& text, const std::string& place) {
  try {
    DetectionsFromJson(text, "d.json");
    ADD_FAILURE() << "accepted " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "d.json");
    EXPECT_EQ(e.place(), place) << e.what();
  }
}

TEST(DetectionsJson, RejectsBadInputNamingThePlace) {
  ExpectBad(R"({"version": 2, "frames": []})", "version");
  ExpectBad(R"({"frames": [{"frame": -1, "joints": {}}]})", "frames[0].frame");
  ExpectBad(R"({"frames": [{"frame": 1, "joints": {}}, {"frame": 1, "joints": {}}]})",
            "frames[1].frame");
  ExpectBad(R"({"frames": [{"frame": 0, "joints": {"nose": [1, 2, 0.5]}}]})",
            "frames[0].joints.nose");
  ExpectBad(R"({"frames": [{"frame": 0, "joints": {"neck": [1, 2]}}]})", "frames[0].joints.neck");
  ExpectBad(R"({"frames": [{"frame": 0, "joints": {"neck": [1, 2, 1.5]}}]})",
            "frames[0].joints.neck[2]");
  ExpectBad(R"({"frames": [{"frame": 0}]})", "frames[0].joints");
  ExpectBad(R"({"input_size": [640], "frames": []})", "input_size");
  ExpectBad(R"({"input_size": [640, "x"], "frames": []})", "input_size[1]");
}

}  // namespace
}  // namespace vmocap
