// Keyframe fitting (issue 4, METHOD.md "drift correction with keyframes"): fits the body model to
// the 2D landmarks the user placed in keyframes (keys.json). The segment lengths are shared by all
// keyframes (least squares where keyframes disagree); each keyframe gets its own pose.
//
// Configuration (the paper's): the figure moves in a plane parallel to the image. Every part
// rotates about the optical axis; the body as a whole faces one of four directions (towards the
// camera, away from it, image left or image right), chosen per keyframe from the landmarks
// (left/right order, which way the toes, knees and elbows point). Scale and depth are ambiguous in
// a single view: the fit solves lengths and per-keyframe depth together, then scales the person and
// the depths so that the standing height is `nominal_height_m` (the image is unchanged by that
// scaling). Keyframes are fitted in this planar configuration in 3D mode too: 2D landmarks alone do
// not determine out-of-plane rotations (3D mode changes the IK between keyframes and the
// refinement). A three-quarter view is fitted as the nearest of the four facings, not as a
// continuous turn.
#pragma once

#include <array>
#include <limits>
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

// Options of FitKeyframes.
struct KeyframeFitOptions {
  double nominal_height_m =
      1.7;  // the fitted person's standing height (fixes the scale/depth ambiguity)
  int max_iterations = 200;  // Levenberg-Marquardt iterations per solve
  // After the planar fit, a keyframe it leaves more than this far off (RMS px) is fitted again in
  // 3D (every part turns about all three axes), so that foreshortened limbs reproject where they
  // were keyed: 0 fits every keyframe in 3D, infinity none (the paper's planar fit). Which side
  // of the image plane a foreshortened part turns to, the landmarks cannot say: the fit starts
  // each limb turned slightly the anatomical way, which is not always the right one.
  double out_of_plane_above_px = std::numeric_limits<double>::infinity();
};

// One fitted keyframe.
struct FittedKeyframe {
  int frame = 0;
  BodyPose pose;  // camera frame
  Facing facing = Facing::kCamera;
  std::array<bool, kNumLandmarks> measured{};        // given in keys.json and its part not excluded
  std::array<Eigen::Vector2d, kNumLandmarks> pixel;  // all 20 landmarks of the fitted model, pixels
  double rms_px = 0;  // RMS reprojection error over measured landmarks
};

// The fit of all keyframes of one person.
struct KeyframeFit {
  BodyDimensions dimensions;              // shared by every keyframe, height = nominal_height_m
  std::vector<FittedKeyframe> keyframes;  // in keys.keyframes' order (sorted by frame)
  double rms_px = 0;                      // over all measured landmarks of all keyframes
};

// Returns whether a landmark at the end of one of the three parts of the limb (arm or leg) whose
// upper part is `upper` (l_upper_arm, r_upper_arm, l_thigh, r_thigh) is set in `seen`: the elbow,
// wrist or hand tip; the knee, ankle or toe.
bool LimbSeen(Part upper, const std::array<bool, kNumLandmarks>& seen);

// Sets the rotations of the twin of the limb whose upper part is `upper` to the limb's own,
// mirrored across the body's sagittal plane. For a far limb that neither a keyframe nor a track
// says anything about (in a side view: hidden behind the body): the symmetric pose is a better
// guess than the model's rest pose (measured on vmocap bench paper's shelf reach, whose far arm and
// leg are never seen).
void CopyToTwinLimb(Part upper, BodyPose* pose);

// Returns the other side's upper part of the limb whose upper part is `upper` (l_upper_arm <->
// r_upper_arm, l_thigh <-> r_thigh; checked).
Part TwinLimb(Part upper);

// Returns rotation `q` mirrored across the body's sagittal plane (the body's x, the subject's left,
// negated): rotations about x stay, those about y and z turn back. Mirror(a * b) = Mirror(a) *
// Mirror(b), so a limb's deviation mirrors onto its twin.
Eigen::Quaterniond MirrorRotation(const Eigen::Quaterniond& q);

// Returns whether one of the three parts of the limb whose upper part is `upper` is in `exclude`.
bool LimbExcluded(Part upper, const std::vector<Part>& exclude);

// Returns the upper parts of the limbs that are seen (`seen`, LimbSeen) while their twin is neither
// seen nor has a part in `exclude` (an excluded part is not guessed: it keeps what it has): the
// limbs to pass to CopyToTwinLimb.
std::vector<Part> LimbsWithUnseenTwins(const std::array<bool, kNumLandmarks>& seen,
                                       const std::vector<Part>& exclude);

// Returns which landmarks of `keyframe` are measured: placed by the user and not on a part in
// `exclude` (a landmark belongs to the part its model anchor is on, e.g. r_shoulder to
// r_upper_arm).
std::array<bool, kNumLandmarks> MeasuredLandmarks(const Keyframe& keyframe,
                                                  const std::vector<Part>& exclude);

// Fits the body model to every keyframe of `keys` seen by `camera`. A limb a keyframe shows none
// of (LimbSeen) takes its twin's pose there, mirrored (CopyToTwinLimb), also where another
// keyframe shows it (measured in keyframe_fit.cc). Throws InputError naming
// `keys_path` and the keyframe when a keyframe has too few measured landmarks to fit (at least 3,
// two of them on the trunk - head_top, neck, chest, pelvis, shoulders, hips - and apart).
KeyframeFit FitKeyframes(const KeysFile& keys,
                         const PinholeCamera& camera,
                         const std::string& keys_path,
                         const KeyframeFitOptions& options = {});

}  // namespace vmocap
