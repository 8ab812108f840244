// Test support for the editor's server tests (not part of any library): a small video, keys.json
// bodies, a tracking runner that needs no pipeline, and a fixture serving on a free port.
#pragma once

// clang-format off
#include "vmocap/editor/editor_server.h"  // first: Eigen must precede httplib (resolv.h's _res)
// clang-format on

#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/video/video_io.h"

namespace vmocap::editor::test_support {
namespace fs = std::filesystem;
using nlohmann::json;

inline constexpr int kWidth = 64, kHeight = 48, kFrames = 10;

// Frame i is uniformly grey at level 20 + 20 i, so a served JPEG can be matched to its frame.
inline int GreyOf(int frame) { return 20 + 20 * frame; }

inline fs::path MakeFolder(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("vmocap_editor_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

inline fs::path MakeVideo(const fs::path& folder) {
  const fs::path path = folder / "clip.mp4";
  VideoWriter writer(path, kWidth, kHeight, 25.0);
  for (int i = 0; i < kFrames; ++i)
    writer.Write(cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar::all(GreyOf(i))));
  writer.Close();
  return path;
}

// A keys.json document with keyframes at `frames`, the neck at (x, 10) in each.
inline std::string KeysBody(const std::vector<int>& frames, double x) {
  json keyframes = json::array();
  for (int f : frames)
    keyframes.push_back({{"frame", f}, {"joints", {{"neck", {x, 10.0}}, {"head_top", {x, 2.0}}}}});
  return json({{"version", 1}, {"keyframes", keyframes}}).dump();
}

// A runner that produces one result frame per video frame between the first and last keyframe, with
// confidence falling towards frame 6; `gate` (when set) holds it until released.
struct FakeRunner {
  std::shared_ptr<std::mutex> mutex = std::make_shared<std::mutex>();
  std::shared_ptr<std::condition_variable> released = std::make_shared<std::condition_variable>();
  std::shared_ptr<bool> open = std::make_shared<bool>(true);
  std::shared_ptr<bool> fail = std::make_shared<bool>(false);

  TrackOutput operator()(const fs::path& video,
                         const KeysFile& keys,
                         const TrackSettings& settings,
                         const TrackProgress& progress) const {
    {
      std::unique_lock lock(*mutex);
      while (!*open) {
        released->wait_for(lock, std::chrono::milliseconds(20));
        lock.unlock();
        progress(TrackStage::kRefine, 1, 2);  // lets the job cancel a held run
        lock.lock();
      }
    }
    if (*fail) throw InputError("keys (editor)", "keyframes", "too few landmarks to fit");
    TrackOutput out;
    out.result.video = video.filename().string();
    out.result.width = kWidth;
    out.result.height = kHeight;
    for (int f = keys.keyframes.front().frame; f <= keys.keyframes.back().frame; ++f) {
      MotionFrame frame;
      frame.frame = f;
      for (auto& p : frame.joints) p = Eigen::Vector2d(f, 2 * f);
      frame.confidence = 1.0 - 0.1 * (5 - std::abs(f - 6));
      frame.residual = 2.0;
      out.result.frames.push_back(frame);
      progress(TrackStage::kRefine, f, kFrames);
    }
    out.bvh = "HIERARCHY\nROOT Hips\n";
    out.glb = std::string("glTF\x02\0\0\0", 8);
    out.summary = settings.mode == MotionMode::k3d ? "fake 3d run" : "fake run";
    return out;
  }
  void Hold() { *open = false; }
  void Release() {
    std::lock_guard lock(*mutex);
    *open = true;
    released->notify_all();
  }
};

// Runs an EditorServer over a fresh folder with a small video (video_) and keys_ in it.
class EditorServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = MakeFolder(::testing::UnitTest::GetInstance()->current_test_info()->name());
    video_ = MakeVideo(folder_);
    keys_ = folder_ / "keys.json";
  }
  void TearDown() override {
    Stop();
    fs::remove_all(folder_);
  }
  void Start(size_t max_body_bytes = 1 << 20) {
    EditorOptions options;
    options.video = video_;
    options.keys = keys_;
    options.max_body_bytes = max_body_bytes;
    options.three_dir = three_dir_;
    server_ = std::make_unique<EditorServer>(options, runner_);
    thread_ = std::thread([this] { server_->Run(); });
  }
  void Stop() {
    if (!server_) return;
    runner_.Release();
    server_->Stop();
    thread_.join();
    server_.reset();
  }
  httplib::Client Client() const {
    httplib::Client client("127.0.0.1", server_->port());
    client.set_connection_timeout(5);
    client.set_read_timeout(10);
    return client;
  }
  httplib::Result PutJson(const std::string& path, const std::string& body) const {
    return Client().Put(path.c_str(), body, "application/json");
  }
  json WaitForTrack() const {
    for (int i = 0; i < 500; ++i) {
      auto r = Client().Get("/api/track");
      const json status = json::parse(r->body);
      if (status["state"] != "running") return status;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    ADD_FAILURE() << "tracking did not end";
    return {};
  }
  bool Alive() const {
    auto r = Client().Get("/api/info");
    return r && r->status == 200;
  }

  fs::path folder_, video_, keys_;
  fs::path three_dir_;  // EditorOptions::three_dir (empty: the default)
  FakeRunner runner_;
  std::unique_ptr<EditorServer> server_;
  std::thread thread_;
};

}  // namespace vmocap::editor::test_support
