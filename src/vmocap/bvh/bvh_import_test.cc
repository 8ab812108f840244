#include "vmocap/bvh/bvh_import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "vmocap/bvh/bvh_file.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path TempPath(const std::string& name) {
  return fs::temp_directory_path() / ("vmocap_bvh_test_" + std::to_string(::getpid()) + "_" + name);
}

// Writes `text` to a temporary file, imports it and removes the file.
MotionClip ImportText(const std::string& text,
                      const std::string& name,
                      BvhImportInfo* info = nullptr) {
  const fs::path path = TempPath(name);
  WriteFileAtomically(path, text);
  try {
    MotionClip clip = ImportBvh(path, info);
    fs::remove(path);
    return clip;
  } catch (...) {
    fs::remove(path);
    throw;
  }
}

std::vector<Landmarks3d> ClipLandmarks(const BodyModel& model, const std::vector<BodyPose>& poses) {
  std::vector<Landmarks3d> out;
  BodyKinematics kinematics;
  for (const BodyPose& pose : poses) {
    ForwardKinematics(model, pose, &kinematics);
    out.push_back(LandmarkPositions(model, kinematics));
  }
  return out;
}

// Returns the largest landmark distance after the best rigid motion of `b` onto `a` (Kabsch), and
// that motion's rotation in `rotation`.
double RigidResidual(const std::vector<Landmarks3d>& a,
                     const std::vector<Landmarks3d>& b,
                     Eigen::Matrix3d* rotation) {
  Eigen::Vector3d mean_a = Eigen::Vector3d::Zero(), mean_b = Eigen::Vector3d::Zero();
  int n = 0;
  for (size_t f = 0; f < a.size(); ++f) {
    for (int l = 0; l < kNumLandmarks; ++l, ++n) {
      mean_a += a[f][l];
      mean_b += b[f][l];
    }
  }
  mean_a /= n;
  mean_b /= n;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (size_t f = 0; f < a.size(); ++f) {
    for (int l = 0; l < kNumLandmarks; ++l)
      covariance += (a[f][l] - mean_a) * (b[f][l] - mean_b).transpose();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() > 0 ? 1 : -1;
  *rotation = svd.matrixU() * d * svd.matrixV().transpose();
  double worst = 0;
  for (size_t f = 0; f < a.size(); ++f) {
    for (int l = 0; l < kNumLandmarks; ++l) {
      worst = std::max(worst, (a[f][l] - mean_a - *rotation * (b[f][l] - mean_b)).norm());
    }
  }
  return worst;
}

Eigen::Quaterniond RandomRotation(std::mt19937& rng, double max_angle) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> uniform(-max_angle, max_angle);
  const Eigen::Vector3d axis = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(uniform(rng), axis));
}

// Random upright poses in front of a camera: the Waist tilted by up to 0.6 rad, joints by up to 1.2
// rad.
std::vector<BodyPose> RandomCameraPoses(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> offset(-0.5, 0.5);
  std::uniform_real_distribution<double> heading(-M_PI, M_PI);
  std::vector<BodyPose> poses;
  for (int i = 0; i < count; ++i) {
    BodyPose pose;
    pose.root_position = Eigen::Vector3d(offset(rng), offset(rng), 4 + offset(rng));
    pose.rotation[0] =
        Eigen::AngleAxisd(heading(rng), Eigen::Vector3d::UnitY()) * RandomRotation(rng, 0.6);
    for (int p = 1; p < kNumParts; ++p) pose.rotation[p] = RandomRotation(rng, 1.2);
    poses.push_back(pose);
  }
  return poses;
}

BodyDimensions UnevenDimensions() {
  BodyDimensions d = BodyDimensions::ForHeight(1.62);
  d.waist *= 1.1;
  d.upper_arm *= 0.93;
  d.foot_length *= 1.2;
  d.shoulder_drop *= 1.5;
  d.head *= 0.9;
  return d;
}

