// The editor's HTTP server (editor_server.h): routes, request checks and the JSON API.
#include "vmocap/editor/editor_server.h"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "vmocap/body/body_model.h"
#include "vmocap/core/error.h"
#include "vmocap/core/landmarks.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/detect/pose_detector.h"
#include "vmocap/editor/auto_pose.h"
#include "vmocap/editor/frame_cache.h"
#include "vmocap/editor/keys_store.h"
#include "vmocap/editor/model_overlay.h"
#include "vmocap/editor/web_assets.h"
#include "vmocap/eval/suggest.h"

namespace vmocap::editor {
namespace fs = std::filesystem;
using nlohmann::json;

const WebAsset* FindWebAsset(std::string_view path) {
  if (path == "/") path = "/index.html";
  for (const WebAsset& asset : WebAssets()) {
    if (asset.path == path) return &asset;
  }
  return nullptr;
}

namespace {

constexpr double kModelHeightM =
    1.7;  // a typical adult: only the overlay's proportions depend on it
constexpr int kSuggestions = 3;
// Each connection holds a worker thread until it is answered or idle this long; 64 workers let a
// browser's connections through while some stall (httplib's default is 8).
constexpr int kWorkerThreads = 64;
constexpr time_t kIdleTimeoutS = 5;

// The requests that carry a body; httplib bounds only Content-Length bodies, so these read theirs
// through BodyKeys (bounded whatever the transfer encoding) and every other request may carry none.
bool IsBodyRoute(const httplib::Request& req) {
  return (req.method == "PUT" && (req.path == "/api/keys" || req.path == "/api/autosave")) ||
         (req.method == "POST" && (req.path == "/api/track" || req.path == "/api/auto-pose"));
}

bool HasBody(const httplib::Request& req) {
  if (req.has_header("Transfer-Encoding")) return true;
  if (req.has_header("Content-Length")) return req.get_header_value("Content-Length") != "0";
  // httplib reads a PUT or POST without Content-Length until the connection closes.
  return req.method == "PUT" || req.method == "POST" || req.method == "PATCH";
}

// Only SO_REUSEADDR: httplib's default adds SO_REUSEPORT, which lets a second editor bind the same
// port and share its requests.
void ExclusivePortOptions(socket_t socket) {
  int yes = 1;
  ::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
}

bool IsLoopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1";
}

void SendJson(httplib::Response& res, const json& body, int status = 200) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body.dump(), "application/json");
}

void SendError(httplib::Response& res, int status, const std::string& message) {
  SendJson(res, {{"error", message}}, status);
}

json ToJson(const KeysFile& keys) { return json::parse(KeysToJson(keys)); }

json Point(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

// Returns the bytes of the regular file `path`, or nullopt when there is none or it cannot be read.
std::optional<std::string> ReadFile(const fs::path& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) return std::nullopt;
  return content;
}

#ifndef VMOCAP_THREE_DIR_DEFAULT
#error "VMOCAP_THREE_DIR_DEFAULT (the source tree's web/node_modules/three) must be defined"
#endif

fs::path ThreeDir(const fs::path& given) {
  if (!given.empty()) return given;
  const char* env = std::getenv("VMOCAP_THREE_DIR");
  return env && *env ? fs::path(env) : fs::path(VMOCAP_THREE_DIR_DEFAULT);
}

// The detector's files for the page (Auto-pose): pose_detector.js from the detect/ folder and the
// npm package's files, by plain file name only; 404 for anything else.
void ServeDetectorFile(const fs::path& path, httplib::Response& res) {
  std::optional<std::string> content = ReadFile(path);
  if (!content) return SendError(res, 404, "not found: " + path.filename().string());
  const std::string name = path.filename().string();
  const auto ends = [&](const std::string& ext) {
    return name.size() >= ext.size() &&
           name.compare(name.size() - ext.size(), ext.size(), ext) == 0;
  };
  const char* type = ends(".js")     ? "text/javascript; charset=utf-8"
                     : ends(".wasm") ? "application/wasm"
                                     : "application/octet-stream";
  res.set_header("Cache-Control", "private, max-age=3600");
  res.set_content(std::move(*content), type);
}

}  // namespace

