// The BVH file format: parsing, line-numbered errors, writing and forward kinematics.
#include "vmocap/bvh/bvh_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

using ::testing::HasSubstr;

// Root with position + ZXY rotation, one child with YXZ rotation, one End Site; two frames.
const char kSmall[] =
    "HIERARCHY\n"
    "ROOT Hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT Upper Arm\n"
    "  {\n"
    "    OFFSET 1 2 3\n"
    "    CHANNELS 3 Yrotation Xrotation Zrotation\n"
    "    End Site\n"
    "    {\n"
    "      OFFSET 0 -4 0\n"
    "    }\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.04\n"
    "0 0 0 0 0 0 0 0 0\n"
    "10 20 30 90 0 0 0 0 90\n";

std::string ErrorOf(const std::string& text) {
  try {
    ParseBvh(text, "test.bvh");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(BvhFileTest, ParsesHierarchyChannelsAndFrames) {
  const BvhFile file = ParseBvh(kSmall, "small.bvh");
  ASSERT_EQ(file.joints.size(), 3u);
  EXPECT_EQ(file.joints[1].name, "Upper Arm");  // names may hold spaces
  EXPECT_EQ(file.joints[1].parent, 0);
  EXPECT_TRUE(file.joints[2].end_site);
  EXPECT_EQ(file.joints[2].name, "Upper Arm/End Site");
  EXPECT_EQ(file.joints[1].offset, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(file.joints[1].first_channel, 6);
  EXPECT_EQ(file.num_channels, 9);
  EXPECT_EQ(file.num_frames(), 2);
  EXPECT_DOUBLE_EQ(file.frame_time_s, 0.04);
  EXPECT_DOUBLE_EQ(file.frame(1)[8], 90.0);
  EXPECT_EQ(file.Find("Upper Arm"), 1);
  EXPECT_EQ(file.Find("nothing"), -1);
}

TEST(BvhFileTest, ForwardKinematicsComposesChannelsInOrder) {
  const BvhFile file = ParseBvh(kSmall, "small.bvh");
  BvhWorldPose pose;
  BvhForwardKinematics(file, -1, &pose);  // rest
  EXPECT_TRUE(pose.position[2].isApprox(Eigen::Vector3d(1, -2, 3)));
  BvhForwardKinematics(file, 1, &pose);
  // Root at (10,20,30) turned 90 degrees about Z: the child's offset (1,2,3) becomes (-2,1,3).
  EXPECT_TRUE(pose.position[1].isApprox(Eigen::Vector3d(8, 21, 33), 1e-12));
  // Child: a further 90 degrees about its Z, so (0,-4,0) -> root frame (4,0,0) -> world (0,4,0).
  EXPECT_TRUE(pose.position[2].isApprox(Eigen::Vector3d(8, 25, 33), 1e-12))
      << pose.position[2].transpose();
}

TEST(BvhFileTest, FormatThenParseReproducesTheFile) {
  const BvhFile file = ParseBvh(kSmall, "small.bvh");
  const BvhFile again = ParseBvh(FormatBvh(file), "formatted.bvh");
  ASSERT_EQ(again.joints.size(), file.joints.size());
  for (size_t j = 0; j < file.joints.size(); ++j) {
    EXPECT_EQ(again.joints[j].name, file.joints[j].name);
    EXPECT_EQ(again.joints[j].parent, file.joints[j].parent);
    EXPECT_EQ(again.joints[j].channels, file.joints[j].channels);
    EXPECT_TRUE(again.joints[j].offset.isApprox(file.joints[j].offset));
  }
  EXPECT_EQ(again.values, file.values);
  EXPECT_DOUBLE_EQ(again.frame_time_s, file.frame_time_s);
}

TEST(BvhFileTest, RejectsNonBvhAndEmptyText) {
  EXPECT_THAT(ErrorOf("{\"version\": 1}"), HasSubstr("test.bvh: line 1: not a BVH file"));
  EXPECT_THAT(ErrorOf(""), HasSubstr("empty file"));
}

TEST(BvhFileTest, RejectsTruncatedHierarchyWithLine) {
  const std::string text(kSmall);
  const std::string truncated = text.substr(0, text.find("    End Site"));
  EXPECT_THAT(ErrorOf(truncated), HasSubstr("line 10: file ends early, expected '}' or MOTION"));
}

TEST(BvhFileTest, RejectsMissingFramesWithLine) {
  const std::string text(kSmall);
  const std::string truncated = text.substr(0, text.find("10 20 30"));
  EXPECT_THAT(ErrorOf(truncated), HasSubstr("file ends after 1 frames, 'Frames:' declares 2"));
}

TEST(BvhFileTest, RejectsWrongValueCountWithLine) {
  std::string text(kSmall);
  text.replace(text.find("0 0 90\n"), 7, "0 90\n");
  EXPECT_THAT(ErrorOf(text), HasSubstr("line 20: frame 1 has 8 values, expected 9"));
}

TEST(BvhFileTest, RejectsNanAndInfiniteValuesWithLine) {
  std::string text(kSmall);
  text.replace(text.find("10 20 30"), 2, "nan");
  EXPECT_THAT(ErrorOf(text), HasSubstr("line 20: value 1 is nan, expected a finite number"));
  std::string offset(kSmall);
  offset.replace(offset.find("OFFSET 1 2 3"), 12, "OFFSET 1 inf 3");
  EXPECT_THAT(ErrorOf(offset), HasSubstr("line 8: an OFFSET value is inf"));
}

TEST(BvhFileTest, RejectsNonNumericValuesAndUnknownChannels) {
  std::string text(kSmall);
  text.replace(text.find("10 20 30"), 2, "ten");
  EXPECT_THAT(ErrorOf(text), HasSubstr("line 20: value 1 is 'ten', expected a number"));
  std::string channel(kSmall);
  channel.replace(channel.find("Yrotation Xrotation Zrotation"), 9, "Wrotation");
  EXPECT_THAT(ErrorOf(channel), HasSubstr("line 9: unknown channel 'Wrotation'"));
}

TEST(BvhFileTest, RejectsExtraFrames) {
  const std::string text = std::string(kSmall) + "0 0 0 0 0 0 0 0 0\n";
  EXPECT_THAT(ErrorOf(text), HasSubstr("line 21: more frames than the 2"));
}

// Issue #23: counts, sizes and values are bounded, each refusal naming the line and the limit.
TEST(BvhFileTest, RefusesFilesBeyondTheLimits) {
  auto with = [](const std::string& from, const std::string& to) {
    std::string text(kSmall);
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  EXPECT_THAT(ErrorOf(with("Frames: 2", "Frames: 3000000000")),
              HasSubstr("line 17: frame count 3e+09 with 3 joints is beyond the limit"));
  EXPECT_THAT(ErrorOf(with("Frames: 2", "Frames: 100000000")),
              HasSubstr("frame count 1e+08 with 3 joints is beyond the limit of 1000000 frames"));
  EXPECT_THAT(ErrorOf(with("Frame Time: 0.04", "Frame Time: 1e9")),
              HasSubstr("line 18: frame time 1e+09 s, expected > 0 and at most 60 seconds"));
  EXPECT_THAT(ErrorOf(with("Frame Time: 0.04", "Frame Time: 100000")), HasSubstr("at most 60"));
  EXPECT_THAT(ErrorOf(with("10 20 30", "1e300 20 30")),
              HasSubstr("line 20: value 1 is 1e300, beyond the limit of +-1e+07"));
  EXPECT_THAT(ErrorOf(with("OFFSET 1 2 3", "OFFSET 1 2e8 3")),
              HasSubstr("line 8: OFFSET value 2e+08 is beyond the limit"));
  EXPECT_THAT(ErrorOf(with("JOINT Upper Arm", "JOINT " + std::string(300, 'n'))),
              HasSubstr("line 6: joint name 'nnnn"));
  // A 100000-deep hierarchy stops at the joint limit, without reading on.
  std::string deep = "HIERARCHY\nROOT j\n{\n";
  for (int i = 0; i < 100000; ++i) deep += "JOINT j\n{\nOFFSET 0 1 0\n";
  EXPECT_THAT(ErrorOf(deep),
              HasSubstr("line 30001: more than 10000 joints and End Sites, the limit"));
}

TEST(BvhFileTest, SkipsAByteOrderMarkAndShowsOtherBytes) {
  const BvhFile file = ParseBvh("\xEF\xBB\xBF" + std::string(kSmall), "bom.bvh");
  EXPECT_EQ(file.num_frames(), 2);
  EXPECT_THAT(ErrorOf("\xFF\xFEH\x01" + std::string(kSmall)),
              HasSubstr("expected HIERARCHY, found '\\xFF\\xFEH\\x01HIERARCHY'"));
}

TEST(BvhFileTest, MissingFileNamesThePath) {
  try {
    ReadBvhFile("/nonexistent/walk.bvh");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/walk.bvh"));
  }
}

}  // namespace
}  // namespace vmocap
