// Running the pose detector from a command, and its detections as the track job's input
// (detect_run.h).
#include "detect_run.h"

#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <future>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/progress.h"

namespace vmocap::cli {
namespace {

// The run's progress on stderr: a line as each stage starts, and the frames detected through
// ProgressReporter (a refreshed line on a terminal, a line every few seconds in a log).
class DetectStatus {
 public:
  explicit DetectStatus(std::string prefix) : prefix_(std::move(prefix)) {}

  void Update(const std::string& stage, int done, int total) {
    if (stage != stage_) {
      reporter_.reset();
      stage_ = stage;
      if (stage == "detecting") {
        std::fprintf(stderr, "%s: detecting %d frames\n", prefix_.c_str(), total);
        reporter_ = std::make_unique<ProgressReporter>(prefix_ + ": detecting", total);
      } else {
        std::fprintf(stderr, "%s: %s\n", prefix_.c_str(), stage.c_str());
      }
    }
    if (reporter_) reporter_->Update(done);
  }
  void Finish() { reporter_.reset(); }

 private:
  std::string prefix_;
  std::unique_ptr<ProgressReporter> reporter_;
  std::string stage_;
};

// The signal that interrupted the run (SIGINT, SIGTERM), 0 while none has.
volatile std::sig_atomic_t g_interrupt = 0;
extern "C" void OnInterrupt(int signal) { g_interrupt = signal; }

// Turns SIGINT and SIGTERM into a request to stop (so that chromium is stopped and its temporary
// profile removed) while it lives; restores the previous handlers.
class InterruptGuard {
 public:
  InterruptGuard() {
    previous_int_ = std::signal(SIGINT, OnInterrupt);
    previous_term_ = std::signal(SIGTERM, OnInterrupt);
  }
  ~InterruptGuard() {
    std::signal(SIGINT, previous_int_);
    std::signal(SIGTERM, previous_term_);
  }

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

}  // namespace

DetectionsFile RunDetector(VideoReader& video,
                           const DetectOptions& options,
                           const std::string& prefix,
                           DetectTiming* timing) {
  const DetectorInstall install = DetectorInstall::Default();
  install.Check();
  DetectStatus status(prefix);
  std::optional<DetectionsFile> result;
  {
    InterruptGuard guard;
    try {
      result = DetectPoses(
          video,
          install,
          options,
          [&status](const std::string& stage, int done, int total) {
            status.Update(stage, done, total);
            return g_interrupt == 0;
          },
          timing);
    } catch (const DetectCancelled&) {
      // Everything is cleaned up: die of the signal, as without the guard.
      status.Finish();
      std::signal(g_interrupt, SIG_DFL);
      std::raise(g_interrupt);
      throw;
    }
  }
  status.Finish();
  return std::move(*result);
}

DetectOptions TrackDetectOptions(const KeysFile& keys, int every, PoseModel model) {
  DetectOptions detect;
  detect.model = model;
  detect.every = every;
  for (const Keyframe& kf : keys.keyframes) detect.also.push_back(kf.frame);
  detect.first_frame = keys.keyframes.empty() ? 0 : keys.keyframes.front().frame;
  detect.last_frame = keys.keyframes.size() > 1 ? keys.keyframes.back().frame : -1;
  return detect;
}

BackgroundDetection::BackgroundDetection(const VideoSource& source,
                                         const DetectOptions& options,
                                         std::string prefix,
                                         const DetectionCache* cache,
                                         DetectionKey key)
    : source_(source), prefix_(std::move(prefix)), cache_(cache), key_(std::move(key)) {
  if (cache_) kept_ = cache_->Find(key_);
  if (kept_) {
    std::fprintf(stderr,
                 "%s: the detector's landmarks of an earlier run of these frames reused (%s)\n",
                 prefix_.c_str(),
                 cache_->dir().c_str());
    return;
  }
  running_ = std::async(std::launch::async, [this, options] {
    VideoReader reader(source_);
    return RunDetector(reader, options, prefix_, &timing_);
  });
}

std::vector<LandmarkObservation> BackgroundDetection::Get() {
  const DetectionsFile detections = kept_ ? *kept_ : running_.get();
  if (cache_ && !kept_) {
    try {
      cache_->Keep(key_, detections);
    } catch (const std::exception& e) {  // a cache that cannot be written costs the next run only
      std::fprintf(stderr,
                   "%s: warning: the detector's landmarks not kept: %s\n",
                   prefix_.c_str(),
                   e.what());
    }
  }
  // Detected in this very video (a kept run: under its files' key), so not checked against it.
  return Observations(detections);
}

namespace {

// Bumped when what a kept run holds, or how the landmarks are made, changes in a way the files in
// the key do not show.
constexpr int kDetectionCacheFormat = 1;
// A cache holds at most this many bytes of runs (a 3,000-frame clip's run is about 9 MB).
constexpr std::uintmax_t kMaxCacheBytes = 256u << 20;

// Where `path` is on the disk and when it last changed (ctime: copying with the times kept does not
// carry it over); nullopt where it cannot be stat'ed.
std::optional<DetectionKey::File> FileIdentity(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  return DetectionKey::File{
      static_cast<std::uint64_t>(st.st_dev),
      static_cast<std::uint64_t>(st.st_ino),
      static_cast<std::uint64_t>(st.st_size),
      static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec,
      static_cast<std::int64_t>(st.st_ctim.tv_sec) * 1000000000 + st.st_ctim.tv_nsec};
}

}  // namespace

DetectionKey KeyOfDetection(const VideoSource& source,
                            const DetectOptions& options,
                            int video_last_frame) {
  DetectionKey key;
  key.video = std::filesystem::absolute(source.path).lexically_normal();
  key.fps = source.fps;
  // The files read: the video, or each image of a sequence (one gone: the run fails on it anyway).
  for (const std::filesystem::path& file : InputFiles(source))
    if (auto id = FileIdentity(file)) key.files.push_back(*id);
  // What makes the landmarks of them: this vmocap binary, chromium and the detector's page.
  const DetectorInstall install = DetectorInstall::Default();
  for (const std::filesystem::path& file : {std::filesystem::path("/proc/self/exe"),
                                            install.chromium,
                                            install.assets_dir / "detect.html",
                                            install.assets_dir / "detect.js",
                                            install.assets_dir / "pose_detector.js"}) {
    if (auto id = FileIdentity(file)) key.detector_files.push_back(*id);
  }
  key.frames =
      DetectedFrames(options, options.last_frame < 0 ? video_last_frame : options.last_frame);
  key.model = options.model;
  key.max_side = options.max_side;
  try {
    key.package = install.PackageVersion();
  } catch (const std::exception&) {
    // not installed: no run to reuse either
  }
  return key;
}

namespace {

// The key as JSON (paths as bytes, whatever their encoding), and its FNV-1a hash, the cache file's
// name (the key inside the file decides).
nlohmann::json KeyJson(const DetectionKey& key) {
  const auto files = [](const std::vector<DetectionKey::File>& list) {
    nlohmann::json out = nlohmann::json::array();
    for (const DetectionKey::File& f : list)
      out.push_back({f.device, f.inode, f.bytes, f.modified_ns, f.changed_ns});
    return out;
  };
  const std::string video = key.video.string();
  return {{"format", kDetectionCacheFormat},
          {"video", std::vector<std::uint8_t>(video.begin(), video.end())},
          {"fps", key.fps},
          {"files", files(key.files)},
          {"detector_files", files(key.detector_files)},
          {"frames", key.frames},
          {"model", static_cast<int>(key.model)},
          {"max_side", key.max_side},
          {"package", key.package}};
}

std::uint64_t Fnv1a(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

// A kept run's file name: 16 hex digits and .json (not a temporary file being written).
bool IsRunFile(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  return name.size() == 21 && name.ends_with(".json") &&
         std::all_of(name.begin(), name.begin() + 16, [](char c) { return std::isxdigit(c); });
}

}  // namespace

DetectionCache::DetectionCache(std::filesystem::path dir, int max_runs)
    : dir_(std::move(dir)), max_runs_(max_runs) {}

DetectionCache DetectionCache::Default() {
  const char* own = std::getenv("VMOCAP_CACHE_DIR");
  if (own && *own) return DetectionCache(own);
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg) return DetectionCache(std::filesystem::path(xdg) / "vmocap" / "detections");
  const char* home = std::getenv("HOME");
  std::filesystem::path base = home && *home ? home : "";
  if (base.empty()) {  // the account's own home, never a folder others can write
    if (const passwd* pw = ::getpwuid(::getuid()); pw && pw->pw_dir) base = pw->pw_dir;
  }
  return DetectionCache(base.empty() ? std::filesystem::path()
                                     : base / ".cache" / "vmocap" / "detections");
}

std::filesystem::path DetectionCache::File(const DetectionKey& key) const {
  char name[32];
  std::snprintf(name,
                sizeof name,
                "%016llx.json",
                static_cast<unsigned long long>(Fnv1a(KeyJson(key).dump())));
  return dir_ / name;
}

std::optional<DetectionsFile> DetectionCache::Find(const DetectionKey& key) const {
  if (dir_.empty()) return std::nullopt;
  try {
    const std::filesystem::path path = File(key);
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return std::nullopt;
    std::ifstream in(path, std::ios::binary);
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("key") != KeyJson(key)) return std::nullopt;  // another key of the same hash
    DetectionsFile detections = DetectionsFromJson(j.at("detections").dump(), path);
    std::filesystem::last_write_time(path, std::filesystem::file_time_type::clock::now(), ec);
    return detections;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable (cut short, another version's): run again, and replace it
  }
}

void DetectionCache::Keep(const DetectionKey& key, const DetectionsFile& detections) const {
  if (dir_.empty()) return;
  std::filesystem::create_directories(dir_);
  const nlohmann::json j = {{"key", KeyJson(key)},
                            {"detections", nlohmann::json::parse(DetectionsToJson(detections))}};
  const std::filesystem::path kept = File(key);
  WriteFileAtomically(kept, j.dump() + "\n");
  // The least recently used beyond max_runs or kMaxCacheBytes go, never the run just kept; a file
  // another process removes meanwhile is skipped.
  struct Run {
    std::filesystem::file_time_type used;
    std::uintmax_t bytes;
    std::filesystem::path path;
  };
  std::vector<Run> runs;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir_, ec)) {
    if (!IsRunFile(entry.path()) || entry.path() == kept) continue;
    std::error_code e1, e2;
    const auto used = entry.last_write_time(e1);
    const auto bytes = entry.file_size(e2);
    if (!e1 && !e2) runs.push_back({used, bytes, entry.path()});
  }
  std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) {
    return a.used != b.used ? a.used > b.used : a.path < b.path;
  });
  std::uintmax_t total = 0;
  {
    std::error_code e;
    total = std::filesystem::file_size(kept, e);
  }
  int count = 1;
  for (const Run& run : runs) {
    total += run.bytes;
    if (++count > max_runs_ || total > kMaxCacheBytes) std::filesystem::remove(run.path, ec);
  }
}

