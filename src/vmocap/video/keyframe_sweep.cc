// The keyframe-interval sweep's non-template parts: the intervals between keyframes and the step
// counter shared by the two passes.
#include "vmocap/video/keyframe_sweep.h"

#include <algorithm>

namespace vmocap {

std::vector<int> KeyframesInRange(int first, int last, const std::vector<int>& keyframes) {
  std::vector<int> keys;
  for (int k : keyframes) {
    if (k >= first && k <= last) keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

std::vector<SweepInterval> KeyframeIntervals(int first,
                                             int last,
                                             const std::vector<int>& keys,
                                             bool skip_adjacent) {
  VMOCAP_CHECK(keys == KeyframesInRange(first, last, keys))
      << "keyframes must be sorted, unique and within " << first << ".." << last;
  std::vector<SweepInterval> intervals;
  if (keys.empty()) return intervals;
  if (keys.front() > first) intervals.push_back({first, keys.front(), false, true});
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    if (!skip_adjacent || keys[i + 1] > keys[i] + 1)
      intervals.push_back({keys[i], keys[i + 1], true, true});
  }
  if (keys.back() < last) intervals.push_back({keys.back(), last, true, false});
  return intervals;
}

int SweepSteps(const std::vector<SweepInterval>& intervals) {
  int total = 0;
  for (const SweepInterval& s : intervals) total += (s.end - s.begin) * (s.forward + s.backward);
  return total;
}

namespace sweep_internal {

void StepCounter::StepDone() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stopped_) throw Stopped();
  ++done_;
  if (!progress_) return;
  try {
    progress_(done_, total_);
  } catch (...) {
    stopped_ = true;  // before the other pass can report another step
    throw;
  }
}

void StepCounter::Stop() {
  std::lock_guard<std::mutex> lock(mutex_);
  stopped_ = true;
}

void CheckIntervals(const std::vector<SweepInterval>& intervals) {
  for (size_t i = 0; i < intervals.size(); ++i) {
    const SweepInterval& s = intervals[i];
    VMOCAP_CHECK(s.begin >= 0 && s.begin < s.end && (s.forward || s.backward))
        << "interval " << i << ": " << s.begin << ".." << s.end << " forward " << s.forward
        << " backward " << s.backward;
    VMOCAP_CHECK(i == 0 || s.begin >= intervals[i - 1].end)
        << "interval " << i << " begins at " << s.begin << " before the previous one's end "
        << intervals[i - 1].end;
  }
}

}  // namespace sweep_internal
}  // namespace vmocap
