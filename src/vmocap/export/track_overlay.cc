// Drawing tracked points (template square, trail, name, confidence) on a video frame.
#include "vmocap/export/track_overlay.h"

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "vmocap/core/error.h"

namespace vmocap {

void DrawPointTracks(const PointTracks& tracks, int frame, cv::Mat* bgr) {
  VMOCAP_CHECK(bgr != nullptr && bgr->type() == CV_8UC3);
  if (frame < tracks.first_frame || frame > tracks.last_frame) return;
  const int i = frame - tracks.first_frame;
  const int thickness = std::max(1, bgr->cols / 400);
  const double font_scale = std::max(0.35, bgr->cols / 1200.0);
  // OpenCV draws with integer pixel centres; a 4-bit fractional shift keeps sub-pixel positions.
  constexpr int kShift = 4;
  const auto fixed = [](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                     static_cast<int>(std::lround(p.y() * (1 << kShift))));
  };
  for (const PointTrack& track : tracks.tracks) {
    const cv::Scalar colour = track.state[i] == TrackState::kTracked    ? cv::Scalar(0, 220, 0)
                              : track.state[i] == TrackState::kKeyframe ? cv::Scalar(0, 220, 255)
                                                                        : cv::Scalar(0, 0, 255);
    for (int j = std::max(0, i - 10); j < i; ++j) {
      cv::line(*bgr,
               fixed(track.position[j]),
               fixed(track.position[j + 1]),
               cv::Scalar(255, 160, 0),
               thickness,
               cv::LINE_AA,
               kShift);
    }
    const Eigen::Vector2d p = track.position[i];
    const Eigen::Vector2d half(0.5 * track.template_size, 0.5 * track.template_size);
    cv::rectangle(*bgr, fixed(p - half), fixed(p + half), colour, thickness, cv::LINE_AA, kShift);
    cv::circle(*bgr, fixed(p), 2 << kShift, colour, cv::FILLED, cv::LINE_AA, kShift);
    char text[64];
    std::snprintf(
        text, sizeof(text), "%s %.2f", TrackedPointName(track.point).c_str(), track.confidence[i]);
    cv::putText(*bgr,
                text,
                cv::Point(static_cast<int>(p.x() + half.x()) + 2, static_cast<int>(p.y())),
                cv::FONT_HERSHEY_SIMPLEX,
                font_scale,
                colour,
                thickness,
                cv::LINE_AA);
  }
}

}  // namespace vmocap
