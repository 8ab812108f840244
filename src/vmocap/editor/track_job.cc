#include "vmocap/editor/track_job.h"

#include <algorithm>
#include <exception>

#include "vmocap/core/error.h"

namespace vmocap::editor {

namespace {
// Thrown through the runner from a progress report when the editor shuts down mid-run.
struct Cancelled {};
}  // namespace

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

bool TrackJob::Start(const std::filesystem::path& video, const KeysFile& keys) {
  std::lock_guard lock(mutex_);
  if (status_.state == State::kRunning) return false;
  if (thread_.joinable()) thread_.join();  // finished: its state is already final
  status_.state = State::kRunning;
  ++status_.run;
  status_.progress = 0;
  status_.stage = "starting";
  status_.message.clear();
  thread_ = std::thread(&TrackJob::Run, this, video, keys);
  return true;
}

void TrackJob::Run(std::filesystem::path video, KeysFile keys) {
  const TrackProgress progress = [this](double fraction, const std::string& stage) {
    if (cancel_) throw Cancelled{};
    std::lock_guard lock(mutex_);
    status_.progress = std::clamp(fraction, 0.0, 1.0);
    status_.stage = stage;
  };
  std::shared_ptr<const TrackOutput> output;
  std::string error;
  try {
    output = std::make_shared<const TrackOutput>(runner_(video, keys, progress));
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
