// Progress of long work on stderr (frames done, fps, ETA), only when stderr is a terminal and CI is
// unset.
#pragma once

#include <chrono>
#include <string>

namespace vmocap {

// Prints "<label>: done/total (fps, ETA)" on one refreshed stderr line.
class ProgressReporter {
 public:
  // `total`: number of steps (frames); `label`: what is being done; `done_before`: steps already
  // done when it starts (a stage that resumes), left out of the rate.
  ProgressReporter(std::string label, int total, int done_before = 0);
  ~ProgressReporter();
  // Reports that `done` of `total` steps are complete (throttled to ~10 updates per second).
  void Update(int done);
  // Returns true when progress is shown (terminal and not CI).
  bool enabled() const { return enabled_; }

 private:
  std::string label_;
  int total_, done_before_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace vmocap
