// Synthetic clips with exact ground truth: resampling, camera placement, rendering (synthesize.h).
#include "vmocap/synth/synthesize.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>

#include "vmocap/bvh/bvh_import.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/progress.h"
#include "vmocap/synth/builtin_motions.h"
#include "vmocap/video/video_io.h"

namespace vmocap {
namespace {

constexpr char kCommandLine[] = "command line";
constexpr double kFrameMargin = 0.06;  // fraction of the image kept free on each side
constexpr double kBodyPadM = 0.12;     // landmarks are padded by about the body's half-width
constexpr double kMinDistanceM = 1.5;  // the camera stays at least this far from every landmark

std::optional<int> ParseInt(std::string_view text) {
  int value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) return std::nullopt;
  return value;
}

// Returns the horizontal unit vector of the mean of `axis_in_waist` over the clip's waist
// rotations.
Eigen::Vector3d MeanHorizontal(const MotionClip& clip, const Eigen::Vector3d& axis_in_waist) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const BodyPose& pose : clip.poses) {
    Eigen::Vector3d v = pose.rotation[Index(Part::kWaist)] * axis_in_waist;
    v.y() = 0;
    if (v.norm() > 1e-9) sum += v.normalized();
  }
  VMOCAP_CHECK(sum.norm() > 1e-9) << "the clip has no horizontal facing direction";
  return sum.normalized();
}

}  // namespace

CameraView ParseCameraView(std::string_view name) {
  if (name == "side") return CameraView::kSide;
  if (name == "front") return CameraView::kFront;
  if (name == "three-quarter") return CameraView::kThreeQuarter;
  throw InputError(kCommandLine,
                   "--camera",
                   "got '" + std::string(name) + "', expected side, front or three-quarter");
}

std::pair<int, int> ParseFrameRange(std::string_view text) {
  const size_t colon = text.find(':');
  const std::optional<int> a =
      colon == std::string_view::npos ? std::nullopt : ParseInt(text.substr(0, colon));
  const std::optional<int> b =
      colon == std::string_view::npos ? std::nullopt : ParseInt(text.substr(colon + 1));
  if (!a || !b || *a < 0 || *b < *a) {
    throw InputError(kCommandLine,
                     "--frames",
                     "got '" + std::string(text) +
                         "', expected A:B with 0 <= A <= B (0-based clip frames, inclusive)");
  }
  return {*a, *b};
}

std::pair<int, int> ParseImageSize(std::string_view text) {
  const size_t x = text.find('x');
  const std::optional<int> w =
      x == std::string_view::npos ? std::nullopt : ParseInt(text.substr(0, x));
  const std::optional<int> h =
      x == std::string_view::npos ? std::nullopt : ParseInt(text.substr(x + 1));
  auto ok = [](const std::optional<int>& v) {
    return v && *v >= 32 && *v <= kMaxSynthSidePx && *v % 2 == 0;
  };
  if (!ok(w) || !ok(h) || static_cast<long>(*w) * *h > kMaxSynthPixels) {
    throw InputError(kCommandLine,
                     "--size",
                     "got '" + std::string(text).substr(0, 40) +
                         "', expected WxH with even W and H in 32.." +
                         std::to_string(kMaxSynthSidePx) +
                         " and W*H at most 3840*2160 (the memory "
                         "limit; docs/FORMATS.md)");
  }
  return {*w, *h};
}

MotionClip LoadMotion(const std::string& spec) {
  const std::string prefix = "builtin:";
  if (spec.rfind(prefix, 0) == 0)
    return BuiltinMotion(std::string_view(spec).substr(prefix.size()));
  return ImportBvh(spec);
}

