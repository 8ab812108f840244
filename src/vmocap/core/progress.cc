#include "vmocap/core/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace vmocap {

ProgressReporter::ProgressReporter(std::string label,
                                   int total,
                                   int done_before,
                                   double log_interval_s)
    : label_(std::move(label)),
      total_(total),
      done_before_(done_before),
      enabled_(::isatty(STDERR_FILENO) && std::getenv("CI") == nullptr),
      log_interval_s_(log_interval_s),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

ProgressReporter::~ProgressReporter() {
  if (enabled_) std::fprintf(stderr, "\n");
}

void ProgressReporter::Update(int done) {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  if (enabled_) {
    if (done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    Print(done, elapsed_s, "\r", "   ");
    std::fflush(stderr);
    return;
  }
  // A log: every few seconds, and once at the end of work that took that long.
  if (done >= total_) {
    if (!completed_ && elapsed_s >= log_interval_s_) Print(done, elapsed_s, "", "\n");
    completed_ = true;
    return;
  }
  if (std::chrono::duration<double>(now - last_).count() < log_interval_s_) return;
  last_ = now;
  Print(done, elapsed_s, "", "\n");
}

void ProgressReporter::Print(int done, double elapsed_s, const char* start, const char* end) const {
  const double fps = elapsed_s > 0 ? (done - done_before_) / elapsed_s : 0.0;
  const double eta_s = fps > 0 ? (total_ - done) / fps : 0.0;
  std::fprintf(stderr,
               "%s%s: %d/%d frames, %.1f fps, ETA %.0f s%s",
               start,
               label_.c_str(),
               done,
               total_,
               fps,
               eta_s,
               end);
}

}  // namespace vmocap
