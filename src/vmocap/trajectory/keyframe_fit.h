// Fitting the body model to the user's keyframes (keys.json): shared lengths, one pose per
// keyframe.
//
// METHOD.md "drift correction with keyframes". The segment lengths are shared by all keyframes
// (least squares where keyframes disagree); each keyframe gets its own pose and facing.
//
// Planar (MotionMode::kPlanar, the paper's configuration): the figure moves in a plane parallel to
// the image. Every part rotates about the optical axis; the body as a whole faces one of four
// directions (Facing), chosen per keyframe from the landmarks (left/right order, which way the
// toes, knees and elbows point). A three-quarter view is fitted as the nearest of the four facings.
//
// 3D (MotionMode::k3d): every part turns about all three axes within joint limits (knees and
// elbows bend one way, the head turns at most ~90 degrees), and the person's proportions are held
// by an anthropometric prior: each length a plausible proportion of the height, hard ranges for the
// widths, so that what a view cannot see (the hip width of a side view) stays human. Where the
// landmarks leave a segment's depth open (a forearm toward or away from the camera), the fit tries
// both and keeps the more plausible (joint limits, the pose's plausibility, continuity with the
// neighbouring keyframes), unless the keyframe's `depth` hint (keys.json) names the side. Lengths a
// keyframe shows in the image plane are kept at least as long as it shows them, and no longer than
// the least foreshortened keyframe needs (docs/experiments/keyframes.md#K10, #K11).
//
// Scale and depth are ambiguous in a single view: the fit scales the person and every depth so that
// the standing height is KeyframeFitOptions::nominal_height_m (the image is unchanged by that
// scaling).
//
// Units and frames: pixels (x right, y down, as keys.json), metres, radians; poses are in the
// camera frame (core/camera.h: x right, y down, z forward along the optical axis).
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/motion_files.h"

namespace vmocap {

// Which way the body faces in a keyframe: the rotation of the body frame about the camera's
// vertical axis before the in-plane rotations.
enum class Facing : int {
  kCamera = 0,  // the subject faces the camera (its left on the image right)
  kAway,        // the subject's back is to the camera
  kImageLeft,   // side view, the subject faces -x (walks right to left; its left side is nearer)
  kImageRight,  // side view, the subject faces +x
};

// Returns "camera", "away", "image_left" or "image_right".
const char* FacingName(Facing facing);
// Returns camera_from_body of a body facing `facing` (a rotation about the camera's y axis).
Eigen::Matrix3d FacingRotation(Facing facing);

// Whether motion is restricted to the image plane (the paper's configuration) or general 3D.
enum class MotionMode { kPlanar, k3d };

// Options of FitKeyframes.
struct KeyframeFitOptions {
  // The paper's planar fit, or the 3D fit (header comment). The pipeline sets it from --mode.
  MotionMode mode = MotionMode::kPlanar;
  // The fitted person's standing height, metres (--height): fixes the scale/depth ambiguity of one
  // view.
  double nominal_height_m = 1.7;
  // Levenberg-Marquardt iterations per Ceres solve (>= 0): a cap; a solve also stops at its 1e-14
  // tolerances (SolverOptions in keyframe_costs.cc).
  int max_iterations = 200;
  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// One fitted keyframe.
struct FittedKeyframe {
  int frame = 0;
  BodyPose pose;  // camera frame, metres, of the person KeyframeFit::dimensions describes
  Facing facing = Facing::kCamera;
  std::array<bool, kNumLandmarks> measured{};        // given in keys.json and its part not excluded
  std::array<Eigen::Vector2d, kNumLandmarks> pixel;  // all 20 landmarks of the fitted model, pixels
  double rms_px = 0;  // RMS reprojection error over measured landmarks
  // 3D fit: which way each part's segment points in depth (as DepthHint says: joint to end; the
  // trunk's left side), where it leaves the image plane by more than kDepthShownRad; nullopt where
  // it does not, and in the planar fit.
  std::array<std::optional<DepthHint>, kNumParts> depth;
  // 3D fit, where `depth` has a side the fit chose (not a hint): how much worse the keyframe's
  // cost (half the sum of squared residuals, pixels squared: the clicks, the joint limits and the
  // priors) is with that part alone on its other side, an upper bound from a trial solve before
  // the fit's last joint solve; nullopt where the other side was not tried (the part within 0.15
  // rad of the image plane, or excluded). And whether the side is a guess: untried, or
  // DepthSideIsAGuess.
  std::array<std::optional<double>, kNumParts> depth_margin;
  std::array<bool, kNumParts> depth_guess{};
};

// A segment within this angle of the image plane (radians) has no depth side worth showing.
inline constexpr double kDepthShownRad = 0.1;

// Whether a depth side whose other side costs only `margin_px2` more is a guess, at a keyframe
// fitted to `rms_px`: the margin is below twice the squared spread of the clicks (their RMS, at
// least a pixel), so the clicks favour the chosen side by no more than their own noise explains.
inline bool DepthSideIsAGuess(double margin_px2, double rms_px) {
  const double spread = rms_px > 1 ? rms_px : 1;
  return margin_px2 < 2 * spread * spread;
}

// The fit of all keyframes of one person.
struct KeyframeFit {
  BodyDimensions dimensions;              // shared by every keyframe, height = nominal_height_m
  std::vector<FittedKeyframe> keyframes;  // in keys.keyframes' order (sorted by frame)
  double rms_px = 0;                      // over all measured landmarks of all keyframes
};

// Returns which landmarks of `keyframe` are measured: placed by the user and not on a part in
// `exclude` (a landmark belongs to the part its model anchor is on, e.g. r_shoulder to
// r_upper_arm).
std::array<bool, kNumLandmarks> MeasuredLandmarks(const Keyframe& keyframe,
                                                  const std::vector<Part>& exclude);

// Fits the body model to every keyframe of `keys` seen by `camera` (VMOCAP_CHECK: a valid camera,
// options.Check()), in the image plane or in 3D (options.mode). A limb a keyframe shows none of
// (LimbSeen) takes its twin's pose there, mirrored (CopyToTwinLimb), also where another keyframe
// shows it (docs/experiments/keyframes.md#K8). Throws InputError naming `keys_path` and the
// keyframe when a keyframe has too few measured landmarks to fit (at least 3, two of them on the
// trunk - head_top, neck, chest, pelvis, shoulders, hips - and at least 2 px apart).
KeyframeFit FitKeyframes(const KeysFile& keys,
                         const PinholeCamera& camera,
                         const std::string& keys_path,
                         const KeyframeFitOptions& options = {});

}  // namespace vmocap
