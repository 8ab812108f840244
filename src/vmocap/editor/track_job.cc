// The editor's background tracking job (track_job.h).
#include "vmocap/editor/track_job.h"

#include <algorithm>
#include <array>
#include <exception>

#include "vmocap/core/error.h"

namespace vmocap::editor {

namespace {
// Thrown through the runner from a progress report when the editor shuts down mid-run.
struct Cancelled {};
}  // namespace

std::optional<double> OverallProgress(TrackStage stage, int done, int total) {
  // Per stage in TrackStage's order; kRematch holds (nullopt).
  static constexpr std::array<double, kNumTrackStages> kWeights = {0.05, 0.25, 0.05, 0.60, 0, 0.05};
  if (stage == TrackStage::kRematch) return std::nullopt;
  double before = 0;
  for (int s = 0; s < static_cast<int>(stage); ++s) before += kWeights[s];
  return before +
         kWeights[static_cast<int>(stage)] * (total > 0 ? static_cast<double>(done) / total : 0.0);
}

const char* StateName(TrackJob::State state) {
  switch (state) {
    case TrackJob::State::kIdle:
      return "idle";
    case TrackJob::State::kRunning:
      return "running";
    case TrackJob::State::kDone:
      return "done";
    case TrackJob::State::kFailed:
      return "failed";
  }
  return "idle";
}

TrackJob::TrackJob(TrackRunner runner) : runner_(std::move(runner)) {}

TrackJob::~TrackJob() {
  cancel_ = true;
  if (thread_.joinable()) thread_.join();
}

bool TrackJob::Start(const std::filesystem::path& video,
                     const KeysFile& keys,
                     const TrackSettings& settings) {
  std::lock_guard lock(mutex_);
  if (status_.state == State::kRunning) return false;
  if (thread_.joinable()) thread_.join();  // finished: its state is already final
  status_.state = State::kRunning;
  ++status_.run;
  status_.progress = 0;
  status_.stage = "starting";
  status_.message.clear();
  status_.settings = settings;
  thread_ = std::thread(&TrackJob::Run, this, video, keys, settings);
  return true;
}

void TrackJob::Run(std::filesystem::path video, KeysFile keys, TrackSettings settings) {
  const TrackProgress progress = [this](TrackStage stage, int done, int total) {
    if (cancel_) throw Cancelled{};
    const std::optional<double> fraction = OverallProgress(stage, done, total);
    std::lock_guard lock(mutex_);
    if (fraction) status_.progress = std::clamp(*fraction, 0.0, 1.0);
    status_.stage = TrackStageName(stage);
  };
  std::shared_ptr<const TrackOutput> output;
  std::string error;
  try {
    output = std::make_shared<const TrackOutput>(runner_(video, keys, settings, progress));
  } catch (const Cancelled&) {
    error = "cancelled";
  } catch (const InputError& e) {
    error = e.what();
  } catch (const std::exception& e) {
    error = std::string("internal error: ") + e.what();
  }
  std::lock_guard lock(mutex_);
  if (output) {
    output_ = output;
    status_.state = State::kDone;
    status_.progress = 1;
    status_.stage = "done";
    status_.message = output->summary;
  } else {
    status_.state = State::kFailed;
    status_.stage = "failed";
    status_.message = error;
  }
}

TrackJob::Status TrackJob::status() const {
  std::lock_guard lock(mutex_);
  return status_;
}

std::shared_ptr<const TrackOutput> TrackJob::output() const {
  std::lock_guard lock(mutex_);
  return output_;
}

}  // namespace vmocap::editor
