// The synthetic-clip experiments shared by `vmocap demo` and `vmocap bench paper` (experiment.h).
#include "experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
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

MeasuredClip Measured(const SyntheticClip& clip, const std::string& name) {
  MeasuredClip measured;
  measured.name = name;
  measured.video = clip.dir / "video.mp4";
  measured.keys_path = clip.dir / "keys.json";
  measured.keys = clip.synth.keys;
  measured.truth = clip.synth.truth;
  measured.excluded_landmarks = clip.excluded_landmarks;
  return measured;
}

std::function<std::optional<GivenTrackSample>(TrackedPoint, int)> TrueTracks(
    const MeasuredClip& clip) {
  auto by_frame = std::make_shared<std::map<int, MotionFrame>>();
  for (const MotionFrame& f : clip.truth.frames) (*by_frame)[f.frame] = f;
  return [by_frame](TrackedPoint point, int frame) -> std::optional<GivenTrackSample> {
    const auto it = by_frame->find(frame);
    if (it == by_frame->end()) return std::nullopt;
    return GivenTrackSample{AnchorPosition(point, it->second.joints),
                            AnchorAngle(point, it->second.joints)};
  };
}

VariantOutcome RunVariant(const MeasuredClip& clip,
                          const std::string& name,
                          const TrackOptions& options) {
  VariantOutcome outcome;
  outcome.name = name;
  const auto start = std::chrono::steady_clock::now();
  outcome.track = RunTrack(clip.video, clip.keys, clip.keys_path.string(), options);
  outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.evaluation = Evaluate(
      outcome.track.motion, clip.truth, clip.excluded_landmarks, clip.name, clip.skip_frames);
  return outcome;
}

namespace {

// The truth's frame `frame`, or nullptr.
const MotionFrame* FrameOf(const MotionFile& motion, int frame) {
  for (const MotionFrame& f : motion.frames)
    if (f.frame == frame) return &f;
  return nullptr;
}

// The square around `frame`'s result and truth landmarks, a quarter larger, inside `size`.
cv::Rect BodyBox(const MotionFrame* result, const MotionFrame* truth, cv::Size size) {
  double x0 = size.width, y0 = size.height, x1 = 0, y1 = 0;
  for (const MotionFrame* f : {result, truth}) {
    if (!f) continue;
    for (int i = 0; i < kNumLandmarks; ++i) {
      if (!f->has_joint[i]) continue;
      x0 = std::min(x0, f->joints[i].x());
      y0 = std::min(y0, f->joints[i].y());
      x1 = std::max(x1, f->joints[i].x());
      y1 = std::max(y1, f->joints[i].y());
    }
  }
  if (x1 <= x0 || y1 <= y0) return {0, 0, size.width, size.height};
  const double side =
      std::min<double>(std::max(x1 - x0, y1 - y0) * 1.25, std::min(size.width, size.height));
  const double cx = std::clamp((x0 + x1) / 2, side / 2, size.width - side / 2);
  const double cy = std::clamp((y0 + y1) / 2, side / 2, size.height - side / 2);
  return cv::Rect(cv::Point(static_cast<int>(cx - side / 2), static_cast<int>(cy - side / 2)),
                  cv::Size(static_cast<int>(side), static_cast<int>(side))) &
         cv::Rect(0, 0, size.width, size.height);
}

}  // namespace

void WriteOverlayStrip(const MeasuredClip& clip,
                       const VariantOutcome& outcome,
                       const std::vector<int>& frames,
                       int tile_height,
                       const fs::path& png,
                       bool close_up) {
  VideoReader video(clip.video);
  std::vector<cv::Mat> tiles;
  cv::Mat frame;
  for (int f : frames) {
    if (f < outcome.track.trajectory.first_frame || f > outcome.track.trajectory.last_frame())
      continue;
    video.Read(f, &frame);
    const Keyframe* key = nullptr;
    for (const Keyframe& k : clip.keys.keyframes) {
      if (k.frame == f) key = &k;
    }
    DrawModelOverlay(outcome.track.model,
                     outcome.track.trajectory.at(f),
                     outcome.track.camera,
                     clip.keys.exclude,
                     key,
                     &frame);
    cv::Mat shown = frame;
    if (close_up) {
      const MotionFrame* truth = FrameOf(clip.truth, f);
      if (truth) {
        for (int i = 0; i < kNumLandmarks; ++i) {
          if (!truth->has_joint[i] || clip.excluded_landmarks[i]) continue;
          const cv::Point p(static_cast<int>(std::lround(truth->joints[i].x())),
                            static_cast<int>(std::lround(truth->joints[i].y())));
          cv::circle(frame, p, 4, {0, 0, 0}, -1, cv::LINE_AA);
          cv::circle(frame, p, 3, {255, 255, 255}, -1, cv::LINE_AA);
        }
      }
      shown = frame(BodyBox(FrameOf(outcome.track.motion, f), truth, frame.size())).clone();
    }
    cv::Mat tile;
    cv::resize(
        shown, tile, {shown.cols * tile_height / shown.rows, tile_height}, 0, 0, cv::INTER_AREA);
    cv::putText(tile,
                "frame " + std::to_string(f),
                {8, 22},
                cv::FONT_HERSHEY_SIMPLEX,
                0.6,
                {255, 255, 255},
                2);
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
