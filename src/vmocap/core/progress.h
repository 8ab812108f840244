// Progress of long work on stderr (frames done, fps, ETA): a refreshed line on a terminal; in a log
// (stderr not a terminal, or CI set) a plain line every few seconds.
#pragma once

#include <chrono>
#include <string>

namespace vmocap {

// Prints "<label>: done/total frames, fps, ETA" on stderr: on a terminal one refreshed line; in a
// log a line every log_interval_s seconds and one when the work completes (a stage that took that
// long at least), so a short run stays quiet.
class ProgressReporter {
 public:
  // Seconds between two log lines, by default.
  static constexpr double kLogIntervalS = 5;

  // `total`: number of steps (frames); `label`: what is being done; `done_before`: steps already
  // done when it starts (a stage that resumes), left out of the rate.
  // `log_interval_s`: seconds between log lines (kLogIntervalS; tests set 0).
  ProgressReporter(std::string label,
                   int total,
                   int done_before = 0,
                   double log_interval_s = kLogIntervalS);
  ~ProgressReporter();
  // Reports that `done` of `total` steps are complete (throttled to ~10 updates per second).
  void Update(int done);
  // Returns true when progress is shown on a refreshed terminal line (terminal and not CI).
  bool enabled() const { return enabled_; }

 private:
  void Print(int done, double elapsed_s, const char* start, const char* end) const;

  std::string label_;
  int total_, done_before_;
  bool enabled_;
  double log_interval_s_;
  bool completed_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace vmocap
