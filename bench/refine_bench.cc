// Speed of the spatio-temporal gradient refinement (one thread, 640x480, planar mode): per frame,
// build the target's pyramid and run one GradientTracker step from the previous frame (appearance
// refreshed every frame, re-aligned against the clip's first frame as the anchor, as
// RefineTrajectory does). The clip is a synthetic textured body swinging its limbs while it moves
// ~2 px per frame; items_per_second is frames per second, and the counters split the time per
// frame. Argument 0: the default options; 1: with the limb angle search (vmocap track
// --limb-search).
//
// BM_RefineInterval640x480Planar: RefineTrajectory over the same clip, written to a video, from a
// linear initial trajectory between its first and last frames (keyframes): decoding, both passes
// and their blend. BM_TrackPointsInterval640x480: TrackPoints of the head, hands and feet over it,
// keyed at its first and last frames. Argument 0: the forward and backward passes one after the
// other; 1: on two threads (the default).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "vmocap/image/pyramid.h"
#include "vmocap/refine/gradient_tracker.h"
#include "vmocap/refine/refine_trajectory.h"
#include "vmocap/refine/testing/textured_body.h"
#include "vmocap/track/template_tracker.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

constexpr int kFrames = 24;

BodyPose SwingPose(double t) {
  auto rot_z = [](double a) {
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
  };
  BodyPose pose;
  pose.root_position = Eigen::Vector3d(-0.3 + 0.011 * t, 0.01 * std::sin(0.4 * t), 3.0);
  pose.rotation[Index(Part::kLUpperArm)] = rot_z(-0.4 + 0.25 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kRUpperArm)] = rot_z(0.4 - 0.25 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kLForearm)] = rot_z(-0.3 - 0.2 * std::sin(0.25 * t));
  pose.rotation[Index(Part::kRForearm)] = rot_z(0.3 + 0.2 * std::sin(0.25 * t));
  pose.rotation[Index(Part::kLThigh)] = rot_z(-0.1 + 0.15 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kRThigh)] = rot_z(0.1 - 0.15 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kLShin)] = rot_z(0.1 + 0.1 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kRShin)] = rot_z(-0.1 - 0.1 * std::sin(0.3 * t));
  pose.rotation[Index(Part::kHead)] = rot_z(0.05 * std::sin(0.2 * t));
  return pose;
}

struct Clip {
  BodyModel model{BodyDimensions::ForHeight(1.7)};
  PinholeCamera camera = PinholeCamera::Default(640, 480);
  std::vector<BodyPose> poses;
  std::vector<cv::Mat> frames;  // CV_8U gray
};

const Clip& TheClip() {
  static const Clip clip = [] {
    Clip c;
    for (int i = 0; i < kFrames; ++i) {
      c.poses.push_back(SwingPose(i));
      c.frames.push_back(testing::RenderTexturedBody(c.model, c.poses.back(), c.camera, 2));
    }
    return c;
  }();
  return clip;
}