MotionClip ResampleClip(
    const MotionClip& clip, int first, int last, double fps, const std::string& source) {
  const int n = static_cast<int>(clip.poses.size());
  if (n == 0) throw InputError(source, "motion", "the motion has no frames");
  if (first < 0 || last >= n || first > last) {
    throw InputError(source,
                     "--frames",
                     "range " + std::to_string(first) + ":" + std::to_string(last) +
                         " is outside the clip's frames 0:" + std::to_string(n - 1));
  }
  if (!(fps >= 1 && fps <= 1000))
    throw InputError(kCommandLine, "--fps", "expected a frame rate in 1..1000");
  VMOCAP_CHECK(clip.fps > 0) << clip.fps;
  MotionClip out;
  out.dimensions = clip.dimensions;
  out.fps = fps;
  const double duration_s = (last - first) / clip.fps;
  // Bounded before anything is allocated (a BVH's Frame Time may be hours).
  const double frames = std::floor(duration_s * fps + 1e-9) + 1;
  if (!(frames <= kMaxSynthFrames)) {
    char shown[32];
    std::snprintf(shown, sizeof(shown), "%.6g", frames);
    throw InputError(source,
                     "--frames/--fps",
                     std::string("the clip would have ") + shown + " frames at " +
                         std::to_string(fps) + " fps, more than the limit of " +
                         std::to_string(kMaxSynthFrames) + " (docs/FORMATS.md)");
  }
  const int count = static_cast<int>(frames);
  for (int i = 0; i < count; ++i) {
    const double source_frame = std::min<double>(first + i * clip.fps / fps, last);
    const int below = static_cast<int>(std::floor(source_frame));
    const int above = std::min(below + 1, last);
    out.poses.push_back(
        InterpolatePoses(clip.poses[below], clip.poses[above], source_frame - below));
  }
  return out;
}

PlacedCamera PlaceCamera(const MotionClip& clip, CameraView view, int width, int height) {
  VMOCAP_CHECK(!clip.poses.empty()) << "empty clip";
  const Eigen::Vector3d down = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d facing = MeanHorizontal(clip, -Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d left = down.cross(-facing);  // body frame: x = y cross z, z = -facing
  Eigen::Vector3d toward_camera = left;
  switch (view) {
    case CameraView::kSide:
      toward_camera = left;
      break;
    case CameraView::kFront:
      toward_camera = facing;
      break;
    case CameraView::kThreeQuarter:
      toward_camera = (facing + left).normalized();
      break;
  }
  Eigen::Matrix3d camera_from_scene_rotation;
  const Eigen::Vector3d z_axis = -toward_camera;
  camera_from_scene_rotation.row(0) = down.cross(z_axis).transpose();
  camera_from_scene_rotation.row(1) = down.transpose();
  camera_from_scene_rotation.row(2) = z_axis.transpose();

  PlacedCamera placed;
  placed.camera = PinholeCamera::Default(width, height);
  const BodyModel model(clip.dimensions);
  BodyKinematics k;
  std::vector<Eigen::Vector3d> points;  // landmarks in camera-aligned axes, scene origin
  for (const BodyPose& pose : clip.poses) {
    ForwardKinematics(model, pose, &k);
    for (const Eigen::Vector3d& p : LandmarkPositions(model, k))
      points.push_back(camera_from_scene_rotation * p);
  }
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3d mid = 0.5 * (lo + hi);
  const PinholeCamera& c = placed.camera;
  const double tan_x = ((width - 1) / 2.0 - kFrameMargin * width) / c.fx;
  const double tan_y = ((height - 1) / 2.0 - kFrameMargin * height) / c.fy;
  double camera_z = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : points) {
    const double need = std::max({(std::abs(p.x() - mid.x()) + kBodyPadM) / tan_x,
                                  (std::abs(p.y() - mid.y()) + kBodyPadM) / tan_y,
                                  kMinDistanceM});
    camera_z = std::min(camera_z, p.z() - need);
  }
  placed.camera_from_scene = Eigen::Isometry3d::Identity();
  placed.camera_from_scene.linear() = camera_from_scene_rotation;
  placed.camera_from_scene.translation() = -Eigen::Vector3d(mid.x(), mid.y(), camera_z);
  return placed;
}

bool KeyedBySynth(Landmark landmark, bool visible) {
  // A user keying a frame places the trunk line (crown, neck, chest, pelvis) even where an arm
  // covers it; limb landmarks hidden behind the body are left out, as the paper left out the hidden
  // arm.
  return visible || Index(landmark) <= Index(Landmark::kPelvis);
}

