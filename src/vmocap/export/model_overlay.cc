// Drawing the body model over video frames and writing the overlay video.
#include "vmocap/export/model_overlay.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>

#include "vmocap/core/error.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

enum class Side { kCentre, kLeft, kRight };

Side SideOf(Part part) {
  const std::string& name = PartName(part);
  if (name.rfind("l_", 0) == 0) return Side::kLeft;
  if (name.rfind("r_", 0) == 0) return Side::kRight;
  return Side::kCentre;
}

// Colours (BGR): the subject's left blue, right red, trunk green, as the landmark names read.
cv::Scalar ColourOf(Side side) {
  switch (side) {
    case Side::kLeft:
      return {255, 160, 40};
    case Side::kRight:
      return {60, 60, 255};
    case Side::kCentre:
      return {60, 220, 60};
  }
  return {255, 255, 255};
}

// A bone toward an unsure landmark (BGR amber, as the editor's).
const cv::Scalar kUnsureColour(35, 166, 245);

cv::Point2f ToPoint(const Eigen::Vector2d& p) {
  return {static_cast<float>(p.x()), static_cast<float>(p.y())};
}

// Half-width in pixels of `part`'s elliptic cross-section (radii rx along the part's x axis, rz
// along its z axis) at camera point `p`, seen across the image direction `across` (unit, pixels).
double ProjectedHalfWidth(const BodyKinematics& k,
                          Part part,
                          const Eigen::Vector2d& radius,
                          const Eigen::Vector3d& p,
                          const Eigen::Vector2d& across,
                          const PinholeCamera& camera) {
  const Eigen::Matrix3d& R = k.camera_from_part[Index(part)];
  const Eigen::Vector3d n(across.x(), across.y(), 0);
  const double extent_m = std::hypot(radius.x() * R.col(0).dot(n), radius.y() * R.col(2).dot(n));
  return camera.fx * extent_m / p.z();
}

// Skeleton lines between landmarks.
constexpr std::pair<Landmark, Landmark> kBones[] = {
    {Landmark::kHeadTop, Landmark::kNeck},     {Landmark::kNeck, Landmark::kChest},
    {Landmark::kChest, Landmark::kPelvis},     {Landmark::kNeck, Landmark::kLShoulder},
    {Landmark::kLShoulder, Landmark::kLElbow}, {Landmark::kLElbow, Landmark::kLWrist},
    {Landmark::kLWrist, Landmark::kLHandTip},  {Landmark::kNeck, Landmark::kRShoulder},
    {Landmark::kRShoulder, Landmark::kRElbow}, {Landmark::kRElbow, Landmark::kRWrist},
    {Landmark::kRWrist, Landmark::kRHandTip},  {Landmark::kPelvis, Landmark::kLHip},
    {Landmark::kLHip, Landmark::kLKnee},       {Landmark::kLKnee, Landmark::kLAnkle},
    {Landmark::kLAnkle, Landmark::kLToe},      {Landmark::kPelvis, Landmark::kRHip},
    {Landmark::kRHip, Landmark::kRKnee},       {Landmark::kRKnee, Landmark::kRAnkle},
    {Landmark::kRAnkle, Landmark::kRToe},
};

}  // namespace

