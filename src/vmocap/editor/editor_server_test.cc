// The editor's server on 127.0.0.1 driven by httplib's client: the page and frames, the keys API,
// the tracking job (with a runner injected so no pipeline is needed), and the robustness promises
// of issue #6: path traversal, malformed and oversized bodies, foreign hosts and origins,
// concurrent saves.
#include "vmocap/editor/editor_server.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <thread>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/editor/testing/editor_fixture.h"
#include "vmocap/editor/web_assets.h"
#include "vmocap/video/video_io.h"

namespace vmocap::editor {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace test_support;  // NOLINT: the fixture and its helpers

TEST_F(EditorServerTest, BindsToLoopbackAndPrintsItsUrl) {
  Start();
  EXPECT_GT(server_->port(), 0);
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(server_->port()) + "/");
}

TEST_F(EditorServerTest, ServesThePageAndVideoInfo) {
  Start();
  auto page = Client().Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_EQ(page->get_header_value("Content-Type"), "text/html; charset=utf-8");
  for (const char* hook :
       {"frame-view", "scrubber", "make-keyframe", "track", "progress", "save", "residual-strip"}) {
    EXPECT_NE(page->body.find(std::string("data-testid=\"") + hook + "\""), std::string::npos)
        << hook;
  }
  EXPECT_NE(page->body.find(R"(<script type="module" src="js/main.js">)"), std::string::npos);
  // Every embedded file, the ES modules in js/ included, is served at its path with its MIME type
  // (browsers refuse a module script served as anything but JavaScript).
  int modules = 0;
  for (const WebAsset& asset : WebAssets()) {
    auto r = Client().Get(std::string(asset.path).c_str());
    ASSERT_TRUE(r) << asset.path;
    EXPECT_EQ(r->status, 200) << asset.path;
    EXPECT_EQ(r->get_header_value("Content-Type"), asset.content_type) << asset.path;
    EXPECT_EQ(r->body, asset.content) << asset.path;
    if (asset.path.starts_with("/js/")) {
      EXPECT_EQ(asset.content_type, "text/javascript; charset=utf-8") << asset.path;
      ++modules;
    }
  }
  EXPECT_GE(modules, 6);
  auto script = Client().Get("/js/overlay.js");
  ASSERT_TRUE(script);
  EXPECT_EQ(script->status, 200);
  EXPECT_NE(script->body.find("landmark-${name}"), std::string::npos);

  auto info_response = Client().Get("/api/info");
  ASSERT_TRUE(info_response);
  const json info = json::parse(info_response->body);
  EXPECT_EQ(info["width"], kWidth);
  EXPECT_EQ(info["height"], kHeight);
  EXPECT_EQ(info["num_frames"], kFrames);
  EXPECT_EQ(info["landmarks"].size(), 20u);
  EXPECT_EQ(info["parts"].size(), 16u);
  EXPECT_EQ(info["skeleton"].size(), 19u);
  EXPECT_EQ(info["outlines"].size(), 16u);
  EXPECT_EQ(info["default_joints"].size(), 20u);
}

TEST_F(EditorServerTest, ServesFramesAsJpegAtVideoResolution) {
  Start();
  for (int frame : {0, 7, 3, 3}) {
    auto r = Client().Get("/api/frame/" + std::to_string(frame) + ".jpg");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200);
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/jpeg");
    const std::vector<unsigned char> bytes(r->body.begin(), r->body.end());
    const cv::Mat image = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
    ASSERT_EQ(image.cols, kWidth);
    ASSERT_EQ(image.rows, kHeight);
    EXPECT_NEAR(cv::mean(image)[0], GreyOf(frame), 6) << "frame " << frame;
  }
  for (const char* path :
       {"/api/frame/10.jpg", "/api/frame/999999999.jpg", "/api/frame/-1.jpg", "/api/frame/x.jpg"}) {
    auto r = Client().Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 404) << path;
  }
}

