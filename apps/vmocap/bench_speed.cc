// vmocap bench speed: the track job's speed end to end and per stage, on synthetic clips of the
// sizes asked for (vmocap synth's walk) and on the real clips, beside MediaPipe Pose full's own
// time per frame where the detector runs (docs/PERFORMANCE.md).
#include "bench_speed.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "bench_clips.h"
#include "detect_run.h"
#include "experiment.h"
#include "options_parse.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/motion_files.h"

namespace vmocap::cli {
namespace {
namespace fs = std::filesystem;

struct SpeedArgs {
  std::string sizes = "640x480,1920x1080", variants, out = "out/speed", json;
  std::string keys_dir = "examples/real", data = "../shared/data";
  int frames = 150;
  bool real = false;
};

struct SpeedClip {
  std::string name;
  VideoSource video;
  KeysFile keys;
  std::string keys_path;
};

// The variants bench speed times (of BenchVariants), by id.
constexpr const char* kSpeedVariants[] = {"planar-tik", "3d-tik", "3d-linear", "3d-detector"};

// The variants named in `list` (comma-separated ids; empty: all of kSpeedVariants).
std::vector<BenchVariant> SelectSpeedVariants(const std::string& list) {
  std::string known;
  for (const char* id : kSpeedVariants) known += (known.empty() ? "" : ",") + std::string(id);
  std::vector<BenchVariant> selected;
  std::stringstream ids(list.empty() ? known : list);
  for (std::string id; std::getline(ids, id, ',');) {
    const auto it = std::find_if(BenchVariants().begin(),
                                 BenchVariants().end(),
                                 [&](const BenchVariant& v) { return v.id == id; });
    if (it == BenchVariants().end() ||
        ("," + known + ",").find("," + id + ",") == std::string::npos) {
      throw InputError("command line", "--variants", "expected " + known + ", got \"" + id + "\"");
    }
    selected.push_back(*it);
  }
  return selected;
}

// Synthetic clips: the built-in walk at each size, keys at its first and last frame.
std::vector<SpeedClip> SyntheticClips(const SpeedArgs& args) {
  std::vector<SpeedClip> clips;
  std::stringstream sizes(args.sizes);
  for (std::string size; std::getline(sizes, size, ',');) {
    if (size.empty()) continue;
    const auto [width, height] = ParseImageSize(size);
    const fs::path dir = fs::path(args.out) / ("walk_" + size);
    std::fprintf(stderr, "vmocap bench speed: rendering the walk at %s\n", size.c_str());
    const SyntheticClip clip =
        MakeClip("builtin:walk", dir, CameraView::kSide, width, height, {0, args.frames - 1}, {});
    clips.push_back({"walk " + size,
                     VideoSource(dir / "video.mp4"),
                     clip.synth.keys,
                     (dir / "keys.json").string()});
  }
  return clips;
}

// The real clips: KEYS_DIR/*_keys.json with their videos in DATA/video.
std::vector<SpeedClip> RealClips(const SpeedArgs& args) {
  const std::vector<fs::path> keys_files = RealKeysFiles(args.keys_dir);
  std::vector<SpeedClip> clips;
  for (const fs::path& keys_path : keys_files) {
    KeysFile keys = ReadKeysFile(keys_path);
    const fs::path video = fs::path(args.data) / "video" / fs::path(keys.video).filename();
    if (!fs::is_regular_file(video)) {
      throw InputError(video.string(), "", "not found (named by " + keys_path.string() + ")");
    }
    clips.push_back(
        {video.stem().string(), VideoSource(video), std::move(keys), keys_path.string()});
  }
  return clips;
}

void RunSpeed(const SpeedArgs& args) {
  if (args.frames < 2) throw InputError("command line", "--frames", "expected at least 2");
  std::vector<BenchVariant> variants = SelectSpeedVariants(args.variants);
  const auto is_detector = [](const BenchVariant& v) {
    return v.init == InitialTrajectoryKind::kDetector;
  };
  if (std::any_of(variants.begin(), variants.end(), is_detector)) {
    try {
      DetectorInstall::Default().Check();
    } catch (const InputError& e) {
      if (!args.variants.empty()) throw;  // asked for by name
      // The default list: the rest, saying why.
      std::fprintf(stderr, "vmocap bench speed: without the detector's variant: %s\n", e.what());
      variants.erase(std::remove_if(variants.begin(), variants.end(), is_detector), variants.end());
    }
  }
  fs::create_directories(args.out);
  std::vector<SpeedClip> clips = SyntheticClips(args);
  if (args.real) {
    for (SpeedClip& c : RealClips(args)) clips.push_back(std::move(c));
  }
  std::printf(
      "| clip | size | frames | variant | total s | frames/s | ms/frame | fit s | match s | "
      "initial "
      "s | refine s | retrack s | output s | of which decode s | detector ms/frame | ratio |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  nlohmann::json rows = nlohmann::json::array();
  for (const SpeedClip& clip : clips) {
    for (const BenchVariant& v : variants) {
      std::fprintf(stderr, "vmocap bench speed: %s, %s\n", clip.name.c_str(), v.id.c_str());
      TrackOptions options;
      options.mode = v.mode;
      options.init = v.init;
      options.refine = v.refine;
      const auto start = std::chrono::steady_clock::now();
      std::optional<BackgroundDetection> detecting;
      if (v.init == InitialTrajectoryKind::kDetector) {
        // As vmocap track: the detector runs while the keyframes are fitted, and is timed with it.
        detecting.emplace(clip.video, TrackDetectOptions(clip.keys), "vmocap bench speed");
        options.detections_later = [&detecting] { return detecting->Get(); };
      }
      const TrackResult result = RunTrack(clip.video, clip.keys, clip.keys_path, options);
      const double total =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const int frames = static_cast<int>(result.motion.frames.size());
      const VideoReader video(clip.video);
      const double detector_ms = detecting ? detecting->timing().detector_ms : 0;
      const double ms_per_frame = 1000 * total / frames;
      const auto& s = result.timing.stage_s;
      auto stage = [&](TrackStage t) { return s[static_cast<int>(t)]; };
      char ratio[32] = "-", detector_cell[32] = "-";
      if (detector_ms > 0) {
        std::snprintf(detector_cell, sizeof detector_cell, "%.0f", detector_ms);
        std::snprintf(ratio, sizeof ratio, "%.2f", ms_per_frame / detector_ms);
      }
      std::printf(
          "| %s | %dx%d | %d | %s | %.1f | %.1f | %.0f | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | "
          "%.2f | %s | %s |\n",
          clip.name.c_str(),
          video.width(),
          video.height(),
          frames,
          v.id.c_str(),
          total,
          frames / total,
          ms_per_frame,
          stage(TrackStage::kFit),
          stage(TrackStage::kMatch),
          stage(TrackStage::kInitial),
          stage(TrackStage::kRefine),
          stage(TrackStage::kRematch),
          stage(TrackStage::kOutput),
          result.timing.decode_s,
          detector_cell,
          ratio);
      std::fflush(stdout);
      nlohmann::json row = {{"clip", clip.name},
                            {"width", video.width()},
                            {"height", video.height()},
                            {"frames", frames},
                            {"variant", v.id},
                            {"total_s", total},
                            {"decode_s", result.timing.decode_s}};
      for (int i = 0; i < kNumTrackStages; ++i)
        row["stage_s"][TrackStageName(static_cast<TrackStage>(i))] = s[i];
      if (detector_ms > 0) row["detector_ms_per_frame"] = detector_ms;
      rows.push_back(row);
    }
  }
  std::printf(
      "\ntotal: RunTrack and, for the detector, its run in chromium alongside (as vmocap track); "
      "stages: wall time of each (the detector's trajectory waits in \"initial\" for the "
      "detector); "
      "ratio: vmocap's ms/frame over MediaPipe full's own ms/frame in the same run. Peak memory: "
      "/usr/bin/time -v vmocap track (docs/PERFORMANCE.md).\n");
  if (!args.json.empty()) WriteFileAtomically(args.json, rows.dump(1) + "\n");
}

}  // namespace

void SetupBenchSpeed(CLI::App* bench) {
  auto args = std::make_shared<SpeedArgs>();
  CLI::App* cmd = bench->add_subcommand(
      "speed", "The track job's speed end to end and per stage on synthetic (and real) clips");
  cmd->add_option("--sizes", args->sizes, "synthetic clip sizes WxH, comma-separated")
      ->capture_default_str();
  cmd->add_option("--frames", args->frames, "frames of each synthetic clip")->capture_default_str();
  std::string ids;
  for (const char* id : kSpeedVariants) ids += (ids.empty() ? "" : ",") + std::string(id);
  cmd->add_option(
      "--variants",
      args->variants,
      "comma-separated variants (default all of " + ids + "; the detector's needs chromium)");
  cmd->add_flag("--real", args->real, "also the real clips (KEYS_DIR/*_keys.json, DATA/video)");
  cmd->add_option("--keys-dir", args->keys_dir, "folder of the real clips' *_keys.json")
      ->capture_default_str();
  cmd->add_option("--data", args->data, "the shared data folder")->capture_default_str();
  cmd->add_option("--out", args->out, "folder for the synthetic clips")->capture_default_str();
  cmd->add_option("--json", args->json, "also write every row's figures as JSON to this file");
  cmd->callback([args] { RunSpeed(*args); });
}

}  // namespace vmocap::cli
