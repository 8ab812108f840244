// The detector initial trajectory: a learned 2D pose detector's per-frame landmarks lifted onto the
// body model by inverse kinematics between the keyframes, which stay exact.
//
// First the detector's landmarks are shifted by their mean offset from the keyframes' landmarks
// (the keyframes say where a landmark is). Per keyframe interval: the detector's left and right
// (detectors swap the sides of a person now and then) relabelled as the labelling that moves least
// from frame to frame and from the keyframes' landmarks (a Viterbi path over swapped / not swapped,
// arms and legs apart). Then frame by frame from its first keyframe (and over the last few frames
// from its last keyframe, blended into the first sweep) the pose moves from the previous frame's to
// fit the landmarks, the head's middle and the nose (damped least squares, confidence as weight,
// one round dropping outliers; in 3D within the joint limits), or from the keyframes'
// interpolation where that fits far better. A frame without a fit (not detected, too few
// landmarks) is posed between the fitted frames on either side. The trajectory passes through
// every keyframe's pose exactly.
//
// Units and frames: pixels (contract convention), poses in the camera frame (core/camera.h).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/body/motion.h"
#include "vmocap/core/camera.h"
#include "vmocap/core/landmarks.h"
#include "vmocap/core/motion_files.h"
#include "vmocap/ik/dls_ik.h"
#include "vmocap/trajectory/joint_limits.h"
#include "vmocap/trajectory/keyframe_fit.h"
#include "vmocap/trajectory/template_ik.h"

