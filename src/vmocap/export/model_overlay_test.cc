// The model overlay draws over the body only and marks keyframes.
#include "vmocap/export/model_overlay.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vmocap