void DrawModelOverlay(const BodyModel& model,
                      const BodyPose& pose,
                      const PinholeCamera& camera,
                      const std::vector<Part>& exclude,
                      const Keyframe* keyframe,
                      cv::Mat* image,
                      const MotionFrame* tracked) {
  VMOCAP_CHECK(image && image->type() == CV_8UC3) << "BGR image expected";
  BodyKinematics k;
  ForwardKinematics(model, pose, &k);
  const Landmarks3d landmarks = LandmarkPositions(model, k);
  const auto excluded = [&](Part part) {
    return std::find(exclude.begin(), exclude.end(), part) != exclude.end();
  };
  const cv::Scalar grey(150, 150, 150);
  constexpr int kLine = cv::LINE_AA;

  // Part outlines: the two silhouette edges of each tapered segment, and the head as an ellipse.
  const BodyDimensions& d = model.dimensions();
  for (int i = 0; i < kNumParts; ++i) {
    const Part part = PartAt(i);
    const Eigen::Vector3d a3 = k.joint_position[i], b3 = k.ToCamera(part, model.end_in_part(part));
    if (a3.z() <= 1e-3 || b3.z() <= 1e-3) continue;
    const Eigen::Vector2d a = camera.Project(a3), b = camera.Project(b3);
    const Eigen::Vector2d along = b - a;
    if (along.norm() < 1e-3) continue;
    const Eigen::Vector2d across(-along.y() / along.norm(), along.x() / along.norm());
    const double wa = ProjectedHalfWidth(k, part, d.radius_start[i], a3, across, camera);
    const double wb = ProjectedHalfWidth(k, part, d.radius_end[i], b3, across, camera);
    const cv::Scalar colour = excluded(part) ? grey : ColourOf(SideOf(part));
    if (part == Part::kHead) {
      const Eigen::Vector2d centre = 0.5 * (a + b);
      const double angle_deg = std::atan2(along.y(), along.x()) * 180 / std::numbers::pi;
      cv::ellipse(
          *image,
          cv::RotatedRect(ToPoint(centre),
                          cv::Size2f(static_cast<float>(along.norm()), static_cast<float>(wa + wb)),
                          static_cast<float>(angle_deg)),
          colour,
          1,
          kLine);
      continue;
    }
    const std::vector<cv::Point> outline = {ToPoint(a + wa * across),
                                            ToPoint(b + wb * across),
                                            ToPoint(b - wb * across),
                                            ToPoint(a - wa * across)};
    cv::polylines(*image, outline, true, colour, 1, kLine);
  }
  // Skeleton.
  for (const auto& [from, to] : kBones) {
    if (landmarks[Index(from)].z() <= 1e-3 || landmarks[Index(to)].z() <= 1e-3) continue;
    const Part part = model.anchor(to).part;
    const cv::Scalar colour = excluded(part)                            ? grey
                              : tracked && UnsureLandmark(*tracked, to) ? kUnsureColour
                                                                        : ColourOf(SideOf(part));
    cv::line(*image,
             ToPoint(camera.Project(landmarks[Index(from)])),
             ToPoint(camera.Project(landmarks[Index(to)])),
             colour,
             2,
             kLine);
  }
  for (const Eigen::Vector3d& p : landmarks) {
    if (p.z() > 1e-3)
      cv::circle(
          *image, ToPoint(camera.Project(p)), 2, cv::Scalar(255, 255, 255), cv::FILLED, kLine);
  }
  if (keyframe) {
    const cv::Scalar yellow(0, 230, 255);
    for (const auto& p : keyframe->joints) {
      if (p) cv::drawMarker(*image, ToPoint(*p), yellow, cv::MARKER_CROSS, 9, 1, kLine);
    }
    cv::rectangle(*image, cv::Rect(0, 0, image->cols, image->rows), yellow, 4);
    cv::putText(*image, "KEY", cv::Point(8, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, yellow, 2, kLine);
  }
}

void WriteOverlayVideo(const VideoSource& video_path,
                       const std::filesystem::path& out,
                       const BodyModel& model,
                       const PinholeCamera& camera,
                       const Trajectory& trajectory,
                       const KeysFile& keys,
                       const MotionFile* result,
                       const std::function<void(int done, int total)>& progress) {
  VideoReader video(video_path);
  VideoWriter writer(out, video.width(), video.height(), video.fps());
  cv::Mat frame;
  const int total = static_cast<int>(trajectory.poses.size());
  for (int i = 0; i < total; ++i) {
    const int index = trajectory.first_frame + i;
    video.Read(index, &frame);
    const Keyframe* keyframe = nullptr;
    for (const Keyframe& kf : keys.keyframes) {
      if (kf.frame == index) keyframe = &kf;
    }
    // result.json's frames are consecutive (FORMATS.md), perhaps fewer (--frames).
    const MotionFrame* tracked = nullptr;
    if (result && !result->frames.empty()) {
      const int at = index - result->frames.front().frame;
      if (at >= 0 && at < static_cast<int>(result->frames.size()) &&
          result->frames[at].frame == index)
        tracked = &result->frames[at];
    }
    DrawModelOverlay(model, trajectory.poses[i], camera, keys.exclude, keyframe, &frame, tracked);
    cv::putText(frame,
                std::to_string(index),
                cv::Point(8, frame.rows - 8),
                cv::FONT_HERSHEY_SIMPLEX,
                0.5,
                cv::Scalar(255, 255, 255),
                1,
                cv::LINE_AA);
    writer.Write(frame);
    if (progress) progress(i + 1, total);
  }
  writer.Close();
}

}  // namespace vmocap