namespace vmocap {

// One landmark a detector found in a frame.
struct ObservedLandmark {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double score = 0;  // 0..1: the detector's confidence that the point is visible there
  // The detector's 3D estimate, metres, axes as the camera's (MediaPipe's world landmarks: origin
  // between the hips); only differences of its depth (z) are used.
  std::optional<Eigen::Vector3d> world;
};

// Whether a detected landmark is used: scored above 0 (not NaN) and at least `min_score`
// (DetectorTrajectoryOptions::min_score).
inline bool UsableLandmark(const std::optional<ObservedLandmark>& j, double min_score) {
  return j && j->score > 0 && j->score >= min_score;
}

// A detector's landmarks in one video frame (any subset of the 20; none: no person found).
// Where MediaPipe's hand knuckles (the midpoint of its index and pinky knuckles) lie on the hand:
// this fraction of the way from the wrist to the hand's tip (docs/experiments/initial-trajectory.md
// I7). The detector trajectory places them there; the editor's Auto-pose puts the tip beyond them.
inline constexpr double kKnuckleFractionOfHand = 0.55;

struct LandmarkObservation {
  int frame = 0;
  std::array<std::optional<ObservedLandmark>, kNumLandmarks> joints;
  // The middle of the head (MediaPipe: midway between the ears), when found.
  std::optional<ObservedLandmark> head;
  // The tip of the nose, when found: with the head's middle it turns the head.
  std::optional<ObservedLandmark> nose;
  // The l_hand_tip and r_hand_tip entries of `joints` hold the hand's knuckles (MediaPipe gives no
  // fingertip: the midpoint of its index and pinky knuckles); DetectorTrajectoryOptions::
  // hand_fraction places them on the model's hand.
};

// Options of DetectorTrajectory.
struct DetectorTrajectoryOptions {
  MotionMode mode = MotionMode::kPlanar;
  // Landmarks below this score, or of score 0, are not used (0..1); the others weigh by their
  // score. MediaPipe's score is its visibility: a hidden limb's landmarks score low but are still
  // near it, so all are used by default (docs/experiments/initial-trajectory.md#I10).
  double min_score = 0;
  // The landmarks used: all but neck and pelvis, which MediaPipe derives (mid-shoulders, mid-hips)
  // and puts elsewhere than the model's (a constant offset), while its shoulders and hips are used.
  std::array<bool, kNumLandmarks> use = [] {
    std::array<bool, kNumLandmarks> use;
    use.fill(true);
    use[Index(Landmark::kNeck)] = use[Index(Landmark::kPelvis)] = false;
    return use;
  }();
  // Where LandmarkObservation::head sits on the model: this fraction of the way from the head's
  // joint to the crown (0..1).
  double head_fraction = 0.5;
  // Where LandmarkObservation::nose sits on the model: this many head lengths up the head's axis
  // from its joint (the skull's base; the crown one head length up) and in front of the axis
  // (nullopt: the nose is not used). The ears' middle alone leaves the head's turn open
  // (docs/experiments/initial-trajectory.md#I25).
  std::optional<Eigen::Vector2d> nose_in_head = Eigen::Vector2d(0.5, 0.5);
  // Where a hand_tip observation (the knuckles) sits on the model: this fraction of the way from
  // the wrist to the hand's tip (0..1).
  double hand_fraction = kKnuckleFractionOfHand;
  // Where a wrist or an ankle observation sits on the model, per landmark in the contract's order
  // (the others' entries unused; each finite and above -1): this fraction of the forearm (shin)
  // beyond the model's joint; negative: back up the forearm (shin); 0: at the joint. Beyond the
  // wrist the point goes onto the hand along its axis (at most to its tip) in a frame whose
  // knuckles are used, else on along the forearm's line; beyond the ankle on along the shin's line.
  // A detector's joints are not where a user clicks them (MediaPipe's wrist sits on the hand, its
  // ankle up the shin: docs/experiments/initial-trajectory.md#I28).
  std::array<double, kNumLandmarks> along{};
  // Whether DetectorTrajectory sets the wrists' and ankles' `along` from the keyframes, twins
  // together: the median, over the keyframes' left and right landmarks, of where the detector's
  // landmark (after shift_to_keyframes, which this assumes: without it the estimate takes up the
  // detector's overall offset too) lies along the keyed segment ending at it (where both ends are
  // keyed, the segment is at least 5% of the body's height long and the detector scores the
  // landmark 0.5 or more within 8% of the body's height of the key; at least two such; clamped to
  // +-0.3); else `along` as given.
  bool along_from_keyframes = true;
  // The chest's and the neck's bend follow the keyframes' interpolation: the detector's shoulders
  // and hips leave the split of the trunk's bend between waist and chest open, and fitted freely
  // it wanders (docs/experiments/initial-trajectory.md#I7).
  bool hold_spine = true;
  // The RMS, as a fraction of the body's height in the image, at which a frame's confidence is
  // halved (> 0; DetectorTrajectoryStats::confidence).
  double agreement_fraction = 0.02;
  // 3D mode: each limb segment's depth (how far its end lies behind its start) is pulled to the
  // detector's 3D landmarks' direction at the model's length, with this weight relative to a
  // landmark's pixel residual (>= 0; 0: not used; docs/experiments/initial-trajectory.md#I8). The
  // direction's depth is taken over at least the segment's median 3D length in the clip, so that
  // a segment the detector draws short does not turn steeply for it (#I20).
  double depth_weight = 0.25;
  // 3D mode: the 3D keyframe fit's joint limits (knees and elbows bend one way, ...) hold each
  // frame's fit, this many pixels of residual per radian beyond a limit (>= 0; 0: not used;
  // docs/experiments/initial-trajectory.md#I10).
  double limit_px_per_rad = kJointLimitPxPerRad;
  // A frame fitted from the previous frame's pose at a cost above 1 px^2 (the weighted mean of the
  // squared distances of every usable landmark, clipped at the outlier distance, plus
  // restart_depth_weight times the mean squared residual of its depth targets) is fitted again
  // from the keyframes' interpolation at the frame, which replaces it where its cost is below this
  // fraction of the first's (0..1; 0: not tried; docs/experiments/initial-trajectory.md#I11).
  double restart_gain = 0.5;
  // (>= 0; 0: the landmarks alone.) A trunk turned over in depth can fit a stretch of bad
  // detections as well as the right pose does (docs/experiments/initial-trajectory.md#I22).
  double restart_depth_weight = 0.1;
  // 3D mode: where the detector draws a limb's upper or lower part shorter in 3D than 0.7 of its
  // median for at most this long (seconds; at least one frame) between fitted frames, the limb's
  // rotations turn between those two frames' instead of following the detector, which has lost it,
  // and the frames' fitted landmarks of that limb are dropped (>= 0; 0: never; a frame the
  // detector was not run on ends such a run; docs/experiments/initial-trajectory.md#I23).
  double shrunk_limb_max_s = 0.1;
  // The video's frame rate (frames per second, > 0; RunTrack sets it from the video).
  double fps = 30;
  // Every detected landmark is moved by one shift, the detector's mean offset from the keyframes'
  // fitted landmarks at the keyframes' frames: where the detector places the body a little
  // higher or lower than the keyframes do, the motion between them takes the keyframes'
  // convention. One shift for the whole clip moves no limb against another, so the 3D is nearly
  // kept (docs/experiments/initial-trajectory.md#I13).
  bool shift_to_keyframes = true;
  // The frames before each closing keyframe over which the sweep from it takes over (>= 1).
  int blend_frames = 6;
  // A frame with fewer usable landmarks is posed between the fitted frames either side (>= 1).
  int min_landmarks = 6;
  // A landmark whose residual after the first fit exceeds both this many times the frame's median
  // residual and outlier_px is dropped for the second fit (> 1; pixels >= 0).
  double outlier_factor = 3;
  double outlier_px = 8;
  // The detector's left and right of the arms (and of the legs) are relabelled per keyframe
  // interval as the most consistent labelling from keyframe to keyframe; each swapped frame costs
  // swap_margin (>= 0) of the body's height, so the detector's own stands where either fits.
  double swap_margin = 0.05;
  // The damped least squares; its damping holds what the landmarks leave open near the previous
  // frame's pose.
  DlsIkOptions ik{.max_iterations = 30, .damping = 100, .tolerance_px = 0.01};

  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// What DetectorTrajectory did, for the user and the tests.
struct DetectorTrajectoryStats {
  int frames = 0;  // the trajectory's frames but the keyframes
  // Of them, those with a detection of too few usable landmarks, and those with none (the
  // detector not run there): posed between the fitted frames on either side (after the last
  // fitted frame: held at its pose). The others are fitted.
  int frames_held = 0;
  int frames_undetected = 0;
  int arm_swaps = 0;       // frames whose arms were taken with left and right swapped
  int leg_swaps = 0;       // the same for the legs
  double mean_rms_px = 0;  // mean RMS of the fitted (not held) frames' used landmarks
  // The shift applied to every detected landmark (pixels; DetectorTrajectoryOptions::
  // shift_to_keyframes), zero where none was; `shifted` whether the option was on.
  bool shifted = false;
  Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();
  // Where the detector's joints were placed along their segments (DetectorTrajectoryOptions::
  // along, as estimated from the keyframes where along_from_keyframes).
  std::array<double, kNumLandmarks> along{};
  // Per trajectory frame, 0..1: how far the fitted model and the detector agree there, the mean
  // score of the landmarks used times 1 / (1 + (RMS / agreement_fraction of the body height)^2),
  // times how near the detector's 3D body is to a rigid one (its segments' least 3D length over
  // that segment's median in the clip, at most 1: docs/experiments/initial-trajectory.md#I21);
  // 1 at keyframes, 0 where too few landmarks were detected or after the last fitted frame; where
  // the detector was not run, the less of its two fitted neighbours' in a gap of up to 3 frames
  // (0 in a longer one). What the keyframe suggestions rank frames by.
  std::vector<double> confidence;
  // Per trajectory frame and landmark (the contract's order), 0..1: how sure the trajectory is of
  // that landmark there. At a keyframe 1 where keyed; elsewhere the frame's `confidence` times the
  // detector's score of the landmark, its agreement with the posed one (halved at
  // agreement_fraction of the body's height) and the least 3D length ratio of the detector's limb
  // segments between it and the trunk (a keyframe's unkeyed landmarks the same, at a frame
  // confidence of 1); neck, chest and pelvis the least of the shoulders' and hips', head_top the
  // head's. 0 where the detector gives none; a frame the detector was not run on takes the less of
  // its two fitted neighbours' as `confidence` does (docs/experiments/initial-trajectory.md#I24).
  std::vector<std::array<double, kNumLandmarks>> landmark_confidence;
  // Per trajectory frame: the landmarks the frame's fit used, on the model (sides relabelled,
  // outliers dropped; weight: the detector's score); empty at keyframes and held frames. What the
  // refinement can pull toward (RefineTrajectory's observations).
  std::vector<std::vector<PixelTarget>> targets;
  // The keyframes whose arms or legs the detector sees the other way round (KeyframeSideDoubts,
  // in trajectory/side_doubts.h; the keyframe stays as keyed and the frames after it follow the
  // keys' labelling, so the user is told to check it).
  std::vector<KeyframeSideDoubt> side_doubts;
};

// Returns the trajectory for frames keyframes.front().frame .. last_frame of `model` seen by
// `camera`: detector landmarks `observations` (any frames, in any order; frames without an entry
// keep the previous pose) fitted per frame, the keyframes' poses exact. Parts in `exclude` keep
// their interpolated pose. Frames after the last keyframe (one keyframe: the whole clip) are
// fitted forward from it. `keyframes` as InterpolateKeyframes requires them (VMOCAP_CHECK); calls
// options.Check(). Fills `stats` when given.
Trajectory DetectorTrajectory(const BodyModel& model,
                              const PinholeCamera& camera,
                              const std::vector<FittedKeyframe>& keyframes,
                              int last_frame,
                              const std::vector<LandmarkObservation>& observations,
                              const std::vector<Part>& exclude,
                              const DetectorTrajectoryOptions& options = {},
                              DetectorTrajectoryStats* stats = nullptr);

}  // namespace vmocap
