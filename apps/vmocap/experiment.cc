// The synthetic-clip experiments shared by `vmocap demo` and `vmocap bench paper` (experiment.h).
#include "experiment.h"

#include <chrono>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/export/model_overlay.h"
#include "vmocap/video/video_io.h"

namespace vmocap::cli {
namespace fs = std::filesystem;

SyntheticClip MakeClip(const std::string& motion,
                       const fs::path& dir,
                       CameraView view,
                       int width,
                       int height,
                       std::pair<int, int> frames,
                       const std::vector<Part>& exclude) {
  SynthOptions options;
  options.view = view;
  options.width = width;
  options.height = height;
  options.source = motion;
  if (frames.first <= frames.second) options.frames = frames;
  SyntheticClip clip;
  clip.dir = dir;
  clip.synth = SynthesizeClip(LoadMotion(motion), options, dir);
  if (!exclude.empty()) {
    // The excluded parts are not measured (the paper left out the arm hidden behind the body): say
    // so in keys.json and leave their end landmarks out of the evaluation.
    clip.synth.keys.exclude = exclude;
    WriteFileAtomically(dir / "keys.json", KeysToJson(clip.synth.keys));
    for (Part part : exclude) {
      if (const auto l = LandmarkAtPartEnd(part)) clip.excluded_landmarks[Index(*l)] = true;
    }
  }
  return clip;
}

std::function<std::optional<GivenTrackSample>(TrackedPoint, int)> TrueTracks(
    const SyntheticClip& clip) {
  auto by_frame = std::make_shared<std::map<int, MotionFrame>>();
  for (const MotionFrame& f : clip.synth.truth.frames) (*by_frame)[f.frame] = f;
  return [by_frame](TrackedPoint point, int frame) -> std::optional<GivenTrackSample> {
    const auto it = by_frame->find(frame);
    if (it == by_frame->end()) return std::nullopt;
    return GivenTrackSample{AnchorPosition(point, it->second.joints),
                            AnchorAngle(point, it->second.joints)};
  };
}

VariantOutcome RunVariant(const SyntheticClip& clip,
                          const std::string& name,
                          const TrackOptions& options) {
  VariantOutcome outcome;
  outcome.name = name;
  const auto start = std::chrono::steady_clock::now();
  const fs::path keys_path = clip.dir / "keys.json";
  outcome.track =
      RunTrack(clip.dir / "video.mp4", ReadKeysFile(keys_path), keys_path.string(), options);
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.evaluation =
      Evaluate(outcome.track.motion, clip.synth.truth, clip.excluded_landmarks, name);
  return outcome;
}

void WriteOverlayStrip(const SyntheticClip& clip,
                       const VariantOutcome& outcome,
                       const std::vector<int>& frames,
                       int tile_height,
                       const fs::path& png) {
  VideoReader video(clip.dir / "video.mp4");
  std::vector<cv::Mat> tiles;
  cv::Mat frame;
  for (int f : frames) {
    if (f < outcome.track.trajectory.first_frame || f > outcome.track.trajectory.last_frame())
      continue;
    video.Read(f, &frame);
    const Keyframe* key = nullptr;
    for (const Keyframe& k : clip.synth.keys.keyframes) {
      if (k.frame == f) key = &k;
    }
    DrawModelOverlay(outcome.track.model,
                     outcome.track.trajectory.at(f),
                     outcome.track.camera,
                     clip.synth.keys.exclude,
                     key,
                     &frame);
    cv::putText(frame,
                "frame " + std::to_string(f),
                {8, 22},
                cv::FONT_HERSHEY_SIMPLEX,
                0.6,
                {255, 255, 255},
                2);
    cv::Mat tile;
    cv::resize(
        frame, tile, {frame.cols * tile_height / frame.rows, tile_height}, 0, 0, cv::INTER_AREA);
    tiles.push_back(tile);
  }
  VMOCAP_CHECK(!tiles.empty()) << "no frame of " << png << " inside the trajectory";
  cv::Mat strip;
  cv::hconcat(tiles, strip);
  WriteWithAtomicRename(png, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), strip))
      throw InputError(png.string(), "", "cannot be written as PNG");
  });
}

}  // namespace vmocap::cli
