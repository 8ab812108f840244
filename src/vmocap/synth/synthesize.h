// Synthetic clips with exact ground truth: a motion (built-in or BVH) rendered by a placed camera
// into DIR/video.mp4, with DIR/truth.json (per frame: the 20 landmarks in pixels and in the camera
// frame, their visibility from the z-buffer, the camera) and DIR/keys.json (first and last frame's
// visible landmarks).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/render/rasterizer.h"
#include "vmocap/synth/figure_renderer.h"

namespace vmocap {

// Limits of a synthetic clip (docs/FORMATS.md): the renderer and the encoder peak near
// 450 bytes a pixel (3.8 GB at 3840x2160), and truth.json takes about 5.4 kB a frame.
inline constexpr int kMaxSynthSidePx = 4096;
inline constexpr long kMaxSynthPixels = 3840L * 2160;
inline constexpr int kMaxSynthFrames = 36000;  // 20 minutes at 30 fps; truth.json about 195 MB

// Where the camera stands relative to the clip's mean facing direction.
enum class CameraView {
  kSide,          // on the subject's left, looking at its left side (forward shows as image left)
  kFront,         // in front, the subject faces the camera
  kThreeQuarter,  // front-left, 45 degrees between front and side
};

// Returns the view named "side", "front" or "three-quarter"; throws InputError (place "--camera").
CameraView ParseCameraView(std::string_view name);
// Returns the inclusive clip frame range "A:B" (0-based, A <= B); throws InputError (place
// "--frames").
std::pair<int, int> ParseFrameRange(std::string_view text);
// Returns the image size "WxH" (even, 32..kMaxSynthSidePx, at most kMaxSynthPixels); throws
// InputError (place "--size").
std::pair<int, int> ParseImageSize(std::string_view text);

// Returns the motion named by `spec`: "builtin:NAME" (see BuiltinMotion) or a BVH file path (needs
// the bvh module). Throws InputError for an unknown name or a bad file.
MotionClip LoadMotion(const std::string& spec);

// Returns the clip's frames `first`..`last` (inclusive) resampled to `fps` (poses interpolated
// between neighbouring frames). Throws InputError naming `source` when the range is outside the
// clip, fps is outside 1..1000 or the result would have more than kMaxSynthFrames frames.
MotionClip ResampleClip(
    const MotionClip& clip, int first, int last, double fps, const std::string& source);

// A camera placed in a clip's scene.
struct PlacedCamera {
  PinholeCamera camera;                 // intrinsics (60 degree HFOV) and image size
  Eigen::Isometry3d camera_from_scene;  // level camera (its x axis horizontal)
};

// Returns a level camera with the 60 degree default intrinsics for `width` x `height`, looking from
// `view` relative to the clip's mean facing direction, far enough that every pose of the clip (its
// landmarks padded by the body's half-width) fits inside the image with a margin of 6% on each
// side.
PlacedCamera PlaceCamera(const MotionClip& clip, CameraView view, int width, int height);

// Returns whether the synthetic keys.json gives `landmark` at a keyframe where its visibility is
// `visible`: visible landmarks, and the trunk landmarks (head_top, neck, chest, pelvis) always.
bool KeyedBySynth(Landmark landmark, bool visible);

// Options of SynthesizeClip.
struct SynthOptions {
  CameraView view = CameraView::kSide;
  std::optional<std::pair<int, int>> frames;  // inclusive clip frame range; all frames when unset
  double fps = 30.0;                          // output frame rate; the clip is resampled to it
  int width = 640, height = 480;              // output image size, pixels
  AppearanceOptions appearance;               // its camera_from_scene is set from the placed camera
  double visibility_tolerance_m = 0.03;       // see LandmarkVisibility
  std::string source = "motion";              // how the motion was named (for messages and files)
};

// What SynthesizeClip wrote.
struct SynthResult {
  MotionFile truth;
  KeysFile keys;
  PlacedCamera camera;
  MotionClip clip;  // the rendered poses (scene frame), one per video frame
};

// Where SynthesizeClip writes; the files name the video "video.mp4" whatever `video` is (a CLI
// writes staged temporaries, output_files.h).
struct SynthPaths {
  std::filesystem::path video, truth, keys;
  // Returns dir/video.mp4, dir/truth.json, dir/keys.json.
  static SynthPaths In(const std::filesystem::path& dir);
};

// Renders `clip` as options say and writes the video, truth.json and keys.json to `paths` (each
// atomically). Throws InputError for a bad range, fps or size, or an unwritable file.
SynthResult SynthesizeClip(const MotionClip& clip,
                           const SynthOptions& options,
                           const SynthPaths& paths);
// As above into SynthPaths::In(out_dir), creating out_dir.
SynthResult SynthesizeClip(const MotionClip& clip,
                           const SynthOptions& options,
                           const std::filesystem::path& out_dir);

}  // namespace vmocap
