// BVH import: name matching, units and axes, errors, and the shared CMU and FAIR files mapped joint
// for joint.
#include "vmocap/bvh/bvh_import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "vmocap/bvh/bvh_file.h"
#include "vmocap/bvh/testing/bvh_clips.h"
#include "vmocap/core/error.h"

namespace vmocap {
namespace {

namespace fs = std::filesystem;
using testing::ClipLandmarks;
using ::testing::HasSubstr;
using testing::ImportText;
using testing::SharedBvhDir;
using testing::SharedBvhFiles;

// A hierarchy as CMU "3dsMax" names it, cut down; `left_hand` names the left wrist joint.
std::string SmallCmuLikeBvh(const std::string& left_hand, const std::string& first_value = "0") {
  std::string text =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Yrotation Xrotation\n";
  auto chain = [&](std::vector<std::pair<std::string, Eigen::Vector3d>> joints,
                   Eigen::Vector3d end) {
    for (const auto& [name, offset] : joints) {
      text += "JOINT " + name + "\n{\n OFFSET " + std::to_string(offset.x()) + " " +
              std::to_string(offset.y()) + " " + std::to_string(offset.z()) +
              "\n CHANNELS 3 Zrotation Yrotation Xrotation\n";
    }
    text += "End Site\n{\n OFFSET " + std::to_string(end.x()) + " " + std::to_string(end.y()) +
            " " + std::to_string(end.z()) + "\n}\n";
    for (size_t i = 0; i < joints.size(); ++i) text += "}\n";
  };
  for (double side : {1.0, -1.0}) {
    const std::string s = side > 0 ? "Left" : "Right";
    chain({{s + "Hip", {side * 1.2, -1.6, 0.7}},
           {s + "Knee", {0, -7, 0}},
           {s + "Ankle", {0, -6.6, 0}}},
          {0, -0.5, 3});
  }
  text += "JOINT Chest\n{\n OFFSET 0 2 0\n CHANNELS 3 Zrotation Yrotation Xrotation\n";
  text += "JOINT Chest2\n{\n OFFSET 0 2 0\n CHANNELS 3 Zrotation Yrotation Xrotation\n";
  chain({{"Neck", {0, 1.6, 0}}, {"Head", {0, 1.6, 0}}}, {0, 1.6, 0});
  for (double side : {1.0, -1.0}) {
    const std::string s = side > 0 ? "Left" : "Right";
    chain({{s + "Shoulder", {side * 3, 1.4, 0}},
           {s + "Elbow", {0, -4.3, 0}},
           {side > 0 ? left_hand : "RightWrist", {0, -3.3, 0}}},
          {0, -1.2, 0});
  }
  text += "}\n}\n}\nMOTION\nFrames: 2\nFrame Time: 0.0083333\n";
  const int channels = 6 + 3 * (3 * 4 + 2 + 2);
  for (int f = 0; f < 2; ++f) {
    text += (f == 1 ? first_value : "0");
    for (int c = 1; c < channels; ++c) text += " 0";
    text += "\n";
  }
  return text;
}

TEST(BvhImportTest, ReadsAMinimalCmuLikeSkeleton) {
  BvhImportInfo info;
  const MotionClip clip = ImportText(SmallCmuLikeBvh("LeftWrist"), "cmu_like.bvh", &info);
  EXPECT_EQ(info.unit, "cmu");
  EXPECT_EQ(info.landmark_joint[Index(Landmark::kLWrist)], "LeftWrist");
  EXPECT_EQ(info.landmark_joint[Index(Landmark::kChest)], "Chest");
  EXPECT_EQ(info.landmark_joint[Index(Landmark::kNeck)], "Neck");
  EXPECT_EQ(clip.poses.size(), 2u);
  EXPECT_NEAR(clip.dimensions.thigh, std::hypot(7.0, 0.0) * 0.0254 / 0.45, 1e-9);
}

TEST(BvhImportTest, UnknownRequiredJointNamesTheFileAndTheJoint) {
  try {
    ImportText(SmallCmuLikeBvh("LeftPaw"), "paw.bvh");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("paw.bvh"));
    EXPECT_THAT(e.what(),
                HasSubstr("no joint found for left wrist (Hand or Wrist) below 'LeftElbow'"));
  }
}

TEST(BvhImportTest, NanValueIsAnInputErrorWithTheLine) {
  const std::string text = SmallCmuLikeBvh("LeftWrist", "nan");
  const int line = static_cast<int>(std::count(text.begin(), text.end(), '\n'));  // the last frame
  try {
    ImportText(text, "nan.bvh");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nan.bvh: line " + std::to_string(line) + ": value 1 is nan"));
  }
}

TEST(BvhImportTest, NoFramesIsAnInputError) {
  std::string text = SmallCmuLikeBvh("LeftWrist");
  text = text.substr(0, text.find("Frames: 2")) + "Frames: 0\nFrame Time: 0.01\n";
  EXPECT_THROW(ImportText(text, "empty.bvh"), InputError);
}

// Position channels on every joint, all zero, pin the joints together: the segments have no length.
TEST(BvhImportTest, ZeroedPositionChannelsAreAnInputErrorNamingTheSegment) {
  std::string text = SmallCmuLikeBvh("LeftWrist");
  const std::string rotations = "CHANNELS 3 Zrotation";
  for (size_t at = text.find(rotations); at != std::string::npos; at = text.find(rotations, at)) {
    text.replace(at, rotations.size(), "CHANNELS 6 Xposition Yposition Zposition Zrotation");
  }
  text = text.substr(0, text.find("Frame Time:")) + "Frame Time: 0.0083333\n";
  for (int f = 0; f < 2; ++f) {
    for (int c = 0; c < 6 * 17; ++c) text += c == 0 ? "0" : " 0";
    text += "\n";
  }
  try {
    ImportText(text, "pinned.bvh");
    FAIL() << "imported";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("pinned.bvh: MOTION: the "));
    EXPECT_THAT(e.what(), HasSubstr("measures 0 m on average over the frames"));
  }
}

