// The keyframe-interval sweep: reads a video interval by interval between keyframes, each frame
// decoded once, holds only the current interval's frames, and runs a forward and a backward pass
// over each interval, at once on two threads or one after the other, counting the steps.
//
// Shared by the gradient refinement (refine/, RefineTrajectory) and the template matching (track/,
// TrackPoints). It lives in video/ because it is about reading and holding frames in order: both
// modules already depend on video/ and neither may depend on the other; core/ does not read
// video. The passes themselves (what a step does, how two passes are blended) stay with the caller.
#pragma once

#include <functional>
#include <mutex>
#include <opencv2/core.hpp>
#include <utility>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/core/parallel.h"
#include "vmocap/video/video_io.h"

namespace vmocap {

// One interval of a sweep: frames begin..end (inclusive, begin < end), tracked forward from the
// keyframe `begin` over begin+1..end and/or backward from the keyframe `end` over end-1..begin.
struct SweepInterval {
  int begin = 0;
  int end = 0;
  bool forward = false;
  bool backward = false;
  bool operator==(const SweepInterval&) const = default;
};

// Returns the keyframes among `keyframes` within first..last, sorted, without duplicates.
std::vector<int> KeyframesInRange(int first, int last, const std::vector<int>& keyframes);

// Returns the intervals that cover frames first..last for `keys` (sorted, unique, within
// first..last; VMOCAP_CHECK): [first, k0] backward only when first < k0; [k_i, k_i+1] both ways
// (left out when `skip_adjacent` and k_i+1 = k_i + 1: no frame between them to track);
// [k_last, last] forward only when k_last < last. Empty for no keys.
std::vector<SweepInterval> KeyframeIntervals(int first,
                                             int last,
                                             const std::vector<int>& keys,
                                             bool skip_adjacent);

// Returns the number of pass steps of `intervals`: end - begin per pass that runs.
int SweepSteps(const std::vector<SweepInterval>& intervals);

// Called after each pass step with (steps done, SweepSteps total), one call at a time but not
// always from the caller's thread; it may throw to cancel the sweep.
using SweepProgress = std::function<void(int done, int total)>;

// What a sweep's caller does with frames of type `Frame` (e.g. a gray image, a pyramid). A Frame
// given to a callback is valid during the call only (copy what a pass keeps). When an interval's
// two passes run at once, the forward callbacks run on the calling thread and the backward ones on
// a second thread, concurrently: they must share nothing mutable.
template <typename Frame>
struct SweepPasses {
  // Writes the Frame of a decoded BGR video frame (on the calling thread). Required.
  std::function<void(const cv::Mat& bgr, Frame* frame)> decode;
  // Starts the interval's forward pass at its keyframe `begin`, whose Frame is given.
  std::function<void(const SweepInterval& interval, const Frame& keyframe)> start_forward;
  // Steps the forward pass into frame `index` (begin+1 .. end, in order).
  std::function<void(int index, const Frame& frame)> step_forward;
  // Starts the interval's backward pass at its keyframe `end`, whose Frame is given.
  std::function<void(const SweepInterval& interval, const Frame& keyframe)> start_backward;
  // Steps the backward pass into frame `index` (end-1 .. begin, in order).
  std::function<void(int index, const Frame& frame)> step_backward;
  // Called on the calling thread once both passes of `interval` have ended (e.g. to blend them).
  // Optional.
  std::function<void(const SweepInterval& interval)> finish;
};

namespace sweep_internal {

// Counts the steps of the passes, which may run on two threads, and reports them to the progress
// callback one at a time. Once a pass has failed (the callback threw in it, or Stop() was called),
// the other pass throws Stopped at its next step.
class StepCounter {
 public:
  // Thrown in a pass that the other pass's failure stopped.
  struct Stopped : std::exception {
    const char* what() const noexcept override { return "sweep stopped"; }
  };

  StepCounter(const SweepProgress& progress, int total) : progress_(progress), total_(total) {}
  // Called by a pass after each step.
  void StepDone();
  // Makes the other pass throw Stopped at its next step.
  void Stop();

 private:
  const SweepProgress& progress_;
  const int total_;
  int done_ = 0;
  bool stopped_ = false;
  std::mutex mutex_;
};

// VMOCAP_CHECKs that `intervals` are in order, do not overlap and each runs a pass.
void CheckIntervals(const std::vector<SweepInterval>& intervals);

}  // namespace sweep_internal

// Sweeps `intervals` (in order, not overlapping; e.g. KeyframeIntervals) of `video` with `passes`.
// Frames are read in increasing order, each decoded once: an interval's end frame is kept for the
// next interval that begins there, and frames between intervals are skipped. An interval with a
// backward pass holds its frames; its two passes run at once when `parallel` (the result is the
// same either way), otherwise the forward pass steps as the frames are decoded and the backward
// pass follows. A forward-only interval streams, holding one frame. A failing pass stops the other
// at its next step and its own exception is the one thrown; the progress callback may throw to
// cancel.
template <typename Frame>
void SweepIntervals(VideoReader& video,
                    const std::vector<SweepInterval>& intervals,
                    const SweepPasses<Frame>& passes,
                    bool parallel,
                    const SweepProgress& progress = {}) {
  sweep_internal::CheckIntervals(intervals);
  VMOCAP_CHECK(passes.decode != nullptr);
  sweep_internal::StepCounter steps(progress, SweepSteps(intervals));
  cv::Mat bgr;
  const auto decode = [&](int index, Frame* frame) {
    video.Read(index, &bgr);
    passes.decode(bgr, frame);
  };
  std::vector<Frame> frames;  // frames[i] is frame `held_first` + i
  int held_first = 0;
  for (const SweepInterval& s : intervals) {
    if (!frames.empty() && held_first + static_cast<int>(frames.size()) - 1 == s.begin) {
      Frame kept = std::move(frames.back());  // the previous interval's end frame
      frames.clear();
      frames.push_back(std::move(kept));
    } else {
      frames.clear();
      decode(s.begin, &frames.emplace_back());
    }
    held_first = s.begin;
    const bool hold = s.backward;
    const bool at_once = parallel && s.forward && s.backward;
    const bool stream = s.forward && !at_once;
    if (stream) passes.start_forward(s, frames.front());
    for (int f = s.begin + 1; f <= s.end; ++f) {
      Frame* frame = hold ? &frames.emplace_back() : &frames.front();
      decode(f, frame);
      if (stream) {
        passes.step_forward(f, *frame);
        steps.StepDone();
      }
    }
    if (!hold) held_first = s.end;  // frames.front() is the end frame now
    const auto forward = [&] {
      passes.start_forward(s, frames.front());
      for (int f = s.begin + 1; f <= s.end; ++f) {
        passes.step_forward(f, frames[f - s.begin]);
        steps.StepDone();
      }
    };
    const auto backward = [&] {
      passes.start_backward(s, frames.back());
      for (int f = s.end - 1; f >= s.begin; --f) {
        passes.step_backward(f, frames[f - s.begin]);
        steps.StepDone();
      }
    };
    if (at_once) {
      // Runs one pass; a pass the other's failure stopped ends quietly.
      const auto run = [&steps](const auto& pass) {
        try {
          pass();
        } catch (const sweep_internal::StepCounter::Stopped&) {
        } catch (...) {
          steps.Stop();
          throw;
        }
      };
      RunAtOnce([&] { run(forward); }, [&] { run(backward); });
    } else if (s.backward) {
      backward();
    }
    if (passes.finish) passes.finish(s);
  }
}

}  // namespace vmocap
