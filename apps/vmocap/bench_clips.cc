// vmocap bench renders [DIR] and vmocap bench real: the tracker's variants on footage vmocap did
// not draw. Renders: every folder of DIR holding video.mp4, keys.json and truth.json (realistic
// renders with exact truth, ../shared/tools/render), measured on the 19 landmarks but head_top.
// Real clips: every *_keys.json of a keys folder with its video and the reference landmarks named
// after the video (a learned detector's, or a multi-camera triangulation), measured on the 12 limb
// joints. The keyframes are left out of every figure: they match by construction.
#include "bench_clips.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>

#include "detect_run.h"
#include "experiment.h"
#include "options_parse.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/landmarks.h"

namespace vmocap::cli {
namespace fs = std::filesystem;

const std::vector<BenchVariant>& BenchVariants() {
  static const std::vector<BenchVariant> variants = {
      {"planar-linear",
       "planar, linear",
       MotionMode::kPlanar,
       InitialTrajectoryKind::kLinear,
       false},
      {"planar-tik",
       "planar, template-ik + refine",
       MotionMode::kPlanar,
       InitialTrajectoryKind::kTemplateIk,
       true},
      {"3d-linear", "3d, linear", MotionMode::k3d, InitialTrajectoryKind::kLinear, false},
      {"3d-tik",
       "3d, template-ik + refine",
       MotionMode::k3d,
       InitialTrajectoryKind::kTemplateIk,
       true},
      {"planar-detector",
       "planar, detector",
       MotionMode::kPlanar,
       InitialTrajectoryKind::kDetector,
       false},
      {"3d-detector", "3d, detector", MotionMode::k3d, InitialTrajectoryKind::kDetector, false},
      {"3d-detector-refine",
       "3d, detector + refine",
       MotionMode::k3d,
       InitialTrajectoryKind::kDetector,
       true},
      {"3d-detector-unshifted",
       "3d, detector, --no-keyframe-shift",
       MotionMode::k3d,
       InitialTrajectoryKind::kDetector,
       false,
       false},
  };
  return variants;
}

namespace {

struct BenchArgs {
  std::string dir, out = "out/bench", variants, clips, detections, keys_dir = "examples/real";
  std::string data = "../shared/data", json;
  bool detect = false;
  int detect_every = 1;
};

// The variants named in `list` (comma-separated ids; empty: every variant, the detector's only
// where detections are at hand).
std::vector<BenchVariant> SelectVariants(const std::string& list, bool detections) {
  std::vector<BenchVariant> selected;
  if (list.empty()) {
    for (const BenchVariant& v : BenchVariants()) {
      if (v.init != InitialTrajectoryKind::kDetector || detections) selected.push_back(v);
    }
    return selected;
  }
  std::string known;
  for (const BenchVariant& v : BenchVariants()) known += (known.empty() ? "" : ", ") + v.id;
  size_t start = 0;
  while (start <= list.size()) {
    const size_t end = std::min(list.find(',', start), list.size());
    const std::string id = list.substr(start, end - start);
    const auto it = std::find_if(BenchVariants().begin(),
                                 BenchVariants().end(),
                                 [&](const BenchVariant& v) { return v.id == id; });
    if (it == BenchVariants().end()) {
      throw InputError("command line", "--variants", "expected " + known + ", got \"" + id + "\"");
    }
    if (it->init == InitialTrajectoryKind::kDetector && !detections) {
      throw InputError("command line", "--variants", id + " needs --detections DIR or --detect");
    }
    selected.push_back(*it);
    start = end + 1;
  }
  return selected;
}

bool Selected(const std::string& clips, const std::string& name) {
  if (clips.empty()) return true;
  const std::string list = "," + clips + ",";
  return list.find("," + name + ",") != std::string::npos;
}

// The detections of clip `name`: DIR/NAME.json or the first DIR/NAME.*.json; with --detect, run and
// written to OUT/NAME.detections.json. Empty when neither is asked for.
std::vector<LandmarkObservation> DetectionsFor(const BenchArgs& args, const MeasuredClip& clip) {
  if (args.detections.empty() && !args.detect) return {};
  VideoReader video(clip.video);
  if (!args.detections.empty()) {
    std::vector<fs::path> candidates;
    for (const auto& entry : fs::directory_iterator(args.detections)) {
      const std::string file = entry.path().filename().string();
      if (file == clip.name + ".json" ||
          (file.rfind(clip.name + ".", 0) == 0 && entry.path().extension() == ".json")) {
        candidates.push_back(entry.path());
      }
    }
    std::sort(candidates.begin(), candidates.end());
    if (candidates.empty()) {
      throw InputError(
          args.detections, "", "no " + clip.name + ".json or " + clip.name + ".*.json");
    }
    return ObservationsOf(ReadDetectionsFile(candidates.front()), candidates.front(), video);
  }
  const DetectOptions detect = TrackDetectOptions(clip.keys, args.detect_every);
  const DetectionsFile detections = RunDetector(video, detect, "vmocap bench");
  WriteFileAtomically(fs::path(args.out) / (clip.name + ".detections.json"),
                      DetectionsToJson(detections));
  return ObservationsOf(detections, clip.video.string(), video);
}

std::vector<int> KeyframeFrames(const KeysFile& keys) {
  std::vector<int> frames;
  for (const Keyframe& k : keys.keyframes) frames.push_back(k.frame);
  return frames;
}

// The `count` frames of the largest mean 2D error, in frame order.
std::vector<int> WorstFrames(const Evaluation& e, int count) {
  std::vector<int> order(e.frames.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return e.frame_mean_px[a] > e.frame_mean_px[b];
  });
  order.resize(std::min<size_t>(order.size(), count));
  std::vector<int> frames;
  for (int i : order) frames.push_back(e.frames[i]);
  std::sort(frames.begin(), frames.end());
  return frames;
}

std::string Mm(const std::optional<ErrorStats>& s) {
  if (!s) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.0f", 1000 * s->mean);
  return text;
}

// One table row; also the row's figures in `json`.
void PrintRow(const std::string& clip,
              const std::string& against,
              const BenchVariant& v,
              const Evaluation& e,
              double seconds,
              nlohmann::json* json) {
  const double percent = 100 * e.error2d_px.mean / e.body_height_px;
  std::printf("| %s | %s | %d | %s | %.2f | %.2f%% | %.2f | %.1f%% | %s | %s | %.1f |\n",
              clip.c_str(),
              against.c_str(),
              e.frames_compared,
              v.label.c_str(),
              e.error2d_px.mean,
              percent,
              e.error2d_px.p95,
              100 * e.pck5,
              Mm(e.pa_mpjpe_m).c_str(),
              Mm(e.mpjpe_root_m).c_str(),
              seconds);
  std::fflush(stdout);
  nlohmann::json row = {{"clip", clip},
                        {"against", against},
                        {"variant", v.id},
                        {"frames", e.frames_compared},
                        {"mean_px", e.error2d_px.mean},
                        {"mean_percent_height", percent},
                        {"p95_px", e.error2d_px.p95},
                        {"pck5", e.pck5},
                        {"seconds", seconds}};
  if (e.pa_mpjpe_m) row["pa_mpjpe_mm"] = 1000 * e.pa_mpjpe_m->mean;
  if (e.mpjpe_root_m) row["mpjpe_root_mm"] = 1000 * e.mpjpe_root_m->mean;
  json->push_back(row);
}

void PrintHeader() {
  std::printf(
      "| clip | against | frames | variant | 2D mean px | %% of height | p95 px | PCK@5%% | "
      "PA-MPJPE mm | MPJPE mm | time s |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
}

// Runs every variant on `clip`, measured against its truth and each of `others` (name, motion);
// prints a row each, writes OUT/CLIP/VARIANT.json and OUT/CLIP_VARIANT_worst.png.
void BenchClip(const BenchArgs& args,
               const MeasuredClip& clip,
               const std::string& truth_label,
               const std::vector<std::pair<std::string, MotionFile>>& others,
               const std::vector<BenchVariant>& variants,
               int index,
               int count,
               nlohmann::json* json) {
  const fs::path out = fs::path(args.out);
  fs::create_directories(out / clip.name);
  std::vector<LandmarkObservation> detections;
  const bool any_detector = std::any_of(variants.begin(), variants.end(), [](const auto& v) {
    return v.init == InitialTrajectoryKind::kDetector;
  });
  if (any_detector) detections = DetectionsFor(args, clip);
  for (size_t i = 0; i < variants.size(); ++i) {
    const BenchVariant& v = variants[i];
    std::fprintf(stderr,
                 "vmocap bench: clip %d/%d %s, variant %zu/%zu %s\n",
                 index + 1,
                 count,
                 clip.name.c_str(),
                 i + 1,
                 variants.size(),
                 v.label.c_str());
    TrackOptions options;
    options.mode = v.mode;
    options.init = v.init;
    options.refine = v.refine;
    options.detector.shift_to_keyframes = v.shift_to_keyframes;
    options.detector.along_from_keyframes = v.shift_to_keyframes;
    UseThreads(kMaxTrackThreads, &options);
    if (v.init == InitialTrajectoryKind::kDetector) options.detections = detections;
    const VariantOutcome outcome = RunVariant(clip, v.label, options);
    PrintRow(clip.name, truth_label, v, outcome.evaluation, outcome.seconds, json);
    for (const auto& [label, reference] : others) {
      const Evaluation e = Evaluate(
          outcome.track.motion, reference, clip.excluded_landmarks, clip.name, clip.skip_frames);
      PrintRow(clip.name, label, v, e, outcome.seconds, json);
    }
    WriteFileAtomically(out / clip.name / (v.id + ".json"), MotionToJson(outcome.track.motion));
    WriteOverlayStrip(clip,
                      outcome,
                      WorstFrames(outcome.evaluation, 5),
                      240,
                      out / (clip.name + "_" + v.id + "_worst.png"),
                      true);
  }
}

void WriteJson(const BenchArgs& args, const nlohmann::json& rows) {
  if (!args.json.empty()) WriteFileAtomically(args.json, rows.dump(1) + "\n");
}

// --detect-every only says how --detect runs the detector.
void CheckDetectEvery(const BenchArgs& args) {
  if (args.detect_every != 1 && !args.detect)
    throw InputError("command line", "--detect-every", "how --detect runs: only with --detect");
}

void RunRenders(const BenchArgs& args) {
  CheckDetectEvery(args);
  const auto variants = SelectVariants(args.variants, !args.detections.empty() || args.detect);
  const fs::path dir = args.dir.empty() ? fs::path(args.data) / "renders" : fs::path(args.dir);
  if (!fs::is_directory(dir))
    throw InputError(dir.string(), "", "is not a folder of rendered clips");
  std::vector<fs::path> folders;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path p = entry.path();
    if (fs::is_regular_file(p / "video.mp4") && fs::is_regular_file(p / "keys.json") &&
        fs::is_regular_file(p / "truth.json") && Selected(args.clips, p.filename().string())) {
      folders.push_back(p);
    }
  }
  std::sort(folders.begin(), folders.end());
  if (folders.empty()) {
    throw InputError(dir.string(), "", "no folder with video.mp4, keys.json and truth.json");
  }
  fs::create_directories(args.out);
  PrintHeader();
  nlohmann::json rows = nlohmann::json::array();
  for (size_t i = 0; i < folders.size(); ++i) {
    MeasuredClip clip;
    clip.name = folders[i].filename().string();
    clip.video = folders[i] / "video.mp4";
    clip.keys_path = folders[i] / "keys.json";
    clip.keys = ReadKeysFile(clip.keys_path);
    clip.truth = ReadMotionFile(folders[i] / "truth.json");
    // head_top: the renders' truth puts it at the skull's top joint, which the mannequins' hair
    // and the model's head ellipse place differently (docs/ACCURACY.md).
    clip.excluded_landmarks[Index(Landmark::kHeadTop)] = true;
    clip.skip_frames = KeyframeFrames(clip.keys);
    BenchClip(args, clip, "truth", {}, variants, i, folders.size(), &rows);
  }
  WriteJson(args, rows);
}

void RunReal(const BenchArgs& args) {
  CheckDetectEvery(args);
  const auto variants = SelectVariants(args.variants, !args.detections.empty() || args.detect);
  const fs::path data = args.data;
  const std::vector<fs::path> keys_files = RealKeysFiles(args.keys_dir);
  fs::create_directories(args.out);
  // The 12 limb joints: the references' head and trunk landmarks are not the model's.
  std::array<bool, kNumLandmarks> excluded;
  excluded.fill(true);
  for (Landmark l : kLimbJoints) excluded[Index(l)] = false;
  PrintHeader();
  nlohmann::json rows = nlohmann::json::array();
  int index = 0;
  for (const fs::path& keys_path : keys_files) {
    MeasuredClip clip;
    clip.keys_path = keys_path;
    clip.keys = ReadKeysFile(keys_path);
    if (clip.keys.video.empty()) {
      throw InputError(keys_path.string(), "video", "expected the video's file name");
    }
    clip.video = data / "video" / fs::path(clip.keys.video).filename();
    clip.name = clip.video.stem().string();
    if (!Selected(args.clips, clip.name)) continue;
    if (!fs::is_regular_file(clip.video)) {
      throw InputError(
          clip.video.string(),
          "",
          "not found (the video " + keys_path.string() + " names, in --data DIR/video)");
    }
    std::vector<std::pair<std::string, MotionFile>> references;
    for (const auto& entry : fs::directory_iterator(data / "reference")) {
      const std::string file = entry.path().filename().string();
      if (file.rfind(clip.name + ".", 0) == 0 && entry.path().extension() == ".json") {
        const std::string label =
            file.substr(clip.name.size() + 1, file.size() - clip.name.size() - 6);
        references.emplace_back(label, ReadMotionFile(entry.path()));
      }
    }
    if (references.empty()) {
      throw InputError((data / "reference").string(), "", "no " + clip.name + ".*.json reference");
    }
    std::sort(references.begin(), references.end(), [](const auto& a, const auto& b) {
      return a.first < b.first;
    });
    clip.truth = references.front().second;
    clip.excluded_landmarks = excluded;
    clip.skip_frames = KeyframeFrames(clip.keys);
    const std::string first_label = references.front().first;
    references.erase(references.begin());
    BenchClip(args, clip, first_label, references, variants, index++, keys_files.size(), &rows);
  }
  WriteJson(args, rows);
}

}  // namespace