TEST_F(EditorServerTest, RefusesPathTraversal) {
  Start();
  WriteFileAtomically(folder_ / "secret.txt", "root:x:0:0");
  const std::string escape = "/../" + folder_.filename().string() + "/secret.txt";
  for (const std::string& path : {std::string("/../../etc/passwd"),
                                  std::string("/%2e%2e/%2e%2e/etc/passwd"),
                                  std::string("/..%2f..%2fetc%2fpasswd"),
                                  std::string("/%2e%2e%2f%2e%2e%2fetc%2fpasswd"),
                                  std::string("/index.html/../../etc/passwd"),
                                  std::string("/js/../../etc/passwd"),
                                  std::string("/js/%2e%2e/%2e%2e/etc/passwd"),
                                  std::string("/api/frame/../../../etc/passwd"),
                                  std::string("/clip.mp4"),
                                  std::string("/keys.json"),
                                  escape,
                                  std::string("/.."),
                                  std::string("/%2e%2e"),
                                  std::string("//etc/passwd"),
                                  std::string("/etc/passwd")}) {
    auto r = Client().Get(path.c_str());
    ASSERT_TRUE(r) << path;
    EXPECT_TRUE(r->status == 404 || r->status == 400) << path << " -> " << r->status;
    EXPECT_EQ(r->body.find("root:"), std::string::npos) << path;
  }
  EXPECT_TRUE(Alive());
}

TEST_F(EditorServerTest, MalformedJsonGets400AndTheServerLives) {
  Start();
  for (const std::string& body :
       {std::string("{bad"),
        std::string(""),
        std::string("null"),
        std::string("[]"),
        std::string("{}"),
        std::string(R"({"keyframes": {}})"),
        std::string(R"({"keyframes": [{"frame": "one", "joints": {}}]})"),
        std::string(R"({"keyframes": [{"frame": 1, "joints": {"neck": [1]}}]})"),
        std::string(R"({"keyframes": [{"frame": 1, "joints": {"neck": ["a", 2]}}]})"),
        std::string(
            R"({"keyframes": [{"frame": 1, "joints": {"neck": [1, 2]}}], "exclude": ["tail"]})"),
        std::string(R"({"keyframes": [{"frame": 1, "joints": {}}, {"frame": 1, "joints": {}}]})"),
        std::string(R"({"version": 7, "keyframes": [{"frame": 1, "joints": {}}]})"),
        std::string("\xff\xfe{"),
        std::string(200000, '['),
        std::string(100000, '[') + std::string(100000, ']')}) {
    for (const std::string path : {"/api/keys", "/api/autosave", "/api/track"}) {
      auto r = path == "/api/track" ? Client().Post(path.c_str(), body, "application/json")
                                    : PutJson(path, body);
      ASSERT_TRUE(r) << path << " " << body.substr(0, 60);
      EXPECT_EQ(r->status, 400) << path << " " << body.substr(0, 60);
      EXPECT_TRUE(json::parse(r->body).contains("error"));
    }
  }
  EXPECT_FALSE(fs::exists(keys_));
  EXPECT_TRUE(Alive());
}

TEST_F(EditorServerTest, UnknownLandmarkAndFrameOutOfRangeGet400NamingThem) {
  Start();
  auto unknown =
      PutJson("/api/keys", R"({"keyframes": [{"frame": 1, "joints": {"nose": [1, 2]}}]})");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_NE(unknown->body.find("nose"), std::string::npos);
  auto beyond = PutJson("/api/keys", KeysBody({0, kFrames}, 5));
  ASSERT_TRUE(beyond);
  EXPECT_EQ(beyond->status, 400);
  EXPECT_NE(beyond->body.find("beyond the video"), std::string::npos);
  auto negative = PutJson("/api/keys", R"({"keyframes": [{"frame": -1, "joints": {}}]})");
  ASSERT_TRUE(negative);
  EXPECT_EQ(negative->status, 400);
  EXPECT_FALSE(fs::exists(keys_));
}

TEST_F(EditorServerTest, OversizedBodyGets400AndTheServerLives) {
  Start(/*max_body_bytes=*/64 << 10);
  const std::string huge = "{\"keyframes\": [" + std::string(1 << 20, ' ') + "]}";
  for (const char* path : {"/api/keys", "/api/autosave"}) {
    auto r = PutJson(path, huge);
    // The server answers 400 (or, having refused to read the rest, closes the connection).
    if (r) {
      EXPECT_EQ(r->status, 400) << path;
    }
  }
  EXPECT_TRUE(Alive());
  auto ok = PutJson("/api/keys", KeysBody({0, 5}, 3));
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
}