void ExpectSameDimensions(const BodyDimensions& a, const BodyDimensions& b, double tolerance) {
  const double la[] = {a.waist,
                       a.chest,
                       a.neck,
                       a.head,
                       a.shoulder_half_width,
                       a.shoulder_drop,
                       a.hip_half_width,
                       a.upper_arm,
                       a.forearm,
                       a.hand,
                       a.thigh,
                       a.shin,
                       a.foot_length,
                       a.foot_drop};
  const double lb[] = {b.waist,
                       b.chest,
                       b.neck,
                       b.head,
                       b.shoulder_half_width,
                       b.shoulder_drop,
                       b.hip_half_width,
                       b.upper_arm,
                       b.forearm,
                       b.hand,
                       b.thigh,
                       b.shin,
                       b.foot_length,
                       b.foot_drop};
  for (size_t i = 0; i < std::size(la); ++i) EXPECT_NEAR(la[i], lb[i], tolerance) << "length " << i;
}

TEST(BvhIoTest, RoundTripOfRandomCameraPosesReproducesLandmarks) {
  const BodyModel model(UnevenDimensions());
  const std::vector<BodyPose> poses = RandomCameraPoses(40, 7);
  BvhImportInfo info;
  const MotionClip clip = ImportText(ExportBvh(model, poses, 25.0), "random.bvh", &info);
  EXPECT_EQ(info.unit, "cm");
  EXPECT_EQ(info.up_axis, 'Y');
  EXPECT_EQ(info.up_axis_sign, '+');
  EXPECT_DOUBLE_EQ(clip.fps, 25.0);
  ASSERT_EQ(clip.poses.size(), poses.size());
  const double height = model.height();
  ExpectSameDimensions(clip.dimensions, model.dimensions(), 1e-7 * height);

  const BodyModel imported(clip.dimensions);
  Eigen::Matrix3d rotation;
  const double residual =
      RigidResidual(ClipLandmarks(imported, clip.poses), ClipLandmarks(model, poses), &rotation);
  RecordProperty("max_error_over_height", std::to_string(residual / height));
  std::printf("random camera poses: round trip max %.3g of height\n", residual / height);
  EXPECT_LT(residual, 1e-6 * height);
  // Camera (y down) to scene (y down): a turn about the vertical only.
  EXPECT_NEAR(rotation(1, 1), 1.0, 1e-9);
  // Twists too: every part's orientation (which the landmarks alone do not fix for the hands, feet
  // and head) comes back.
  BodyKinematics original, again;
  double worst_rotation = 0;
  for (size_t f = 0; f < poses.size(); ++f) {
    ForwardKinematics(model, poses[f], &original);
    ForwardKinematics(imported, clip.poses[f], &again);
    for (int p = 0; p < kNumParts; ++p) {
      worst_rotation =
          std::max(worst_rotation,
                   (again.camera_from_part[p] - rotation * original.camera_from_part[p]).norm());
    }
  }
  EXPECT_LT(worst_rotation, 1e-6);
}

TEST(BvhIoTest, ExportedSkeletonHasConventionalNamesAndTPoseRest) {
  const BodyModel model(BodyDimensions::ForHeight(1.8));
  const BvhFile file = ParseBvh(ExportBvh(model, {BodyPose()}, 30.0), "export.bvh");
  for (const char* name : {"Hips",
                           "Spine",
                           "Chest",
                           "Neck",
                           "Head",
                           "LeftArm",
                           "LeftForeArm",
                           "LeftHand",
                           "RightArm",
                           "RightForeArm",
                           "RightHand",
                           "LeftUpLeg",
                           "LeftLeg",
                           "LeftFoot",
                           "RightUpLeg",
                           "RightLeg",
                           "RightFoot"}) {
    EXPECT_GE(file.Find(name), 0) << name;
  }
  EXPECT_EQ(file.joints[0].channels.size(), 6u);
  EXPECT_EQ(file.joints[file.Find("LeftArm")].channels,
            (std::vector<BvhChannel>{
                BvhChannel::kZrotation, BvhChannel::kXrotation, BvhChannel::kYrotation}));
  BvhWorldPose rest;
  BvhForwardKinematics(file, -1, &rest);
  auto at = [&](const std::string& name) { return rest.position[file.Find(name)]; };
  // Centimetres, Y up, facing +Z, arms out to the sides (subject's left along +X).
  EXPECT_NEAR(
      (at("Head/End Site") - at("LeftFoot")).y() + model.dimensions().foot_drop * 100, 180.0, 1e-6);
  EXPECT_GT(at("LeftHand").x(), at("LeftArm").x() + 40);
  EXPECT_LT(at("RightHand").x(), at("RightArm").x() - 40);
  EXPECT_NEAR(at("LeftHand").y(), at("LeftArm").y(), 1e-9);
  EXPECT_GT(at("LeftFoot/End Site").z(), at("LeftFoot").z() + 10);
  EXPECT_NEAR((at("Chest") - 0.5 * (at("Spine") + at("Neck"))).norm(), 0.0, 1e-9);
}

