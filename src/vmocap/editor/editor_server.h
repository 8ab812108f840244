// The keyframe editor's HTTP server (issue #6, `vmocap edit`): serves the page embedded from web/,
// the video's frames as JPEG, and a small JSON API over one video and its keys.json.
//
// API (all JSON unless stated; errors are {"error": "..."} with status 400, 404, 409 or 403):
//   GET  /api/info                  video size, fps, frame count, landmark and part names, skeleton
//   lines,
//                                   part outlines, default landmarks for a first keyframe
//   GET  /api/frame/<n>.jpg         frame n as JPEG at the video's resolution (cached)
//   GET  /api/keys                  {"keys": keys.json or null, "autosave": unsaved work or null}
//   PUT  /api/keys                  keys.json body: validated, saved atomically (previous -> .bak)
//   PUT  /api/autosave              keys.json body (may have no keyframes): written to .autosave
//   DELETE /api/autosave            discards the autosave
//   POST /api/track[?mode=planar|3d] keys.json body: starts tracking in the background (409 if
//                                   running); mode as `vmocap track --mode`, planar by default
//   GET  /api/track                 {"state", "run", "progress", "stage", "message", "mode"}
//   GET  /api/result                {"run", "result": result.json, "suggested": [frames]} (404
//                                   before); result.keyframe_depth in 3D mode
//   POST /api/auto-pose             {"frame", "image", "world" (MediaPipe's 33 landmarks from the
//                                   page's detector), "keys"}: the 20 landmarks (auto_pose.h)
//   GET  /detector/pose_detector.js, /detector/pose/<file>: the detector's module and npm package
//                                   (detect/), for Auto-pose; /api/info's auto_pose says whether
//                                   they are installed
//   GET  /api/export/result.json    result.json as a download
//   GET  /api/export/motion.bvh     BVH as a download
//   GET  /api/export/motion.glb     glTF binary (gltf/gltf_export.h) as a download; the 3D view's
//                                   model
//   GET  /vendor/three/<path>.js    three.js's ES modules (build/, examples/jsm/) from three_dir
// Bound to 127.0.0.1 unless another host is asked for; requests naming another Host (DNS rebinding)
// and cross-origin writes are refused.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>

#include "vmocap/editor/track_job.h"

namespace vmocap::editor {

// How to start the editor.
struct EditorOptions {
  std::filesystem::path video;           // the edited video (file, image folder or pattern)
  double fps = 0;                        // images' frame rate (VideoSource::fps); 0 for a video
  std::filesystem::path keys;            // keys.json: read when present, written by Save
  std::string host = "127.0.0.1";        // interface to bind; loopback unless the user asks
  int port = 0;                          // 0: any free port
  std::size_t max_body_bytes = 8 << 20;  // larger request bodies are refused with 400
  std::size_t frame_cache_bytes = 256 << 20;
  // three.js's npm package (web/node_modules/three, npm ci in web/ by vmocap.sh) for the 3D view;
  // empty: $VMOCAP_THREE_DIR, else the source tree's web/node_modules/three.
  std::filesystem::path three_dir;
};

// The editor server over one video. Binds in the constructor; Run() serves until Stop().
class EditorServer {
 public:
  // Opens the video and keys.json and binds host:port. Throws InputError for a bad video or keys
  // file or when the port cannot be bound. `runner` does the tracking for POST /api/track.
  EditorServer(EditorOptions options, TrackRunner runner);
  ~EditorServer();
  EditorServer(const EditorServer&) = delete;
  EditorServer& operator=(const EditorServer&) = delete;

  // Returns the bound port.
  int port() const;
  // Returns the page's address, "http://127.0.0.1:PORT/".
  std::string url() const;
  // Serves requests on the calling thread until Stop(); returns at once when Stop() came first.
  void Run();
  // Makes Run() return (and waits for that); callable from any thread, before or during Run().
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vmocap::editor