TEST_F(EditorServerTest, RefusesForeignHostsOriginsAndNonJsonBodies) {
  Start();
  httplib::Headers foreign_host = {{"Host", "evil.example:80"}};
  auto rebinding = Client().Get("/api/info", foreign_host);
  ASSERT_TRUE(rebinding);
  EXPECT_EQ(rebinding->status, 403);
  httplib::Headers foreign_origin = {{"Origin", "http://evil.example"}};
  auto csrf = Client().Put("/api/keys", foreign_origin, KeysBody({0}, 1), "application/json");
  ASSERT_TRUE(csrf);
  EXPECT_EQ(csrf->status, 403);
  auto form = Client().Put("/api/keys", KeysBody({0}, 1), "text/plain");
  ASSERT_TRUE(form);
  EXPECT_EQ(form->status, 400);
  EXPECT_FALSE(fs::exists(keys_));
  httplib::Headers same_origin = {
      {"Origin", "http://127.0.0.1:" + std::to_string(server_->port())}};
  auto page = Client().Put("/api/keys", same_origin, KeysBody({0}, 1), "application/json");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
}

TEST_F(EditorServerTest, SaveWritesKeysAtomicallyKeepingABackup) {
  Start();
  auto first = PutJson("/api/keys", KeysBody({0, 9}, 11));
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 200);
  EXPECT_FALSE(fs::exists(folder_ / "keys.json.bak"));  // nothing to back up yet
  const KeysFile saved = ReadKeysFile(keys_);
  ASSERT_EQ(saved.keyframes.size(), 2u);
  EXPECT_EQ(saved.video, "clip.mp4");  // relative to keys.json's folder
  EXPECT_DOUBLE_EQ(saved.keyframes[1].joints[Index(Landmark::kNeck)]->x(), 11);

  ASSERT_EQ(PutJson("/api/autosave", KeysBody({}, 12))->status, 200);
  ASSERT_TRUE(fs::exists(folder_ / "keys.json.autosave"));
  auto second = PutJson("/api/keys", KeysBody({0, 4, 9}, 22));
  ASSERT_TRUE(second);
  ASSERT_EQ(second->status, 200);
  EXPECT_EQ(ReadKeysFile(keys_).keyframes.size(), 3u);
  EXPECT_EQ(ReadKeysFile(folder_ / "keys.json.bak").keyframes.size(), 2u);
  EXPECT_FALSE(fs::exists(folder_ / "keys.json.autosave"));  // saved: nothing unsaved left
  const json got = json::parse(Client().Get("/api/keys")->body);
  EXPECT_EQ(got["keys"]["keyframes"].size(), 3u);
  EXPECT_TRUE(got["autosave"].is_null());
}

TEST_F(EditorServerTest, ConcurrentSavesLeaveAValidKeysFile) {
  Start();
  constexpr int kThreads = 8, kSavesEach = 12;
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < kSavesEach; ++i) {
        // Each thread saves a different number of keyframes, so the file tells whose save won.
        std::vector<int> frames;
        for (int f = 0; f <= t; ++f) frames.push_back(f);
        auto r = (i % 3 == 2) ? PutJson("/api/autosave", KeysBody(frames, 100 * t + i))
                              : PutJson("/api/keys", KeysBody(frames, 100 * t + i));
        if (!r || r->status != 200) ++failures;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(failures, 0);
  const KeysFile keys = ReadKeysFile(keys_);  // throws when the file is damaged
  ASSERT_GE(keys.keyframes.size(), 1u);
  // Whole: the keyframe count and the neck's x come from the same save.
  const int thread = static_cast<int>(keys.keyframes.size()) - 1;
  const double x = keys.keyframes[0].joints[Index(Landmark::kNeck)]->x();
  EXPECT_EQ(static_cast<int>(x) / 100, thread);
  for (const Keyframe& k : keys.keyframes)
    EXPECT_DOUBLE_EQ(k.joints[Index(Landmark::kNeck)]->x(), x);
  ReadKeysFile(folder_ / "keys.json.bak");
  for (const auto& entry : fs::directory_iterator(folder_)) {
    EXPECT_EQ(entry.path().filename().string().find(".vmocap-"), std::string::npos) << entry.path();
  }
}

TEST_F(EditorServerTest, AutosaveIsOfferedUntilDiscarded) {
  Start();
  ASSERT_EQ(PutJson("/api/autosave", KeysBody({}, 1))->status,
            200);  // work in progress may be empty
  json got = json::parse(Client().Get("/api/keys")->body);
  EXPECT_TRUE(got["keys"].is_null());
  ASSERT_FALSE(got["autosave"].is_null());
  EXPECT_EQ(got["autosave"]["keyframes"].size(), 0u);
  ASSERT_EQ(Client().Delete("/api/autosave")->status, 200);
  got = json::parse(Client().Get("/api/keys")->body);
  EXPECT_TRUE(got["autosave"].is_null());
}

