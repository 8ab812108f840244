// Drawing tracked points on video frames (vmocap points --overlay), for looking at what the tracker
// did.
#pragma once

#include <opencv2/core.hpp>

#include "vmocap/track/template_tracker.h"

namespace vmocap {

// Draws every track's point at video frame `frame` onto `bgr` (BGR 8-bit): its template square, a
// trail of the previous 10 frames, its name and confidence; green tracked, yellow keyframe, red
// lost. Frames outside the tracks' range are left unchanged.
void DrawPointTracks(const PointTracks& tracks, int frame, cv::Mat* bgr);

}  // namespace vmocap
