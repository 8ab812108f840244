// The model overlay draws over the body only and marks keyframes.
#include "vmocap/export/model_overlay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>

namespace vmocap {
namespace {

TEST(DrawModelOverlay, DrawsOverTheBodyOnlyAndMarksKeyframes) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0, 0.1, 3.5);
  cv::Mat image(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  DrawModelOverlay(model, pose, camera, {Part::kRUpperArm}, nullptr, &image);
  // The pelvis is drawn (skeleton lines meet there); the image corners stay untouched.
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Eigen::Vector2d pelvis = camera.Project(k.joint_position[0]);
  EXPECT_GT(cv::norm(image(cv::Rect(
                static_cast<int>(pelvis.x()) - 2, static_cast<int>(pelvis.y()) - 2, 5, 5))),
            0);
  EXPECT_EQ(cv::norm(image(cv::Rect(0, 0, 20, 20))), 0);
  Keyframe keyframe;
  keyframe.joints[Index(Landmark::kHeadTop)] = Eigen::Vector2d(100, 50);
  DrawModelOverlay(model, pose, camera, {}, &keyframe, &image);
  EXPECT_GT(cv::norm(image(cv::Rect(0, 0, 20, 20))), 0);  // keyframe border and label
  EXPECT_GT(cv::norm(image(cv::Rect(97, 47, 7, 7))), 0);  // the user's landmark
  if (const char* dir = std::getenv("VMOCAP_TEST_IMAGES"))
    cv::imwrite(std::string(dir) + "/overlay.png", image);
}

// With result.json's frame given, the bones toward a limb landmark it is unsure of turn amber.
TEST(DrawModelOverlay, DrawsTheBonesTowardUnsureLandmarksAmber) {
  const BodyModel model(BodyDimensions::ForHeight(1.7));
  const PinholeCamera camera = PinholeCamera::Default(320, 240);
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(0, 0.1, 3.5);
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Landmarks3d p = LandmarkPositions(model, k);
  // The colour in the middle of the bone from `a` to `b`.
  const auto middle = [&](const cv::Mat& image, Landmark a, Landmark b) {
    const Eigen::Vector2d m = 0.5 * (camera.Project(p[Index(a)]) + camera.Project(p[Index(b)]));
    return image.at<cv::Vec3b>(static_cast<int>(std::lround(m.y())),
                               static_cast<int>(std::lround(m.x())));
  };
  MotionFrame tracked;
  std::array<double, kNumLandmarks> sure;
  sure.fill(0.9);
  sure[Index(Landmark::kRWrist)] = 0.1;
  sure[Index(Landmark::kNeck)] = 0.1;  // the trunk is never marked
  tracked.landmark_confidence = sure;
  cv::Mat plain(240, 320, CV_8UC3, cv::Scalar(0, 0, 0)), marked = plain.clone();
  DrawModelOverlay(model, pose, camera, {}, nullptr, &plain);
  DrawModelOverlay(model, pose, camera, {}, nullptr, &marked, &tracked);
  const cv::Vec3b amber(35, 166, 245);
  EXPECT_EQ(middle(marked, Landmark::kRElbow, Landmark::kRWrist), amber);
  EXPECT_NE(middle(plain, Landmark::kRElbow, Landmark::kRWrist), amber);
  EXPECT_EQ(middle(marked, Landmark::kLElbow, Landmark::kLWrist),
            middle(plain, Landmark::kLElbow, Landmark::kLWrist));
  EXPECT_EQ(middle(marked, Landmark::kHeadTop, Landmark::kNeck),  // the bone toward the neck
            middle(plain, Landmark::kHeadTop, Landmark::kNeck));
}

}  // namespace
}  // namespace vmocap