struct EditorServer::Impl {
  Impl(EditorOptions options_in, TrackRunner runner)
      : options(std::move(options_in)),
        frames(VideoSource(options.video, options.fps), options.frame_cache_bytes),
        keys(options.keys, options.video, frames.num_frames()),
        job(std::move(runner)),
        model(BodyDimensions::ForHeight(kModelHeightM)),
        three_dir(ThreeDir(options.three_dir)) {}

  json Info() const;
  void Routes();
  // Returns a request body (read through `reader`, at most max_body_bytes whatever the transfer
  // encoding), or sends 400 and returns nullopt.
  std::optional<std::string> Body(const httplib::ContentReader& reader, httplib::Response& res);
  // Returns the validated keys of a request body (read as Body does), or sends 400 and returns
  // nullopt.
  std::optional<KeysFile> BodyKeys(const httplib::ContentReader& reader,
                                   httplib::Response& res,
                                   bool allow_no_keyframes);
  bool AllowedHost(const httplib::Request& req) const;

  EditorOptions options;
  FrameCache frames;
  KeysStore keys;
  TrackJob job;
  BodyModel model;
  DetectorInstall detector = DetectorInstall::Default();
  std::string detector_missing;  // why Auto-pose cannot run (empty: it can)
  fs::path three_dir;            // three.js's npm package, served under /vendor/three/
  httplib::Server server;
  int port = 0;
  std::string info_json;  // constant: built once
  std::mutex run_mutex;   // guards running and stop_requested
  std::condition_variable run_ended;
  bool running = false, stop_requested = false;
};

json EditorServer::Impl::Info() const {
  json landmarks = json::array(), parts = json::array(), skeleton = json::array();
  for (int l = 0; l < kNumLandmarks; ++l) landmarks.push_back(LandmarkName(LandmarkAt(l)));
  for (int p = 0; p < kNumParts; ++p) parts.push_back(PartName(PartAt(p)));
  for (const SkeletonEdge& edge : SkeletonEdges(model)) {
    skeleton.push_back({LandmarkName(edge.from), LandmarkName(edge.to)});
  }
  json outlines = json::array();
  for (const PartOutline& o : PartOutlines(model)) {
    outlines.push_back({{"part", PartName(o.part)},
                        {"a", LandmarkName(o.a)},
                        {"b", LandmarkName(o.b)},
                        {"t0", o.t_start},
                        {"t1", o.t_end},
                        {"r0", o.radius_start_m},
                        {"r1", o.radius_end_m}});
  }
  KeysFile saved = keys.Saved().value_or(KeysFile{});
  const PinholeCamera camera = CameraFor(saved, frames.width(), frames.height());
  json defaults = json::object();
  const auto default_pixels = DefaultLandmarks(model, camera);
  for (int l = 0; l < kNumLandmarks; ++l)
    defaults[LandmarkName(LandmarkAt(l))] = Point(default_pixels[l]);
  return {{"video", frames.name()},
          {"video_path", fs::absolute(options.video).string()},
          {"keys_path", fs::absolute(options.keys).string()},
          {"width", frames.width()},
          {"height", frames.height()},
          {"fps", frames.fps()},
          {"num_frames", frames.num_frames()},
          {"landmarks", landmarks},
          {"parts", parts},
          {"skeleton", skeleton},
          {"outlines", outlines},
          {"torso_length_m", TorsoLengthM(model)},
          {"default_joints", defaults},
          {"auto_pose",
           {{"available", detector_missing.empty()},
            {"message", detector_missing},
            {"module", "/detector/pose_detector.js"},
            {"package", "/detector/pose/"}}}};
}

bool EditorServer::Impl::AllowedHost(const httplib::Request& req) const {
  if (!IsLoopback(options.host))
    return true;  // the user opened the editor to the network on purpose
  const std::string host = req.get_header_value("Host");
  const std::string suffix = ":" + std::to_string(port);
  for (const char* name : {"127.0.0.1", "localhost", "[::1]"}) {
    if (host == name + suffix) return true;
  }
  return false;
}

