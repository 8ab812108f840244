// The contract's JSON files (../shared/docs/CONTRACT.md): keys.json (keyframes the user places),
// result.json (measured motion) and truth.json (ground truth of a synthetic clip). Readers validate
// everything and throw InputError naming the file, the field and what was expected.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vmocap/core/camera.h"
#include "vmocap/core/landmarks.h"

namespace vmocap {

// Input limits (docs/FORMATS.md); larger inputs are bad input (InputError), refused before
// the work that would exceed them.
inline constexpr std::uintmax_t kMaxKeysFileBytes = 32u << 20;     // keys.json
inline constexpr std::uintmax_t kMaxMotionFileBytes = 256u << 20;  // result.json, truth.json
inline constexpr double kMaxIntrinsicPx = 1e6;   // |fx|, |fy|, |cx|, |cy|, keyframe coordinates
inline constexpr int kMaxImageSidePx = 1 << 20;  // result/truth width and height
// A keys.json focal length, per pixel of the video's longer side: 0.1 is a 157 degree field of
// view (below it the keyframe fit fails), 100 a 0.6 degree one.
inline constexpr double kMinFocalPerSide = 0.1, kMaxFocalPerSide = 100;

// Per-landmark 2D positions in pixels; nullopt where the landmark is not given.
using Landmarks2d = std::array<std::optional<Eigen::Vector2d>, kNumLandmarks>;
// Per-landmark 3D positions in the camera frame, metres.
using Landmarks3d = std::array<Eigen::Vector3d, kNumLandmarks>;

// Which way a part's segment points in depth (keys.json `depth`): its end (the child joint or the
// tip) nearer to or farther from the camera than its joint; for the waist and the chest, the
// subject's left side (l_hip, l_shoulder) nearer or farther than the right.
enum class DepthHint { kToward, kAway };

// One keyframe: the landmarks the user placed at a video frame.
struct Keyframe {
  int frame = 0;       // 0-based video frame index
  Landmarks2d joints;  // pixels; nullopt where not visible / not placed
  // keys.json `depth` [vmocap]: per part (by Part index), the user's depth hint, nullopt for none.
  std::array<std::optional<DepthHint>, kNumParts> depth;
};

// Returns "toward" or "away".
const char* DepthHintName(DepthHint hint);

// Intrinsics as keys.json and truth.json give them (image size comes from the video).
struct CameraIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels
};

// [vmocap] keys.json's optional "camera_tilt": the camera's pitch and roll relative to a level
// floor (world/ground.h, CameraTilt, gives the conventions), degrees.
struct CameraTiltDegrees {
  double pitch_deg = 0;  // the optical axis below the horizontal (positive: looking down)
  double roll_deg = 0;   // turned about the optical axis, clockwise as seen from behind the camera
};

// keys.json.
struct KeysFile {
  int version = 1;
  std::string video;                             // as written in the file (may be empty)
  std::optional<CameraIntrinsics> camera;        // nullopt: 60 degree default
  std::vector<Keyframe> keyframes;               // sorted by frame, frames unique, at least one
  std::vector<Part> exclude;                     // parts not measured
  std::optional<CameraTiltDegrees> camera_tilt;  // nullopt: estimated from the feet
};

// Returns the keys in `path`. Throws InputError: not JSON, unknown landmark or part, non-numeric or
// non-finite coordinate, negative or duplicate frame, no keyframes.
KeysFile ReadKeysFile(const std::filesystem::path& path);
// Returns the keys in JSON `text` read from `source` (named in errors), validated as ReadKeysFile
// does; with `allow_no_keyframes` an empty "keyframes" array is accepted (an editor's work in
// progress).
KeysFile KeysFromJson(const std::string& text,
                      const std::filesystem::path& source,
                      bool allow_no_keyframes = false);
// Returns keys.json text for `keys` (keyframes sorted).
std::string KeysToJson(const KeysFile& keys);
// Throws InputError (naming `path` and the keyframe) when a keyframe lies at or beyond
// `num_frames`.
void CheckKeyframesInVideo(const KeysFile& keys, int num_frames, const std::filesystem::path& path);
// Throws InputError (naming `path` and the field) when `keys` do not fit a video of `num_frames`
// frames of `width` x `height`: CheckKeyframesInVideo, a landmark more than one image size outside
// the image, a camera focal length outside kMin/kMaxFocalPerSide times the longer side, or the
// principal point more than one image size outside the image.
void CheckKeysForVideo(
    const KeysFile& keys, int num_frames, int width, int height, const std::filesystem::path& path);
// Returns the camera for a `width` x `height` video: the keys' intrinsics, or the 60 degree
// default.
PinholeCamera CameraFor(const KeysFile& keys, int width, int height);

// Returns a per-landmark mask with every landmark set.
inline std::array<bool, kNumLandmarks> AllLandmarks() {
  std::array<bool, kNumLandmarks> all;
  all.fill(true);
  return all;
}

// [vmocap] The foot points result.json's "contacts" names, in this order.
inline constexpr int kNumFootPoints = 4;
inline constexpr std::array<const char*, kNumFootPoints> kFootPointNames = {
    "l_heel", "l_toe", "r_heel", "r_toe"};
// Per foot point, in kFootPointNames' order: resting on the floor.
using FootContacts = std::array<bool, kNumFootPoints>;

