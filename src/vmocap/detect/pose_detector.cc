// The detector's run: a loopback HTTP server (cpp-httplib) that serves the page, the npm package
// and the frames to headless chromium and collects the landmarks it posts back.
#include "vmocap/detect/pose_detector.h"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <regex>
#include <stdexcept>
#include <thread>
#include <tuple>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/detect/browser.h"

#ifndef VMOCAP_DETECT_ASSETS_DIR
#error "VMOCAP_DETECT_ASSETS_DIR (the source tree's detect/ folder) must be defined by the build"
#endif

namespace vmocap {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr char kPageFiles[][20] = {"detect.html", "detect.js", "pose_detector.js"};
// The package files the page needs whatever the model (the model file is checked by name).
constexpr char kPackageFiles[][40] = {"pose.js",
                                      "pose_web.binarypb",
                                      "pose_solution_packed_assets_loader.js",
                                      "pose_solution_packed_assets.data",
                                      "pose_solution_simd_wasm_bin.js",
                                      "pose_solution_simd_wasm_bin.wasm"};
// Returns how to install the npm package into `assets_dir`.
std::string InstallHint(const fs::path& assets_dir) {
  return "run npm ci in " + assets_dir.string() +
         " (./vmocap.sh build does it; npm on Debian: sudo apt-get install npm)";
}

std::string ModelFile(PoseModel model) {
  return "pose_landmark_" + PoseModelName(model) + ".tflite";
}

std::string MimeType(const std::string& name) {
  auto ends = [&](const char* ext) {
    const std::string e(ext);
    return name.size() >= e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js") || ends(".mjs")) return "text/javascript; charset=utf-8";
  if (ends(".wasm")) return "application/wasm";
  return "application/octet-stream";
}

std::string RandomToken() {
  std::random_device device;
  std::string token;
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 16; ++i) token += hex[device() % 16];
  return token;
}

// The state shared by the server's handlers and the waiting caller.
class DetectJob {
 public:
  DetectJob(VideoReader& video, std::vector<int> frames, PoseModel model, cv::Size input)
      : video_(video), frames_(std::move(frames)), model_(model), input_(input) {
    results.resize(frames_.size());
  }

  std::string JobJson() const {
    json j;
    j["model"] = PoseModelName(model_);
    j["width"] = input_.width;
    j["height"] = input_.height;
    j["fps"] = video_.fps();
    j["frames"] = frames_;
    return j.dump();
  }

  // Returns frame k of the job as RGBA bytes at the input size.
  std::string FrameRgba(int k) {
    std::lock_guard<std::mutex> lock(video_mutex_);
    cv::Mat bgr, rgba;
    video_.Read(frames_[k], &bgr);
    if (bgr.size() != input_) cv::resize(bgr, bgr, input_, 0, 0, cv::INTER_AREA);
    cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
    return std::string(reinterpret_cast<const char*>(rgba.data), rgba.total() * rgba.elemSize());
  }

  void Result(int k, const std::string& body) {
    const json j = json::parse(body);
    const json& landmarks = j.at("landmarks");
    FrameDetection detection;
    detection.frame = frames_[k];
    if (!landmarks.is_null()) {
      detection = FrameFromMediaPipe(frames_[k],
                                     MediaPipePoseFromJson(landmarks.at("image")),
                                     MediaPipePoseFromJson(landmarks.at("world")),
                                     video_.width(),
                                     video_.height());
    }
    const double ms = j.at("ms").get<double>();
    std::lock_guard<std::mutex> lock(mutex);
    if (!results[k]) ++done;
    results[k] = std::move(detection);
    detector_ms += ms;
    last_event = Clock::now();
    changed.notify_all();
  }

