// Internals of video_io.cc, exposed for its tests.
#pragma once

#include <vector>

namespace vmocap {

// How a video's frames' timestamps depart from its nominal frame rate.
struct FrameTiming {
  // The frame shown farthest from the time a constant rate gives it (i / fps plus the median
  // offset of all frames), when that is half a frame or more; -1 when there is none (a constant
  // frame rate).
  int off_beat_frame = -1;
  double off_beat_frames = 0;  // how far from it, in frames (+: late)
  // The rate of the video's quicker stretches: 1000 / the lower decile of the times between
  // frames (0 without two timestamps), the rate to convert it to without losing frames.
  double fast_fps = 0;
};

// Returns the timing of `times_ms` (ms, one per frame in display order) at `fps` (> 0). A
// timestamp <= 0 after frame 0 is missing (OpenCV gives 0 for the frames flushed from the decoder
// at the end) and is left out.
FrameTiming MeasureFrameTiming(const std::vector<double>& times_ms, double fps);

}  // namespace vmocap