SynthPaths SynthPaths::In(const std::filesystem::path& dir) {
  return {dir / "video.mp4", dir / "truth.json", dir / "keys.json"};
}

SynthResult SynthesizeClip(const MotionClip& clip,
                           const SynthOptions& options,
                           const std::filesystem::path& out_dir) {
  std::error_code error;
  std::filesystem::create_directories(out_dir, error);
  if (error || !std::filesystem::is_directory(out_dir)) {
    throw InputError(
        out_dir.string(), "--out", "cannot create the output folder: " + error.message());
  }
  return SynthesizeClip(clip, options, SynthPaths::In(out_dir));
}

SynthResult SynthesizeClip(const MotionClip& clip,
                           const SynthOptions& options,
                           const SynthPaths& paths) {
  const int n = static_cast<int>(clip.poses.size());
  const auto [first, last] = options.frames.value_or(std::pair<int, int>(0, std::max(n - 1, 0)));
  SynthResult result;
  result.clip = ResampleClip(clip, first, last, options.fps, options.source);
  if (options.width < 32 || options.height < 32 || options.width % 2 || options.height % 2) {
    throw InputError(kCommandLine, "--size", "expected even width and height of at least 32");
  }
  result.camera = PlaceCamera(result.clip, options.view, options.width, options.height);
  const PinholeCamera& camera = result.camera.camera;
  const BodyModel model(clip.dimensions);

  std::vector<BodyPose> poses_camera;
  double farthest_z = 0;
  BodyKinematics k;
  for (const BodyPose& pose : result.clip.poses) {
    poses_camera.push_back(TransformPose(result.camera.camera_from_scene, pose));
    ForwardKinematics(model, poses_camera.back(), &k);
    for (const Eigen::Vector3d& p : LandmarkPositions(model, k))
      farthest_z = std::max(farthest_z, p.z());
  }
  AppearanceOptions appearance = options.appearance;
  appearance.camera_from_scene = result.camera.camera_from_scene;
  appearance.wall_depth_m = farthest_z + 2.5;

  const CameraIntrinsics intrinsics{camera.fx, camera.fy, camera.cx, camera.cy};
  MotionFile& truth = result.truth;
  truth.video = "video.mp4";
  truth.width = camera.width;
  truth.height = camera.height;
  truth.fps = options.fps;
  truth.camera = intrinsics;

  FigureRenderer renderer(camera, appearance);
  VideoWriter writer(paths.video, camera.width, camera.height, options.fps);
  Rasterizer rasterizer;
  PartRaster raster;
  cv::Mat frame;
  ProgressReporter progress("synth", static_cast<int>(poses_camera.size()));
  for (int i = 0; i < static_cast<int>(poses_camera.size()); ++i) {
    renderer.Render(model, poses_camera[i], &frame);
    writer.Write(frame);
    ForwardKinematics(model, poses_camera[i], &k);
    rasterizer.Render(model, k, camera, &raster);
    MotionFrame f;
    f.frame = i;
    const Landmarks3d landmarks = LandmarkPositions(model, k);
    for (int l = 0; l < kNumLandmarks; ++l) f.joints[l] = camera.Project(landmarks[l]);
    f.joints3d = landmarks;
    f.visible = LandmarkVisibility(model, k, camera, raster, options.visibility_tolerance_m);
    truth.frames.push_back(f);
    progress.Update(i + 1);
  }
  writer.Close();

  KeysFile& keys = result.keys;
  keys.video = "video.mp4";
  keys.camera = intrinsics;
  for (int index : {0, static_cast<int>(truth.frames.size()) - 1}) {
    if (!keys.keyframes.empty() && keys.keyframes.back().frame == index) continue;
    const MotionFrame& f = truth.frames[index];
    Keyframe key;
    key.frame = f.frame;
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (KeyedBySynth(LandmarkAt(l), (*f.visible)[l])) key.joints[l] = f.joints[l];
    }
    keys.keyframes.push_back(key);
  }
  WriteFileAtomically(paths.truth, MotionToJson(truth, /*as_truth=*/true));
  WriteFileAtomically(paths.keys, KeysToJson(keys));
  return result;
}

}  // namespace vmocap