  void Event(bool* flag) {
    std::lock_guard<std::mutex> lock(mutex);
    *flag = true;
    last_event = Clock::now();
    changed.notify_all();
  }
  void Fail(const std::string& message) {
    std::lock_guard<std::mutex> lock(mutex);
    if (failure.empty()) failure = message;
    changed.notify_all();
  }
  void FailWith(std::exception_ptr exception) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!error) error = exception;
    changed.notify_all();
  }

  int num_frames() const { return static_cast<int>(frames_.size()); }

  std::mutex mutex;
  std::condition_variable changed;
  bool job_fetched = false, ready = false;
  int done = 0;
  double detector_ms = 0;
  std::string failure;       // the page's error message
  std::exception_ptr error;  // a handler's exception (a frame that cannot be decoded)
  Clock::time_point last_event = Clock::now();
  std::vector<std::optional<FrameDetection>> results;

 private:
  VideoReader& video_;
  std::mutex video_mutex_;
  const std::vector<int> frames_;
  const PoseModel model_;
  const cv::Size input_;
};

void ServeFile(const fs::path& path, httplib::Response& res) {
  std::string content;
  try {
    content = ReadTextFile(path);
  } catch (const std::exception&) {
    res.status = 404;
    return;
  }
  res.set_content(std::move(content), MimeType(path.filename().string()).c_str());
}

// Sets up the routes under /TOKEN/.
void AddRoutes(httplib::Server& server,
               const std::string& token,
               const DetectorInstall& install,
               DetectJob& job) {
  const std::string base = "/" + token + "/";
  server.Get(base, [&install](const httplib::Request&, httplib::Response& res) {
    ServeFile(install.assets_dir / "detect.html", res);
  });
  for (const char* name : kPageFiles) {
    server.Get(base + name, [&install, name](const httplib::Request&, httplib::Response& res) {
      ServeFile(install.assets_dir / name, res);
    });
  }
  // Plain file names only: nothing outside the package folder is served.
  server.Get(base + R"(pose/([A-Za-z0-9_][A-Za-z0-9_.\-]*))",
             [&install](const httplib::Request& req, httplib::Response& res) {
               ServeFile(install.PackageDir() / req.matches[1].str(), res);
             });
  server.Get(base + "job", [&job](const httplib::Request&, httplib::Response& res) {
    res.set_content(job.JobJson(), "application/json");
    job.Event(&job.job_fetched);
  });
  server.Get(base + R"(frame/(\d{1,9}))",
             [&job](const httplib::Request& req, httplib::Response& res) {
               const int k = std::stoi(req.matches[1].str());
               if (k < 0 || k >= job.num_frames()) {
                 res.status = 404;
                 return;
               }
               try {
                 res.set_content(job.FrameRgba(k), "application/octet-stream");
               } catch (...) {
                 job.FailWith(std::current_exception());
                 res.status = 500;
               }
             });
  server.Post(base + "ready", [&job](const httplib::Request&, httplib::Response& res) {
    job.Event(&job.ready);
    res.set_content("{}", "application/json");
  });
  server.Post(base + R"(result/(\d{1,9}))",
              [&job](const httplib::Request& req, httplib::Response& res) {
                const int k = std::stoi(req.matches[1].str());
                try {
                  if (k < 0 || k >= job.num_frames()) throw std::runtime_error("no such frame");
                  job.Result(k, req.body);
                  res.set_content("{}", "application/json");
                } catch (const std::exception& e) {
                  job.Fail("result " + std::to_string(k) + ": " + e.what());
                  res.status = 400;
                }
              });
  server.Post(base + "fail", [&job](const httplib::Request& req, httplib::Response& res) {
    std::string message = req.body;
    try {
      message = json::parse(req.body).at("message").get<std::string>();
    } catch (const std::exception&) {
    }
    job.Fail(message);
    res.set_content("{}", "application/json");
  });
}

// Runs the server on 127.0.0.1 (an ephemeral port) in a thread of its own while it lives.
class LoopbackServer {
 public:
  explicit LoopbackServer(httplib::Server& server) : server_(server) {
    port_ = server_.bind_to_any_port("127.0.0.1");
    if (port_ <= 0) throw std::runtime_error("cannot open a loopback HTTP port for chromium");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
  }
  ~LoopbackServer() {
    server_.stop();
    thread_.join();
  }
  int port() const { return port_; }

 private:
  httplib::Server& server_;
  int port_ = 0;
  std::thread thread_;
};

double Seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

std::pair<int, int> DetectorInputSize(int width, int height, int max_side) {
  const int longer = std::max(width, height);
  if (max_side <= 0 || longer <= max_side) return {width, height};
  const double s = static_cast<double>(max_side) / longer;
  return {std::max(1, static_cast<int>(std::lround(width * s))),
          std::max(1, static_cast<int>(std::lround(height * s)))};
}

PoseModel ParsePoseModel(std::string_view name) {
  if (name == "lite") return PoseModel::kLite;
  if (name == "full") return PoseModel::kFull;
  if (name == "heavy") return PoseModel::kHeavy;
  throw InputError(
      "command line", "--model", "got '" + std::string(name) + "', expected lite, full or heavy");
}

std::string PoseModelName(PoseModel model) {
  switch (model) {
    case PoseModel::kLite:
      return "lite";
    case PoseModel::kFull:
      return "full";
    case PoseModel::kHeavy:
      return "heavy";
  }
  VMOCAP_CHECK(false) << "unknown PoseModel " << static_cast<int>(model);
  return "";
}

DetectorInstall DetectorInstall::Default() {
  DetectorInstall install;
  const char* chromium = std::getenv("VMOCAP_CHROMIUM");
  install.chromium = chromium && *chromium ? chromium : "/usr/bin/chromium";
  const char* assets = std::getenv("VMOCAP_DETECT_DIR");
  install.assets_dir = assets && *assets ? assets : VMOCAP_DETECT_ASSETS_DIR;
  return install;
}

fs::path DetectorInstall::PackageDir() const {
  return assets_dir / "node_modules" / "@mediapipe" / "pose";
}

void DetectorInstall::Check() const {
  CheckChromiumInstalled(chromium);
  CheckPackage();
}

void DetectorInstall::CheckPackage() const {
  for (const char* name : kPageFiles) {
    if (!fs::is_regular_file(assets_dir / name)) {
      throw InputError((assets_dir / name).string(),
                       "",
                       "the detector's page is missing (expected the source tree's detect/ "
                       "folder; set VMOCAP_DETECT_DIR to it)");
    }
  }
  std::vector<std::string> needed(std::begin(kPackageFiles), std::end(kPackageFiles));
  for (PoseModel m : {PoseModel::kLite, PoseModel::kFull, PoseModel::kHeavy})
    needed.push_back(ModelFile(m));
  for (const std::string& name : needed) {
    if (!fs::is_regular_file(PackageDir() / name)) {
      throw InputError(
          (PackageDir() / name).string(),
          "",
          "the npm package @mediapipe/pose is not installed: " + InstallHint(assets_dir));
    }
  }
}

std::string DetectorInstall::PackageVersion() const {
  const fs::path path = PackageDir() / "package.json";
  try {
    return "@mediapipe/pose@" + json::parse(ReadTextFile(path)).at("version").get<std::string>();
  } catch (const std::exception&) {
    throw InputError(path.string(), "version", "unreadable: " + InstallHint(assets_dir));
  }
}

void DetectOptions::Check() const {
  VMOCAP_CHECK(first_frame >= 0) << "first_frame " << first_frame;
  VMOCAP_CHECK(last_frame == -1 || last_frame >= first_frame)
      << "last_frame " << last_frame << " first_frame " << first_frame;
  VMOCAP_CHECK(startup_timeout_s > 0) << "startup_timeout_s " << startup_timeout_s;
  VMOCAP_CHECK(frame_timeout_s > 0) << "frame_timeout_s " << frame_timeout_s;
  VMOCAP_CHECK(max_side >= 0) << "max_side " << max_side;
  VMOCAP_CHECK(every >= 1) << "every " << every;
}