TEST_F(EditorServerTest, ReadsAnExistingKeysFileAndRefusesABadOne) {
  WriteFileAtomically(keys_, KeysBody({2, 8}, 7));
  Start();
  const json got = json::parse(Client().Get("/api/keys")->body);
  ASSERT_EQ(got["keys"]["keyframes"].size(), 2u);
  EXPECT_EQ(got["keys"]["keyframes"][1]["frame"], 8);
  Stop();
  WriteFileAtomically(keys_, KeysBody({2, 80}, 7));  // beyond the 10-frame video
  EditorOptions options;
  options.video = video_;
  options.keys = keys_;
  EXPECT_THROW((EditorServer{options, runner_}), InputError);
  options.keys = video_;  // never overwrite an input
  EXPECT_THROW((EditorServer{options, runner_}), InputError);
}

TEST_F(EditorServerTest, TracksInTheBackgroundAndExportsTheResult) {
  Start();
  EXPECT_EQ(Client().Get("/api/result")->status, 404);
  EXPECT_EQ(Client().Get("/api/export/result.json")->status, 404);
  runner_.Hold();
  auto started = Client().Post("/api/track", KeysBody({0, 9}, 5), "application/json");
  ASSERT_TRUE(started);
  EXPECT_EQ(started->status, 202);
  EXPECT_EQ(json::parse(Client().Get("/api/track")->body)["state"], "running");
  auto again = Client().Post("/api/track", KeysBody({0, 9}, 5), "application/json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 409);  // one job at a time
  runner_.Release();
  const json status = WaitForTrack();
  EXPECT_EQ(status["state"], "done");
  EXPECT_DOUBLE_EQ(status["progress"].get<double>(), 1.0);
  EXPECT_EQ(status["message"], "fake run");

  const json result = json::parse(Client().Get("/api/result")->body);
  EXPECT_EQ(result["result"]["frames"].size(), 10u);
  // Confidence is lowest at frame 6, then 5 and 7, ...; spacing 3 keeps 6 and then 2 or 3 away.
  ASSERT_FALSE(result["suggested"].empty());
  EXPECT_EQ(result["suggested"][0], 6);
  auto exported = Client().Get("/api/export/result.json");
  ASSERT_EQ(exported->status, 200);
  EXPECT_EQ(exported->get_header_value("Content-Disposition"),
            "attachment; filename=\"clip.result.json\"");
  const fs::path copy = folder_ / "exported.json";
  WriteFileAtomically(copy, exported->body);
  EXPECT_EQ(ReadMotionFile(copy).frames.size(), 10u);
  auto bvh = Client().Get("/api/export/motion.bvh");
  ASSERT_EQ(bvh->status, 200);
  EXPECT_EQ(bvh->body.rfind("HIERARCHY", 0), 0u);
  auto glb = Client().Get("/api/export/motion.glb");
  ASSERT_EQ(glb->status, 200);
  EXPECT_EQ(glb->get_header_value("Content-Type"), "model/gltf-binary");
  EXPECT_EQ(glb->get_header_value("Content-Disposition"), "attachment; filename=\"clip.glb\"");
  EXPECT_EQ(glb->body.size(), 8u);
  EXPECT_EQ(glb->body.rfind("glTF", 0), 0u);
}

TEST_F(EditorServerTest, ServesThreeJsModulesFromItsFolderOnly) {
  three_dir_ = folder_ / "three";
  fs::create_directories(three_dir_ / "build");
  WriteFileAtomically(three_dir_ / "build" / "three.module.js", "export const REVISION = '187';\n");
  WriteFileAtomically(three_dir_ / "package.json", "{}");
  WriteFileAtomically(folder_ / "secret.js", "root:x:0:0");
  Start();
  EXPECT_EQ(Client().Get("/api/export/motion.glb")->status, 404);  // before any run
  auto module = Client().Get("/vendor/three/build/three.module.js");
  ASSERT_TRUE(module);
  ASSERT_EQ(module->status, 200);
  EXPECT_EQ(module->body, "export const REVISION = '187';\n");
  EXPECT_EQ(module->get_header_value("Content-Type"), "text/javascript; charset=utf-8");
  auto missing = Client().Get("/vendor/three/examples/jsm/loaders/GLTFLoader.js");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  EXPECT_NE(missing->body.find("three.js is not installed"), std::string::npos) << missing->body;
  for (const char* path : {"/vendor/three/package.json",
                           "/vendor/three/build/../../secret.js",
                           "/vendor/three/build/%2e%2e/%2e%2e/secret.js",
                           "/vendor/three/build/..js",
                           "/vendor/three/../secret.js"}) {
    auto r = Client().Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_TRUE(r->status == 404 || r->status == 400) << path << " -> " << r->status;
    EXPECT_EQ(r->body.find("root:"), std::string::npos) << path;
  }
}

// MediaPipe's 33 landmarks as the page posts them: a person standing in the middle of the image.
json MediaPipeLandmarks() {
  json rows = json::array();
  for (int i = 0; i < 33; ++i) rows.push_back({0.4 + 0.2 * (i % 2), 0.1 + 0.025 * i, 0.0, 0.9});
  return rows;
}

TEST_F(EditorServerTest, AutoPoseCompletesTheDetectorsLandmarks) {
  Start();
  const json info = json::parse(Client().Get("/api/info")->body);
  ASSERT_TRUE(info.contains("auto_pose"));
  EXPECT_EQ(info["auto_pose"]["available"].get<bool>(),
            info["auto_pose"]["message"].get<std::string>().empty());
  const json keys = json::parse(KeysBody({0, 9}, 5));
  const json body = {{"frame", 4},
                     {"image", MediaPipeLandmarks()},
                     {"world", MediaPipeLandmarks()},
                     {"keys", keys}};
  auto r = Client().Post("/api/auto-pose", body.dump(), "application/json");
  ASSERT_EQ(r->status, 200) << r->body;
  const json pose = json::parse(r->body);
  EXPECT_TRUE(pose["found"].get<bool>());
  EXPECT_EQ(pose["joints"].size(), 20u);
  EXPECT_EQ(pose["estimated"], json({"head_top", "chest", "l_hand_tip", "r_hand_tip"}));
  EXPECT_TRUE(pose["swapped"].contains("legs"));
  // Bad requests name what is wrong.
  json bad = body;
  bad["image"] = json::array({1, 2});
  r = Client().Post("/api/auto-pose", bad.dump(), "application/json");
  EXPECT_EQ(r->status, 400);
  EXPECT_NE(r->body.find("33 landmarks"), std::string::npos) << r->body;
  bad = body;
  bad["frame"] = 99;
  EXPECT_EQ(Client().Post("/api/auto-pose", bad.dump(), "application/json")->status, 400);
  EXPECT_EQ(Client().Post("/api/auto-pose", "[]", "application/json")->status, 400);
  // Only the package's plain file names are served.
  EXPECT_EQ(Client().Get("/detector/pose/..%2Fpackage.json")->status, 404);
}

TEST_F(EditorServerTest, TracksIn3dWhenThePageAsks) {
  Start();
  EXPECT_EQ(Client().Post("/api/track?mode=4d", KeysBody({0, 9}, 5), "application/json")->status,
            400);
  ASSERT_EQ(Client().Post("/api/track?mode=3d", KeysBody({0, 9}, 5), "application/json")->status,
            202);
  json status = WaitForTrack();
  EXPECT_EQ(status["mode"], "3d");
  EXPECT_EQ(status["message"], "fake 3d run");
  ASSERT_EQ(Client().Post("/api/track", KeysBody({0, 9}, 5), "application/json")->status, 202);
  status = WaitForTrack();
  EXPECT_EQ(status["mode"], "planar");
  EXPECT_EQ(status["message"], "fake run");
}

TEST_F(EditorServerTest, AFailedRunReportsItsError) {
  *runner_.fail = true;
  Start();
  ASSERT_EQ(Client().Post("/api/track", KeysBody({0, 9}, 5), "application/json")->status, 202);
  const json status = WaitForTrack();
  EXPECT_EQ(status["state"], "failed");
  EXPECT_NE(status["message"].get<std::string>().find("too few landmarks"), std::string::npos);
  EXPECT_EQ(Client().Get("/api/result")->status, 404);
  EXPECT_TRUE(Alive());
}

TEST_F(EditorServerTest, StoppingCancelsARunningJob) {
  runner_.Hold();
  Start();
  ASSERT_EQ(Client().Post("/api/track", KeysBody({0, 9}, 5), "application/json")->status, 202);
  server_->Stop();
  thread_.join();
  server_.reset();  // joins the job: the held runner sees the cancel at its next progress report
  SUCCEED();
}

}  // namespace
}  // namespace vmocap::editor