TEST(BvhIoTest, CameraPosesAreStoodOnTheFloorFacingPlusZ) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose facing_camera;  // identity Waist: faces the camera (-z in the camera frame)
  facing_camera.root_position = Eigen::Vector3d(0.3, -0.2, 3.5);
  const BvhFile file = ParseBvh(ExportBvh(model, {facing_camera}, 30.0), "export.bvh");
  BvhWorldPose pose;
  BvhForwardKinematics(file, 0, &pose);
  auto at = [&](const std::string& name) { return pose.position[file.Find(name)]; };
  EXPECT_NEAR(at("Hips").x(), 0.0, 1e-6);
  EXPECT_NEAR(at("Hips").z(), 0.0, 1e-6);
  EXPECT_NEAR(std::min(at("LeftFoot/End Site").y(), at("LeftFoot").y()), 0.0, 1e-6);
  EXPECT_GT(at("Head/End Site").y(), 160.0);
  EXPECT_GT(at("LeftFoot/End Site").z(), at("LeftFoot").z());  // toes point +Z
  EXPECT_GT(at("LeftArm").x(), at("RightArm").x());            // subject's left on +X
  // The model's rest pose (arms down) is a T-pose rest plus 90 degrees at each shoulder.
  EXPECT_NEAR(at("LeftHand").x(), at("LeftArm").x(), 1e-6);
  EXPECT_LT(at("LeftHand").y(), at("LeftArm").y() - 50);
}

TEST(BvhIoTest, SceneFramePositionsAreKept) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0.4, -0.9, 1.2);
  const BvhFile file = ParseBvh(ExportBvh(model, {pose}, 30.0, BvhPoseFrame::kScene), "export.bvh");
  EXPECT_NEAR(file.frame(0)[0], 40.0, 1e-6);
  EXPECT_NEAR(file.frame(0)[1], 90.0, 1e-6);
  EXPECT_NEAR(file.frame(0)[2], -120.0, 1e-6);
}

TEST(BvhIoTest, WriteBvhFileWritesTheExport) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const std::vector<BodyPose> poses = RandomCameraPoses(3, 1);
  const fs::path path = TempPath("write.bvh");
  WriteBvhFile(path, model, poses, 30.0);
  EXPECT_EQ(ReadTextFile(path), ExportBvh(model, poses, 30.0));
  fs::remove(path);
}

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

TEST(BvhIoTest, ReadsAMinimalCmuLikeSkeleton) {
  BvhImportInfo info;
  const MotionClip clip = ImportText(SmallCmuLikeBvh("LeftWrist"), "cmu_like.bvh", &info);
  EXPECT_EQ(info.unit, "cmu");
  EXPECT_EQ(info.landmark_joint[Index(Landmark::kLWrist)], "LeftWrist");
  EXPECT_EQ(info.landmark_joint[Index(Landmark::kChest)], "Chest");
  EXPECT_EQ(info.landmark_joint[Index(Landmark::kNeck)], "Neck");
  EXPECT_EQ(clip.poses.size(), 2u);
  EXPECT_NEAR(clip.dimensions.thigh, std::hypot(7.0, 0.0) * 0.0254 / 0.45, 1e-9);
}

