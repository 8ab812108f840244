// vmocap points VIDEO --keys keys.json --out tracks.json [--points head,l_hand,...] [--overlay
// tracks.mp4] [--truth truth.json] [--tracker model|appearance]: template tracking of the head,
// hands and feet (issue 3, METHOD.md 3.1), by default checked against the refined body model.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "command.h"
#include "options_parse.h"
#include "stage_progress.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/core/output_files.h"
#include "vmocap/core/progress.h"
#include "vmocap/eval/track_accuracy.h"
#include "vmocap/export/track_overlay.h"
#include "vmocap/export/tracks_file.h"
#include "vmocap/pipeline/track_pipeline.h"
#include "vmocap/track/template_tracker.h"
#include "vmocap/video/video_io.h"

namespace vmocap::cli {
namespace {
namespace fs = std::filesystem;

struct PointsArguments {
  std::string video, keys, out, points, overlay, truth, refresh = "keyframe", tracker = "model",
                                                        mode = "planar";
  double fps = 0;
  int threads = kMaxTrackThreads;
};

std::vector<TrackedPoint> ParsePoints(const std::string& list) {
  std::vector<TrackedPoint> points;
  std::stringstream stream(list);
  std::string name;
  while (std::getline(stream, name, ',')) {
    const auto point = TrackedPointFromName(name);
    if (!point) {
      throw InputError(
          "--points", name, "unknown point (expected head, l_hand, r_hand, l_foot, r_foot)");
    }
    if (std::find(points.begin(), points.end(), *point) == points.end()) points.push_back(*point);
  }
  if (points.empty()) throw InputError("--points", "", "expected at least one point name");
  return points;
}

void RunPoints(const PointsArguments& args) {
  const MotionMode mode = ParseMotionMode(args.mode, "--mode");
  if (args.tracker == "appearance" && mode != MotionMode::kPlanar) {
    throw InputError("--mode",
                     args.mode,
                     "the appearance tracker has no body model whose motion --mode could choose "
                     "(expected --tracker model with --mode 3d)");
  }
  // Every output is checked before the work and staged: all of them appear, or none.
  const VideoSource source(args.video, args.fps);
  OutputFiles outputs(InputsOf(source, {args.keys, args.truth}));
  const fs::path out = outputs.Add(args.out, "--out");
  const fs::path overlay = args.overlay.empty() ? "" : outputs.Add(args.overlay, "--overlay");
  const KeysFile keys = ReadKeysFile(args.keys);
  const std::vector<TrackedPoint> points =
      args.points.empty() ? DefaultPoints(keys) : ParsePoints(args.points);
  if (points.empty()) {
    throw InputError(args.keys, "exclude", "excludes every tracked point's part; nothing to track");
  }
  for (TrackedPoint point : points) {
    if (std::find(keys.exclude.begin(), keys.exclude.end(), PartOf(point)) != keys.exclude.end()) {
      throw InputError(args.keys,
                       "exclude",
                       "excludes " + PartName(PartOf(point)) + ", which --points asks to track " +
                           "(expected the point left out of --points, or its part not excluded)");
    }
  }
  std::optional<MotionFile> truth;
  if (!args.truth.empty()) truth = ReadMotionFile(args.truth);  // read before the long work

  VideoReader video(source);
  TracksFile file;
  file.video = args.video;
  file.width = video.width();
  file.height = video.height();
  file.fps = video.fps();
  // The track job's options; the appearance tracker uses only its template tracker's.
  TrackOptions track_options;
  TemplateTrackerOptions& options = track_options.tracker;
  if (args.refresh == "keyframe") {
    options.refresh.policy = TemplateRefresh::kKeyframeOnly;
  } else if (args.refresh == "drift-check") {
    options.refresh.policy = TemplateRefresh::kUpdateWithDriftCheck;
  } else if (args.refresh == "every-frame") {
    options.refresh.policy = TemplateRefresh::kUpdateEveryFrame;
  } else {
    throw InputError("--refresh", args.refresh, "expected keyframe, drift-check or every-frame");
  }
  track_options.mode = mode;
  track_options.final_tracks = true;
  UseThreads(args.threads, &track_options);
  if (args.tracker == "appearance") {
    file.tracks = TrackPoints(video, keys, points, options, args.keys);
  } else if (args.tracker == "model") {
    StageProgress progress;
    TrackResult result = RunTrack(source, keys, args.keys, track_options, progress.Callback());
    progress.Finish();
    VMOCAP_CHECK(result.tracks.has_value());
    file.tracks = std::move(*result.tracks);
    // Keep the points asked for, in the order asked.
    std::vector<PointTrack> kept;
    for (TrackedPoint point : points) {
      const auto it = std::find_if(file.tracks.tracks.begin(),
                                   file.tracks.tracks.end(),
                                   [&](const PointTrack& t) { return t.point == point; });
      if (it == file.tracks.tracks.end()) {
        throw InputError(args.keys,
                         "keyframes[*].joints",
                         "no keyframe gives the landmarks of " + TrackedPointName(point) +
                             " (expected its anchor landmarks in at least one keyframe)");
      }
      kept.push_back(std::move(*it));
    }
    file.tracks.tracks = std::move(kept);
  } else {
    throw InputError("--tracker", args.tracker, "expected model or appearance");
  }
  WriteFileAtomically(out, TracksToJson(file));

  if (!overlay.empty()) {
    const PointTracks& tracks = file.tracks;
    VideoWriter writer(overlay, video.width(), video.height(), video.fps());
    ProgressReporter progress("points: overlay", tracks.num_frames());
    cv::Mat frame;
    for (int f = tracks.first_frame; f <= tracks.last_frame; ++f) {
      video.Read(f, &frame);
      DrawPointTracks(tracks, f, &frame);
      writer.Write(frame);
      progress.Update(f - tracks.first_frame + 1);
    }
    writer.Close();
  }
  outputs.Commit();
  if (truth) {
    const TrackAccuracy accuracy =
        EvaluateTracks(file.tracks, *truth, video.width(), video.height(), args.truth);
    std::fputs(FormatTrackAccuracy(accuracy).c_str(), stdout);
  }
}

void SetupPoints(CLI::App& app) {
  auto args = std::make_shared<PointsArguments>();
  CLI::App* command = app.add_subcommand(
      "points", "Track the head, hands and feet by template matching (writes tracks.json)");
  AddVideoInput(command, &args->video, &args->fps);
  command->add_option("--keys", args->keys, "Keyframes (keys.json)")->required();
  command->add_option("--out", args->out, "Output tracks.json")->required();
  command->add_option("--points",
                      args->points,
                      "Comma-separated points (head,l_hand,r_hand,l_foot,r_foot); default: all the "
                      "keys do not exclude");
  command->add_option("--overlay", args->overlay, "Also write the tracks drawn on the video (mp4)");
  command->add_option(
      "--truth", args->truth, "truth.json of a synthetic clip: print tracking accuracy against it");
  command->add_option(
      "--refresh",
      args->refresh,
      "Template refresh policy: keyframe, drift-check or every-frame (default keyframe)");
  command->add_option("--tracker",
                      args->tracker,
                      "model (default): fit the body model to the keyframes, track, refine, then "
                      "match again along the refined model, lost where it says other parts cover "
                      "the point; appearance: the template tracker alone (faster, no model)");
  command->add_option("--mode",
                      args->mode,
                      "model tracker: the body model's motion, planar (default, the paper's) or "
                      "3d, as `vmocap track --mode`");
  // Planar stays the default here too: 3D tracks were no better (docs/experiments/pipeline.md#P11).
  AddThreadsOption(command, &args->threads, kMaxTrackThreads);
  command->callback([args] { RunPoints(*args); });
}

}  // namespace

VMOCAP_REGISTER_COMMAND(points, SetupPoints);

}  // namespace vmocap::cli