std::optional<std::string> EditorServer::Impl::Body(const httplib::ContentReader& reader,
                                                    httplib::Response& res) {
  std::string body;
  bool too_large = false;
  const bool complete = reader([&](const char* data, size_t length) {
    too_large = body.size() + length > options.max_body_bytes;
    if (!too_large) body.append(data, length);
    return !too_large;
  });
  if (too_large || res.status == 413) {
    SendError(res,
              400,
              "request body too large (the limit is " + std::to_string(options.max_body_bytes) +
                  " bytes)");
    return std::nullopt;
  }
  if (!complete) {
    SendError(res, 400, "request body could not be read");
    return std::nullopt;
  }
  return body;
}

std::optional<KeysFile> EditorServer::Impl::BodyKeys(const httplib::ContentReader& reader,
                                                     httplib::Response& res,
                                                     bool allow_no_keyframes) {
  const std::optional<std::string> body = Body(reader, res);
  if (!body) return std::nullopt;
  try {
    return keys.Parse(*body, "request body", allow_no_keyframes);
  } catch (const InputError& e) {
    SendError(res, 400, e.what());
    return std::nullopt;
  }
}

void EditorServer::Impl::Routes() {
  using httplib::Request;
  using httplib::Response;
  server.set_payload_max_length(options.max_body_bytes);
  server.set_read_timeout(kIdleTimeoutS);
  server.set_write_timeout(10);
  server.set_keep_alive_timeout(kIdleTimeoutS);
  server.new_task_queue = [] { return new httplib::ThreadPool(kWorkerThreads); };
  server.set_socket_options(ExclusivePortOptions);

  // Refuse requests that name a foreign Host (DNS rebinding) and writes from other origins or
  // without a JSON body type (a plain HTML form on another site cannot send application/json).
  server.set_pre_routing_handler([this](const Request& req, Response& res) {
    if (!AllowedHost(req)) {
      SendError(res, 403, "unexpected Host header");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!IsBodyRoute(req) && HasBody(req)) {
      SendError(res, 400, "unexpected request body");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.method == "GET" || req.method == "HEAD")
      return httplib::Server::HandlerResponse::Unhandled;
    const std::string origin = req.get_header_value("Origin");
    if (!origin.empty() && origin != "http://" + req.get_header_value("Host")) {
      SendError(res, 403, "cross-origin request refused");
      return httplib::Server::HandlerResponse::Handled;
    }
    if ((req.method == "PUT" || req.method == "POST") &&
        req.get_header_value("Content-Type").rfind("application/json", 0) != 0) {
      SendError(res, 400, "expected a JSON body (Content-Type: application/json)");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  // Errors without a body (unknown path, oversized body, bad request line) get a JSON message; an
  // oversized body is bad input like any other (400).
  server.set_error_handler([](const Request& req, Response& res) {
    if (res.status == 413) {
      res.status = 400;
      SendError(res, 400, "request body too large");
    } else if (res.body.empty()) {
      SendError(res, res.status, res.status == 404 ? "not found" : "bad request");
    }
  });
  server.set_exception_handler([](const Request& req, Response& res, std::exception_ptr error) {
    std::string message = "internal error";
    try {
      std::rethrow_exception(error);
    } catch (const InputError& e) {
      SendError(res, 400, e.what());
      return;
    } catch (const std::exception& e) {
      message += std::string(": ") + e.what();
    } catch (...) {
    }
    SendError(res, 500, message);
  });

  // The page: only the embedded files (web/ and its ES modules in web/js/), looked up by exact
  // name (no file system access at all).
  server.Get(R"(/(?:js/)?[A-Za-z0-9_.\-]*)", [](const Request& req, Response& res) {
    const WebAsset* asset = FindWebAsset(req.path);
    if (!asset) return SendError(res, 404, "not found");
    res.set_header("Cache-Control", "no-cache");
    res.set_content(
        asset->content.data(), asset->content.size(), std::string(asset->content_type).c_str());
  });

  // The detector for Auto-pose, run in the page: its module and the npm package, served locally.
  server.Get("/detector/pose_detector.js", [this](const Request&, Response& res) {
    ServeDetectorFile(detector.assets_dir / "pose_detector.js", res);
  });
  server.Get(R"(/detector/pose/([A-Za-z0-9_][A-Za-z0-9_.\-]*))",
             [this](const Request& req, Response& res) {
               ServeDetectorFile(detector.PackageDir() / req.matches[1].str(), res);
             });
  server.Post("/api/auto-pose",
              [this](const Request&, Response& res, const httplib::ContentReader& reader) {
                const std::optional<std::string> body = Body(reader, res);
                if (!body) return;
                const auto parse_keys = [this](const std::string& text) {
                  return keys.Parse(text, "request body keys", /*allow_no_keyframes=*/true);
                };
                SendJson(
                    res,
                    AutoPoseAnswer(
                        *body, frames.width(), frames.height(), frames.num_frames(), parse_keys));
              });

  server.Get("/api/info", [this](const Request&, Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(info_json, "application/json");
  });

  server.Get(R"(/api/frame/(\d{1,9})\.jpg)", [this](const Request& req, Response& res) {
    const long index = std::stol(req.matches[1].str());
    if (index >= frames.num_frames()) {
      return SendError(res,
                       404,
                       "frame " + std::to_string(index) + " is beyond the video (" +
                           std::to_string(frames.num_frames()) + " frames)");
    }
    const auto jpeg = frames.Jpeg(static_cast<int>(index));
    res.set_header("Cache-Control", "private, max-age=3600");
    res.set_content(jpeg->data(), jpeg->size(), "image/jpeg");
  });

  server.Get("/api/keys", [this](const Request&, Response& res) {
    const auto saved = keys.Saved();
    const auto autosaved = keys.Autosaved();
    SendJson(res,
             {{"keys", saved ? ToJson(*saved) : json(nullptr)},
              {"autosave", autosaved ? ToJson(*autosaved) : json(nullptr)},
              {"path", fs::absolute(keys.path()).string()}});
  });

  using httplib::ContentReader;
  server.Put("/api/keys", [this](const Request&, Response& res, const ContentReader& reader) {
    auto parsed = BodyKeys(reader, res, /*allow_no_keyframes=*/false);
    if (!parsed) return;
    const size_t count = parsed->keyframes.size();
    keys.Save(std::move(*parsed));
    SendJson(res,
             {{"saved", true}, {"path", fs::absolute(keys.path()).string()}, {"keyframes", count}});
  });

  server.Put("/api/autosave", [this](const Request&, Response& res, const ContentReader& reader) {
    auto parsed = BodyKeys(reader, res, /*allow_no_keyframes=*/true);
    if (!parsed) return;
    keys.Autosave(std::move(*parsed));
    SendJson(res, {{"autosaved", true}});
  });

  server.Delete("/api/autosave", [this](const Request&, Response& res) {
    keys.DiscardAutosave();
    SendJson(res, {{"discarded", true}});
  });

  server.Post("/api/track", [this](const Request& req, Response& res, const ContentReader& reader) {
    TrackSettings settings;
    const std::string mode = req.has_param("mode") ? req.get_param_value("mode") : "planar";
    if (mode == "3d") {
      settings.mode = MotionMode::k3d;
    } else if (mode != "planar") {
      return SendError(res, 400, "mode: expected planar or 3d, got " + mode.substr(0, 40));
    }
    auto parsed = BodyKeys(reader, res, /*allow_no_keyframes=*/false);
    if (!parsed) return;
    parsed->video = options.video.string();
    if (!job.Start(options.video, *parsed, settings))
      return SendError(res, 409, "tracking is already running");
    SendJson(res, {{"run", job.status().run}}, 202);
  });

  server.Get("/api/track", [this](const Request&, Response& res) {
    const TrackJob::Status s = job.status();
    SendJson(res,
             {{"state", StateName(s.state)},
              {"run", s.run},
              {"progress", s.progress},
              {"stage", s.stage},
              {"message", s.message},
              {"mode", s.settings.mode == MotionMode::k3d ? "3d" : "planar"},
              {"has_result", job.output() != nullptr}});
  });

  server.Get("/api/result", [this](const Request&, Response& res) {
    const auto output = job.output();
    if (!output) return SendError(res, 404, "no tracking result yet");
    std::vector<int> keyframes;
    if (const auto saved = keys.Saved()) {
      for (const Keyframe& k : saved->keyframes) keyframes.push_back(k.frame);
    }
    const int spacing = std::max(3, static_cast<int>(output->result.frames.size()) / 10);
    SendJson(res,
             {{"run", job.status().run},
              {"result", json::parse(MotionToJson(output->result))},
              {"suggested", SuggestKeyframes(output->result, keyframes, kSuggestions, spacing)},
              {"summary", output->summary},
              {"has_bvh", !output->bvh.empty()}});
  });

  const std::string stem = fs::path(frames.name()).stem().string();
  server.Get("/api/export/result.json", [this, stem](const Request&, Response& res) {
    const auto output = job.output();
    if (!output) return SendError(res, 404, "no tracking result yet: run Track first");
    res.set_header("Content-Disposition", "attachment; filename=\"" + stem + ".result.json\"");
    res.set_content(MotionToJson(output->result), "application/json");
  });
  server.Get("/api/export/motion.bvh", [this, stem](const Request&, Response& res) {
    const auto output = job.output();
    if (!output || output->bvh.empty()) return SendError(res, 404, "no BVH yet: run Track first");
    res.set_header("Content-Disposition", "attachment; filename=\"" + stem + ".bvh\"");
    res.set_content(output->bvh, "application/octet-stream");
  });
  server.Get("/api/export/motion.glb", [this, stem](const Request&, Response& res) {
    const auto output = job.output();
    if (!output || output->glb.empty()) return SendError(res, 404, "no glTF yet: run Track first");
    res.set_header("Cache-Control", "no-store");
    res.set_header("Content-Disposition", "attachment; filename=\"" + stem + ".glb\"");
    res.set_content(output->glb, "model/gltf-binary");
  });

  // three.js for the 3D view: ES modules of its npm package only (names of word characters joined
  // by single dots and slashes: no "..").
  server.Get(
      R"(/vendor/three/((?:build|examples/jsm)(?:/[A-Za-z0-9_\-]+(?:\.[A-Za-z0-9_\-]+)*)+\.js))",
      [this](const Request& req, Response& res) {
        const std::optional<std::string> file = ReadFile(three_dir / req.matches[1].str());
        if (!file) {
          return SendError(res,
                           404,
                           "three.js is not installed in " + three_dir.string() +
                               " (./vmocap.sh build runs npm ci in web/)");
        }
        res.set_header("Cache-Control", "private, max-age=3600");
        res.set_content(*file, "text/javascript; charset=utf-8");
      });
}

EditorServer::EditorServer(EditorOptions options, TrackRunner runner)
    : impl_(std::make_unique<Impl>(std::move(options), std::move(runner))) {
  Impl& s = *impl_;
  try {
    s.detector.CheckPackage();
  } catch (const InputError& e) {
    s.detector_missing = e.what();
  }
  s.info_json = s.Info().dump();
  s.Routes();
  if (s.options.port == 0) {
    s.port = s.server.bind_to_any_port(s.options.host);
  } else if (s.server.bind_to_port(s.options.host, s.options.port)) {
    s.port = s.options.port;
  } else {
    s.port = -1;
  }
  if (s.port <= 0) {
    throw InputError("command line",
                     "--host " + s.options.host + " --port " + std::to_string(s.options.port),
                     "cannot listen on port " + std::to_string(s.options.port) + " of " +
                         s.options.host +
                         " (the port is in use, or the host is not an address of this machine)");
  }
}

EditorServer::~EditorServer() { Stop(); }

int EditorServer::port() const { return impl_->port; }

std::string EditorServer::url() const {
  const std::string& host = impl_->options.host;
  const std::string shown = host.find(':') != std::string::npos ? "[" + host + "]" : host;
  return "http://" + shown + ":" + std::to_string(impl_->port) + "/";
}

void EditorServer::Run() {
  Impl& s = *impl_;
  {
    std::lock_guard lock(s.run_mutex);
    if (s.stop_requested) return;
    s.running = true;
  }
  s.server.listen_after_bind();
  std::lock_guard lock(s.run_mutex);
  s.running = false;
  s.run_ended.notify_all();
}

void EditorServer::Stop() {
  Impl& s = *impl_;
  std::unique_lock lock(s.run_mutex);
  s.stop_requested = true;
  // httplib's stop() only takes effect once the accept loop runs, so repeat it until Run() returns.
  while (s.running) {
    lock.unlock();
    s.server.stop();
    lock.lock();
    s.run_ended.wait_for(lock, std::chrono::milliseconds(10));
  }
}

}  // namespace vmocap::editor