// [vmocap] result.json's "camera_from_world": X_camera = rotation * X_world + translation (metres).
struct CameraFromWorld {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// [vmocap] result.json's "floor": the camera's tilt over the floor the world frame stands on
// (degrees; pitch positive looking down, roll positive clockwise as seen from behind the camera),
// how sure the resting feet make it (standard deviations, degrees; 0 when keys.json gave it) and
// the camera's height above the floor (metres).
struct FloorEstimate {
  double pitch_deg = 0, roll_deg = 0;
  double pitch_sd_deg = 0, roll_sd_deg = 0;
  double camera_height_m = 0;
  bool from_keys = false;  // keys.json's camera_tilt, not the feet
};

// One frame of measured (or true) motion.
struct MotionFrame {
  int frame = 0;
  std::array<Eigen::Vector2d, kNumLandmarks> joints;  // pixels; those in has_joint
  // Which landmarks `joints` gives: all 20 in result.json; a truth-layout file ("joints2d", e.g. a
  // learned detector's reference) may give fewer. Entries not set hold no value.
  std::array<bool, kNumLandmarks> has_joint = AllLandmarks();
  std::optional<Landmarks3d> joints3d;  // camera frame, metres; those in has_joint3d
  std::array<bool, kNumLandmarks> has_joint3d = AllLandmarks();
  // false where hidden: truth.json by the rendered figure, result.json by the fitted model
  std::optional<std::array<bool, kNumLandmarks>> visible;
  std::optional<double> residual;    // refinement residual (intensity units, 0-255 scale)
  std::optional<double> confidence;  // 0..1
  // [vmocap] per landmark, 0..1: how sure the tracked landmark is (all 20 or none)
  std::optional<std::array<double, kNumLandmarks>> landmark_confidence;
  // [vmocap] world frame (MotionFile::world_up), metres, floor at height 0; all 20 or none
  std::optional<Landmarks3d> joints3d_world;
  std::optional<FootContacts> contacts;  // [vmocap] per foot point: resting on the floor
  // [vmocap] per foot point (kFootPointNames' order), world frame, metres: where it touches the
  // floor in a contact (the heels are on the sole, not landmarks)
  std::optional<std::array<Eigen::Vector3d, kNumFootPoints>> feet_world;
};

// Below this landmark_confidence a limb landmark is unsure: the editor (web/js/geometry.js
// UNSURE_BELOW) and the overlay video draw the bone toward it amber (docs/experiments/
// initial-trajectory.md#I24: such limb joints are 1.4-4.3 times as far from the truth as the rest).
inline constexpr double kUnsureLandmarkBelow = 0.2;
// Whether `frame` is unsure of limb landmark `l`: false for the head and the trunk's middle (their
// confidence says little) and without landmark_confidence.
inline bool UnsureLandmark(const MotionFrame& frame, Landmark l) {
  return !OnMidline(l) && frame.landmark_confidence &&
         (*frame.landmark_confidence)[Index(l)] < kUnsureLandmarkBelow;
}

// [vmocap] result.json's "keyframe_depth": the depth side the 3D keyframe fit chose for each part
// at one keyframe (as keys.json's hints say it), nullopt where the segment lies within
// kDepthShownRad of the image plane (trajectory/keyframe_fit.h).
struct KeyframeDepth {
  int frame = 0;
  std::array<std::optional<DepthHint>, kNumParts> depth;
  // Where the fit chose the side (not a hint): how much its other side would cost more (pixels
  // squared; nullopt where it was not tried) and whether the side is a guess
  // (FittedKeyframe::depth_margin, depth_guess).
  std::array<std::optional<double>, kNumParts> margin;
  std::array<bool, kNumParts> unsure{};
};

// [vmocap] result.json's "keyframe_side_doubts": a keyframe's arms or legs that the detector, in
// the keyframe's own frame, labels the other way round (trajectory/detector_trajectory.h).
struct KeyframeSideDoubt {
  int frame = 0;
  bool legs = false;      // the knees, ankles and toes; else the elbows and wrists
  double keyed_px = 0;    // mean distance of the keyed landmarks from the detector's, as labelled
  double swapped_px = 0;  // the same from the detector's landmarks of the other side
};

// result.json or truth.json.
struct MotionFile {
  int version = 1;
  std::string video;
  int width = 0, height = 0;
  double fps = 30.0;
  std::optional<CameraIntrinsics> camera;  // truth.json carries it
  std::vector<MotionFrame> frames;
  // result.json `dimensions` [vmocap, CONTRACT.md's addition]: the fitted lengths by name, metres;
  // written when not empty, not read.
  std::vector<std::pair<std::string, double>> dimensions;
  std::optional<std::string> world_up;  // [vmocap] "z" or "y": joints3d_world's up axis
  std::optional<CameraFromWorld> camera_from_world;  // [vmocap] the camera in the world frame
  std::optional<FloorEstimate> floor;  // [vmocap] the floor's tilt; written when set, not read
  // [vmocap] --mode 3d: the fit's depth sides per keyframe, in frame order; written when not empty,
  // not read.
  std::vector<KeyframeDepth> keyframe_depth;
  // [vmocap] detector trajectories: the keyframes' doubtful sides, in frame order (arms before
  // legs); written when not empty, not read.
  std::vector<KeyframeSideDoubt> keyframe_side_doubts;
};

// Returns the motion in `path`. 2D: "joints" (all 20 landmarks required) or, in the truth layout,
// "joints2d" (any subset). 3D: "joints3d" or, in rendered clips' truth, "joints3d_cam" (camera
// frame; any subset). Throws InputError.
MotionFile ReadMotionFile(const std::filesystem::path& path);
// Returns the motion in JSON `text` read from `path` (named in errors), as ReadMotionFile.
MotionFile MotionFromJson(const std::string& text, const std::filesystem::path& path);
// Returns result.json text; with `as_truth`, also writes "joints2d" (truth.json layout).
std::string MotionToJson(const MotionFile& motion, bool as_truth = false);

}  // namespace vmocap