TEST(BvhIoTest, UnknownRequiredJointNamesTheFileAndTheJoint) {
  try {
    ImportText(SmallCmuLikeBvh("LeftPaw"), "paw.bvh");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("paw.bvh"));
    EXPECT_THAT(e.what(),
                HasSubstr("no joint found for left wrist (Hand or Wrist) below 'LeftElbow'"));
  }
}

TEST(BvhIoTest, NanValueIsAnInputErrorWithTheLine) {
  const std::string text = SmallCmuLikeBvh("LeftWrist", "nan");
  const int line = static_cast<int>(std::count(text.begin(), text.end(), '\n'));  // the last frame
  try {
    ImportText(text, "nan.bvh");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("nan.bvh: line " + std::to_string(line) + ": value 1 is nan"));
  }
}

TEST(BvhIoTest, NoFramesIsAnInputError) {
  std::string text = SmallCmuLikeBvh("LeftWrist");
  text = text.substr(0, text.find("Frames: 2")) + "Frames: 0\nFrame Time: 0.01\n";
  EXPECT_THROW(ImportText(text, "empty.bvh"), InputError);
}

TEST(BvhIoTest, MissingFileIsAnInputError) {
  EXPECT_THROW(ImportBvh("/nonexistent/motion.bvh"), InputError);
}

// ----------------------------------------------------------------------------------------------------------
// The BVH files of ../shared/data/bvh.

const fs::path kSharedBvh = fs::path(VMOCAP_SHARED_DIR) / "data" / "bvh";

std::vector<fs::path> SharedBvhFiles() {
  std::vector<fs::path> files;
  std::error_code ec;
  if (!fs::is_directory(kSharedBvh, ec)) return files;
  for (const auto& entry : fs::directory_iterator(kSharedBvh)) {
    if (entry.path().extension() == ".bvh") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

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
        rotation.rotate(Eigen::AngleAxisd(v * M_PI / 180, Eigen::Vector3d::Unit(kind - 3)));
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

TEST(BvhIoTest, SharedFilesMapOneToOneJointsWithinMillimetres) {
  const std::vector<fs::path> files = SharedBvhFiles();
  if (files.empty()) GTEST_SKIP() << "no BVH files in " << kSharedBvh << " (../shared/data absent)";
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

TEST(BvhIoTest, SharedFilesRoundTripThroughExport) {
  const std::vector<fs::path> files = SharedBvhFiles();
  if (files.empty()) GTEST_SKIP() << "no BVH files in " << kSharedBvh << " (../shared/data absent)";
  for (const fs::path& path : files) {
    SCOPED_TRACE(path.filename().string());
    const MotionClip clip = ImportBvh(path);
    const BodyModel model(clip.dimensions);
    const MotionClip again = ImportText(
        ExportBvh(model, clip.poses, clip.fps, BvhPoseFrame::kScene), path.filename().string());
    ExpectSameDimensions(again.dimensions, clip.dimensions, 1e-7 * model.height());
    const std::vector<Landmarks3d> a = ClipLandmarks(model, clip.poses);
    const std::vector<Landmarks3d> b = ClipLandmarks(BodyModel(again.dimensions), again.poses);
    ASSERT_EQ(a.size(), b.size());
    double worst = 0;
    for (size_t f = 0; f < a.size(); ++f) {
      for (int l = 0; l < kNumLandmarks; ++l) worst = std::max(worst, (a[f][l] - b[f][l]).norm());
    }
    std::printf(
        "%-36s round trip max %.3g of height\n", path.filename().c_str(), worst / model.height());
    EXPECT_LT(worst, 1e-6 * model.height());
    BodyKinematics first, second;
    const BodyModel model_again(again.dimensions);
    double worst_rotation = 0;
    for (size_t f = 0; f < clip.poses.size(); ++f) {
      ForwardKinematics(model, clip.poses[f], &first);
      ForwardKinematics(model_again, again.poses[f], &second);
      for (int p = 0; p < kNumParts; ++p) {
        worst_rotation = std::max(worst_rotation,
                                  (first.camera_from_part[p] - second.camera_from_part[p]).norm());
      }
    }
    EXPECT_LT(worst_rotation, 1e-6);  // twists included
  }
}

}  // namespace
}  // namespace vmocap