InitialTrajectoryKind AutoInitialTrajectory(const std::string& prefix) {
  try {
    DetectorInstall::Default().Check();
    return InitialTrajectoryKind::kDetector;
  } catch (const InputError& e) {
    std::cerr << prefix << ": the pose detector is not installed, so the initial trajectory is "
              << "template-ik (--init auto): " << e.what() << "\n";
    return InitialTrajectoryKind::kTemplateIk;
  }
}

std::vector<LandmarkObservation> ObservationsOf(const DetectionsFile& detections,
                                                const std::string& source,
                                                const VideoReader& video) {
  if (detections.width != video.width() || detections.height != video.height()) {
    throw InputError(source,
                     "width, height",
                     "expected the video's size " + std::to_string(video.width()) + "x" +
                         std::to_string(video.height()) + ", got " +
                         std::to_string(detections.width) + "x" +
                         std::to_string(detections.height) + " (detections of another video?)");
  }
  for (const FrameDetection& frame : detections.frames) {
    if (frame.frame >= video.num_frames()) {
      throw InputError(source,
                       "frames[].frame",
                       "expected a frame of the video (0.." +
                           std::to_string(video.num_frames() - 1) + "), got " +
                           std::to_string(frame.frame));
    }
  }
  return Observations(detections);
}

