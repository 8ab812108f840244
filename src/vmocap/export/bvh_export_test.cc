// BVH export: the skeleton, units and placement of the written file, and round trips through
// ImportBvh (random camera poses and the shared BVH files) that reproduce landmarks and twists.
#include "vmocap/export/bvh_export.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "vmocap/bvh/bvh_file.h"
#include "vmocap/bvh/bvh_import.h"
#include "vmocap/bvh/testing/bvh_clips.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace {

namespace fs = std::filesystem;
using testing::ClipLandmarks;
using testing::ImportText;
using testing::SharedBvhDir;
using testing::SharedBvhFiles;
using testing::TempPath;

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
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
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

TEST(BvhExportTest, RoundTripOfRandomCameraPosesReproducesLandmarks) {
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

TEST(BvhExportTest, ExportedSkeletonHasConventionalNamesAndTPoseRest) {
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

TEST(BvhExportTest, CameraPosesAreStoodOnTheFloorFacingPlusZ) {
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

TEST(BvhExportTest, SceneFramePositionsAreKept) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0.4, -0.9, 1.2);
  const BvhFile file = ParseBvh(ExportBvh(model, {pose}, 30.0, BvhPoseFrame::kScene), "export.bvh");
  EXPECT_NEAR(file.frame(0)[0], 40.0, 1e-6);
  EXPECT_NEAR(file.frame(0)[1], 90.0, 1e-6);
  EXPECT_NEAR(file.frame(0)[2], -120.0, 1e-6);
}

TEST(BvhExportTest, FrameTimeIsOneOverTheFpsAndUnitsScaleEveryLength) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  std::vector<BodyPose> poses(3);
  for (int i = 0; i < 3; ++i) poses[i].root_position = Eigen::Vector3d(0.1 * i, -0.9, 0.2);
  const BvhFile cm = ParseBvh(ExportBvh(model, poses, 12, BvhPoseFrame::kScene), "cm.bvh");
  const BvhFile m =
      ParseBvh(ExportBvh(model, poses, 12, BvhPoseFrame::kScene, BvhUnits::kMetres), "m.bvh");
  EXPECT_NEAR(cm.frame_time_s, 1.0 / 12, 1e-9);
  EXPECT_NEAR(m.frame_time_s, 1.0 / 12, 1e-9);
  ASSERT_EQ(cm.joints.size(), m.joints.size());
  for (size_t j = 1; j < cm.joints.size(); ++j)
    EXPECT_NEAR((cm.joints[j].offset - 100 * m.joints[j].offset).norm(), 0, 1e-4);
  ASSERT_EQ(cm.values.size(), m.values.size());
  EXPECT_NEAR(cm.values[0], 100 * m.values[0], 1e-4);  // root X position
  EXPECT_NEAR(cm.values[1], 100 * m.values[1], 1e-4);  // root Y position: 90 cm / 0.9 m up
  EXPECT_NEAR(m.values[1], 0.9, 1e-6);
  EXPECT_EQ(cm.values[3], m.values[3]);  // rotations are the same
}

TEST(BvhExportTest, WriteBvhFileWritesTheExport) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const std::vector<BodyPose> poses = RandomCameraPoses(3, 1);
  const fs::path path = TempPath("write.bvh");
  WriteBvhFile(path, model, poses, 30.0);
  EXPECT_EQ(ReadTextFile(path), ExportBvh(model, poses, 30.0));
  fs::remove(path);
}

TEST(BvhExportTest, SharedFilesRoundTripThroughExport) {
  const std::vector<fs::path> files = SharedBvhFiles();
  if (files.empty())
    GTEST_SKIP() << "no BVH files in " << SharedBvhDir() << " (../shared/data absent)";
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