TEST(BvhImportTest, MissingFileIsAnInputError) {
  EXPECT_THROW(ImportBvh("/nonexistent/motion.bvh"), InputError);
}

// ----------------------------------------------------------------------------------------------------------
// The BVH files of ../shared/data/bvh.

// Plain BVH forward kinematics, written apart from bvh_file.cc's: 4x4 transforms, channel by
// channel.
std::vector<Eigen::Vector3d> PlainJointPositions(const BvhFile& file, int frame) {
  std::vector<Eigen::Affine3d> world(file.joints.size());
  std::vector<Eigen::Vector3d> out(file.joints.size());
  for (size_t j = 0; j < file.joints.size(); ++j) {
    const BvhJoint& joint = file.joints[j];
    Eigen::Vector3d t = joint.offset;
    Eigen::Affine3d rotation = Eigen::Affine3d::Identity();
    for (size_t c = 0; c < joint.channels.size(); ++c) {
      const double v = file.frame(frame)[joint.first_channel + c];
      const int kind = static_cast<int>(joint.channels[c]);
      if (kind < 3) {
        t[kind] = v;
      } else {
        rotation.rotate(
            Eigen::AngleAxisd(v * std::numbers::pi / 180, Eigen::Vector3d::Unit(kind - 3)));
      }
    }
    const Eigen::Affine3d local = Eigen::Translation3d(t) * rotation;
    world[j] = joint.parent < 0 ? local : world[joint.parent] * local;
    out[j] = world[j].translation();
  }
  return out;
}

struct SharedExpectation {
  const char* file;
  const char* unit;
  char up_axis;
};