std::vector<int> DetectedFrames(const DetectOptions& options, int last) {
  std::vector<int> frames;
  for (int f = options.first_frame; f <= last; f += options.every) {
    frames.push_back(f);
    if (last - f < options.every) break;  // (f + every would pass last, or overflow)
  }
  if (frames.empty() || frames.back() != last) frames.push_back(last);
  for (int f : options.also)
    if (f >= options.first_frame && f <= last) frames.push_back(f);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

DetectionsFile DetectPoses(VideoReader& video,
                           const DetectorInstall& install,
                           const DetectOptions& options,
                           const DetectProgress& progress,
                           DetectTiming* timing) {
  options.Check();
  const auto start = Clock::now();
  const int last = options.last_frame < 0 ? video.num_frames() - 1 : options.last_frame;
  if (last >= video.num_frames()) {
    throw InputError(video.path().string(),
                     "frames " + std::to_string(options.first_frame) + ":" + std::to_string(last),
                     "beyond the video (it has " + std::to_string(video.num_frames()) +
                         " frames, 0.." + std::to_string(video.num_frames() - 1) + ")");
  }
  install.Check();
  DetectionsFile out;
  out.video = video.path().filename().string();
  out.width = video.width();
  out.height = video.height();
  out.fps = video.fps();
  out.detector = "mediapipe-pose";
  out.package = install.PackageVersion();
  out.model = PoseModelName(options.model);
  std::tie(out.input_width, out.input_height) =
      DetectorInputSize(video.width(), video.height(), options.max_side);
  const cv::Size input(out.input_width, out.input_height);

  const std::vector<int> frames = DetectedFrames(options, last);
  DetectJob job(video, frames, options.model, input);
  httplib::Server server;
  const std::string token = RandomToken();
  AddRoutes(server, token, install, job);
  LoopbackServer loopback(server);
  auto report = [&](const std::string& stage, int done, int total) {
    if (progress && !progress(stage, done, total)) throw DetectCancelled();
  };
  report("starting chromium", 0, 1);
  HeadlessChromium chromium(
      install.chromium, "http://127.0.0.1:" + std::to_string(loopback.port()) + "/" + token + "/");
  auto fail = [&](const std::string& what) -> std::runtime_error {
    return std::runtime_error(what + "; chromium's last output:\n" + chromium.LogTail(15));
  };

  std::unique_lock<std::mutex> lock(job.mutex);
  std::string stage = "starting chromium";
  Clock::time_point ready_at = start;
  while (job.done < job.num_frames()) {
    job.changed.wait_for(lock, std::chrono::milliseconds(100));
    const std::string now_stage = job.ready         ? "detecting"
                                  : job.job_fetched ? "loading the model"
                                                    : "starting chromium";
    if (now_stage != stage) {
      stage = now_stage;
      if (job.ready) ready_at = Clock::now();
    }
    // First the caller, who may stop the run.
    const int done = job.done;
    const bool ready = job.ready;
    lock.unlock();
    report(stage, ready ? done : 0, ready ? job.num_frames() : 1);
    lock.lock();
    if (job.error) std::rethrow_exception(job.error);
    if (!job.failure.empty()) throw fail("the detector's page failed: " + job.failure);
    if (const auto status = chromium.Exited()) {
      throw fail("chromium exited (status " + std::to_string(*status) + ") before the end");
    }
    const double idle_s = Seconds(Clock::now() - (job.ready ? job.last_event : start));
    if (!job.ready && idle_s > options.startup_timeout_s) {
      throw fail("chromium did not load the detector within " +
                 std::to_string(static_cast<int>(options.startup_timeout_s)) + " s (" + stage +
                 ")");
    }
    if (job.ready && idle_s > options.frame_timeout_s) {
      throw fail("the detector took more than " +
                 std::to_string(static_cast<int>(options.frame_timeout_s)) + " s on frame " +
                 std::to_string(frames[job.done]));
    }
  }
  for (auto& result : job.results) out.frames.push_back(std::move(*result));
  const double detector_ms = job.detector_ms / job.num_frames();
  lock.unlock();
  report("detecting", job.num_frames(), job.num_frames());
  if (timing) {
    timing->startup_s = Seconds(ready_at - start);
    timing->detector_ms = detector_ms;
    timing->total_s = Seconds(Clock::now() - start);
  }
  return out;
}

}  // namespace vmocap