std::vector<LandmarkObservation> Observations(const DetectionsFile& detections) {
  std::vector<LandmarkObservation> observations;
  for (const FrameDetection& frame : detections.frames) {
    LandmarkObservation observation;
    observation.frame = frame.frame;
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (frame.joints[i])
        observation.joints[i] = ObservedLandmark{
            frame.joints[i]->pixel, frame.joints[i]->score, frame.joints3d_world[i]};
    }
    // The hands' knuckles in the hand_tip entries (LandmarkObservation).
    for (const auto& [side, tip] : {std::pair<std::string, Landmark>{"left", Landmark::kLHandTip},
                                    {"right", Landmark::kRHandTip}}) {
      const auto index = frame.extra_joints.find(side + "_index");
      const auto pinky = frame.extra_joints.find(side + "_pinky");
      if (index != frame.extra_joints.end() && pinky != frame.extra_joints.end()) {
        observation.joints[Index(tip)] =
            ObservedLandmark{(index->second.pixel + pinky->second.pixel) / 2,
                             std::min(index->second.score, pinky->second.score),
                             std::nullopt};
      }
    }
    const auto left = frame.extra_joints.find("left_ear");
    const auto right = frame.extra_joints.find("right_ear");
    if (left != frame.extra_joints.end() && right != frame.extra_joints.end()) {
      observation.head = ObservedLandmark{(left->second.pixel + right->second.pixel) / 2,
                                          std::min(left->second.score, right->second.score),
                                          std::nullopt};
    }
    if (const auto nose = frame.extra_joints.find("nose"); nose != frame.extra_joints.end())
      observation.nose = ObservedLandmark{nose->second.pixel, nose->second.score, std::nullopt};
    observations.push_back(observation);
  }
  return observations;
}

}  // namespace vmocap::cli
