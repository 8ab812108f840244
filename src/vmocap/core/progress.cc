#include "vmocap/core/progress.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

namespace vmocap {

ProgressReporter::ProgressReporter(std::string label, int total, int done_before)
    : label_(std::move(label)),
      total_(total),
      done_before_(done_before),
      enabled_(::isatty(STDERR_FILENO) && std::getenv("CI") == nullptr),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

ProgressReporter::~ProgressReporter() {
  if (enabled_) std::fprintf(stderr, "\n");
}

void ProgressReporter::Update(int done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (done < total_ && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  const double fps = elapsed_s > 0 ? (done - done_before_) / elapsed_s : 0.0;
  const double eta_s = fps > 0 ? (total_ - done) / fps : 0.0;
  std::fprintf(stderr,
               "\r%s: %d/%d frames, %.1f fps, ETA %.0f s   ",
               label_.c_str(),
               done,
               total_,
               fps,
               eta_s);
  std::fflush(stderr);
}

}  // namespace vmocap