TEST(BvhImportTest, SharedFilesMapOneToOneJointsWithinMillimetres) {
  const std::vector<fs::path> files = SharedBvhFiles();
  if (files.empty())
    GTEST_SKIP() << "no BVH files in " << SharedBvhDir() << " (../shared/data absent)";
  const SharedExpectation expectations[] = {{"cmu_01_01_jumps.bvh", "cmu", 'Y'},
                                            {"cmu_131_01_walk.bvh", "cmu", 'Y'},
                                            {"cmu_131_03_hop.bvh", "cmu", 'Y'},
                                            {"cmu_14_14_jumping_jacks_30fps.bvh", "cmu", 'Y'},
                                            {"fair1_zombie_walk_30fps.bvh", "inch", 'Z'}};
  const Landmark one_to_one[] = {Landmark::kLHip,
                                 Landmark::kRHip,
                                 Landmark::kLKnee,
                                 Landmark::kRKnee,
                                 Landmark::kLAnkle,
                                 Landmark::kRAnkle,
                                 Landmark::kLShoulder,
                                 Landmark::kRShoulder,
                                 Landmark::kLElbow,
                                 Landmark::kRElbow,
                                 Landmark::kLWrist,
                                 Landmark::kRWrist};
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.filename().string());
    BvhImportInfo info;
    const MotionClip clip = ImportBvh(path, &info);
    for (const SharedExpectation& e : expectations) {
      if (path.filename() == e.file) {
        EXPECT_EQ(info.unit, e.unit);
        EXPECT_EQ(info.up_axis, e.up_axis);
      }
    }
    const BodyModel model(clip.dimensions);
    EXPECT_GT(model.height(), 1.0);
    EXPECT_LT(model.height(), 2.0);
    const BvhFile file = ReadBvhFile(path);
    const std::vector<Landmarks3d> landmarks = ClipLandmarks(model, clip.poses);
    std::array<double, kNumLandmarks> worst{}, sum{};
    double lowest_foot = -1e9;
    for (int f = 0; f < file.num_frames(); ++f) {
      const std::vector<Eigen::Vector3d> joints = PlainJointPositions(file, f);
      for (Landmark l : one_to_one) {
        const int j = file.Find(info.landmark_joint[Index(l)]);
        ASSERT_GE(j, 0);
        const Eigen::Vector3d expected = info.scene_from_file * (info.metres_per_unit * joints[j]);
        const double error = (landmarks[f][Index(l)] - expected).norm();
        worst[Index(l)] = std::max(worst[Index(l)], error);
        sum[Index(l)] += error;
      }
      for (Landmark l : {Landmark::kLAnkle, Landmark::kRAnkle, Landmark::kLToe, Landmark::kRToe}) {
        lowest_foot = std::max(lowest_foot, landmarks[f][Index(l)].y());
      }
    }
    EXPECT_NEAR(lowest_foot, 0.0, 1e-9);  // the floor
    // Upright (y down) and facing -z at frame 0: the head well above the floor, the toes in front.
    EXPECT_LT(landmarks[0][Index(Landmark::kHeadTop)].y(), -0.7 * model.height());
    EXPECT_GT(landmarks[0][Index(Landmark::kLHip)].x(), landmarks[0][Index(Landmark::kRHip)].x());
    EXPECT_LT(landmarks[0][Index(Landmark::kLToe)].z(), landmarks[0][Index(Landmark::kLAnkle)].z());
    EXPECT_NEAR(landmarks[0][Index(Landmark::kPelvis)].x(), 0.0, 1e-9);
    EXPECT_NEAR(landmarks[0][Index(Landmark::kPelvis)].z(), 0.0, 1e-9);
    for (Landmark l : one_to_one) {
      // Legs map joint for joint: only the model's left/right symmetry (mean lengths) errs. The
      // shoulders sit on our rigid chest, which the BVH bends at two or three spine joints.
      const bool leg =
          (Index(l) >= Index(Landmark::kLHip) && Index(l) <= Index(Landmark::kLAnkle)) ||
          Index(l) >= Index(Landmark::kRHip);
      EXPECT_LT(worst[Index(l)], leg ? 0.010 : 0.045) << LandmarkName(l);
      EXPECT_LT(sum[Index(l)] / file.num_frames(), leg ? 0.008 : 0.016) << LandmarkName(l);
      std::printf("%-36s %-10s mean %5.1f mm  max %5.1f mm\n",
                  path.filename().c_str(),
                  LandmarkName(l).c_str(),
                  1e3 * sum[Index(l)] / file.num_frames(),
                  1e3 * worst[Index(l)]);
    }
  }
}

}  // namespace
}  // namespace vmocap