void BM_RefineFrame640x480Planar(benchmark::State& state) {
  const Clip& clip = TheClip();
  RefineOptions options;
  if (state.range(0) == 1)
    options.limb_search.range_deg = kLimbSearchDeg;  // /1: with the limb search
  GradientTracker tracker(clip.model, clip.camera, DofMask::Planar(), options);
  ImagePyramid reference, target, anchor;
  reference.Build(clip.frames[0], options.pyramid.levels);
  tracker.SetReference(reference, clip.poses[0]);
  anchor.Build(clip.frames[0], options.pyramid.levels);  // the pass's keyframe, as RefineTrajectory
  tracker.SetAnchor(anchor, clip.poses[0]);
  int i = 0, frames = 0;
  BodyPose pose = clip.poses[0];
  double error_px = 0;
  *tracker.mutable_times() = TrackerTimes();
  for (auto _ : state) {
    const int next = i + 1;
    const double start = ThreadCpuSeconds();
    target.Build(clip.frames[next], options.pyramid.levels);
    tracker.mutable_times()->pyramid_s += ThreadCpuSeconds() - start;
    // Predicted by the true motion's first half only: the solver has to find the rest.
    BodyPose prior = InterpolatePoses(clip.poses[i], clip.poses[next], 0.5);
    tracker.Track(target, prior, &pose);
    BodyKinematics a, b;
    ForwardKinematics(clip.model, pose, &a);
    ForwardKinematics(clip.model, clip.poses[next], &b);
    const Landmarks3d la = LandmarkPositions(clip.model, a), lb = LandmarkPositions(clip.model, b);
    for (int l = 0; l < kNumLandmarks; ++l) {
      error_px += (clip.camera.Project(la[l]) - clip.camera.Project(lb[l])).norm() / kNumLandmarks;
    }
    std::swap(reference, target);
    tracker.SetReference(reference, pose);
    ++frames;
    i = next;
    if (i == kFrames - 1) {  // restart the clip from the truth
      i = 0;
      pose = clip.poses[0];
      reference.Build(clip.frames[0], options.pyramid.levels);
      tracker.SetReference(reference, pose);
    }
  }
  const TrackerTimes& t = tracker.times();
  state.SetItemsProcessed(frames);
  state.counters["pyramid_ms"] = 1e3 * t.pyramid_s / frames;
  state.counters["rasterise_ms"] = 1e3 * t.rasterise_s / frames;
  state.counters["accumulate_ms"] = 1e3 * t.accumulate_s / frames;
  state.counters["solve_ms"] = 1e3 * t.solve_s / frames;
  state.counters["limb_search_ms"] = 1e3 * t.limb_search_s / frames;
  state.counters["err_px"] = error_px / frames;
}
BENCHMARK(BM_RefineFrame640x480Planar)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The clip as a video file (written once, removed at exit).
const std::filesystem::path& TheClipVideo() {
  static const struct Video {
    std::filesystem::path path = std::filesystem::temp_directory_path() /
                                 ("vmocap_refine_bench_" + std::to_string(::getpid()) + ".mp4");
    Video() {
      const Clip& clip = TheClip();
      VideoWriter writer(path, clip.camera.width, clip.camera.height, 30.0);
      for (const cv::Mat& gray : clip.frames) {
        cv::Mat bgr;
        cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
        writer.Write(bgr);
      }
      writer.Close();
    }
    ~Video() { std::filesystem::remove(path); }
  } video;
  return video.path;
}

void BM_RefineInterval640x480Planar(benchmark::State& state) {
  const Clip& clip = TheClip();
  const std::filesystem::path& path = TheClipVideo();
  RefineOptions options;
  options.parallel_passes = state.range(0) == 1;
  Trajectory initial;
  initial.first_frame = 0;
  for (int i = 0; i < kFrames; ++i) {
    initial.poses.push_back(
        InterpolatePoses(clip.poses.front(), clip.poses.back(), i / (kFrames - 1.0)));
  }
  double residual = 0;
  for (auto _ : state) {
    VideoReader video(path);
    const RefinedTrajectory refined = RefineTrajectory(
        video, clip.model, clip.camera, DofMask::Planar(), initial, {0, kFrames - 1}, options);
    residual = refined.mean_residual;
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["mean_residual"] = residual;
}
BENCHMARK(BM_RefineInterval640x480Planar)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

void BM_TrackPointsInterval640x480(benchmark::State& state) {
  const Clip& clip = TheClip();
  const std::filesystem::path& path = TheClipVideo();
  KeysFile keys;
  for (int f : {0, kFrames - 1}) {
    BodyKinematics k;
    ForwardKinematics(clip.model, clip.poses[f], &k);
    const Landmarks3d landmarks = LandmarkPositions(clip.model, k);
    Keyframe key;
    key.frame = f;
    for (int l = 0; l < kNumLandmarks; ++l) key.joints[l] = clip.camera.Project(landmarks[l]);
    keys.keyframes.push_back(key);
  }
  const std::vector<TrackedPoint> points = DefaultPoints(keys);
  TemplateTrackerOptions options;
  options.parallel_passes = state.range(0) == 1;
  int tracked = 0;
  for (auto _ : state) {
    VideoReader video(path);
    const PointTracks tracks = TrackPoints(video, keys, points, options);
    tracked = 0;
    for (const PointTrack& t : tracks.tracks)
      tracked += std::count(t.state.begin(), t.state.end(), TrackState::kTracked);
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["tracked"] = tracked;  // point-frames tracked (the same for both arguments)
}
BENCHMARK(BM_TrackPointsInterval640x480)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

}  // namespace
}  // namespace vmocap