std::vector<fs::path> RealKeysFiles(const fs::path& keys_dir) {
  if (!fs::is_directory(keys_dir)) throw InputError(keys_dir.string(), "", "is not a folder");
  std::vector<fs::path> keys_files;
  for (const auto& entry : fs::directory_iterator(keys_dir)) {
    const std::string file = entry.path().filename().string();
    if (file.size() > 10 && file.substr(file.size() - 10) == "_keys.json") {
      keys_files.push_back(entry.path());
    }
  }
  std::sort(keys_files.begin(), keys_files.end());
  if (keys_files.empty()) throw InputError(keys_dir.string(), "", "holds no *_keys.json");
  return keys_files;
}

void SetupBenchClips(CLI::App* bench) {
  auto args = std::make_shared<BenchArgs>();
  auto common = [args](CLI::App* cmd) {
    cmd->add_option("--out",
                    args->out,
                    "folder for each variant's result.json and the overlay strips of the 5 worst "
                    "frames (default out/bench)");
    std::string ids;
    for (const BenchVariant& v : BenchVariants()) ids += (ids.empty() ? "" : ",") + v.id;
    cmd->add_option("--variants",
                    args->variants,
                    "comma-separated variants (default all of " + ids +
                        "; the detector's with --detections or --detect)");
    cmd->add_option("--clips", args->clips, "comma-separated clip names (default all)");
    cmd->add_option("--detections",
                    args->detections,
                    "folder of detections.json files named CLIP.json or CLIP.*.json (vmocap "
                    "detect) for the detector variants");
    cmd->add_flag(
        "--detect", args->detect, "run vmocap detect (full model) for the detector variants");
    cmd->add_option("--detect-every",
                    args->detect_every,
                    "with --detect: on every N-th frame and the keyframes, as vmocap track "
                    "--detect-every")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    cmd->add_option("--data", args->data, "the shared data folder (default ../shared/data)");
    cmd->add_option("--json", args->json, "also write every row's figures as JSON to this file");
  };
  CLI::App* renders = bench->add_subcommand(
      "renders",
      "Every variant on each rendered clip of DIR (default DATA/renders) against its truth");
  renders->add_option(
      "dir", args->dir, "folder of clip folders (video.mp4, keys.json, truth.json)");
  common(renders);
  renders->callback([args] { RunRenders(*args); });
  CLI::App* real = bench->add_subcommand(
      "real", "Every variant on the real clips (KEYS_DIR/*_keys.json) against DATA/reference");
  real->add_option("--keys-dir", args->keys_dir, "folder of *_keys.json (default examples/real)");
  common(real);
  real->callback([args] { RunReal(*args); });
}

}  // namespace vmocap::cli
