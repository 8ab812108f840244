// Internal to keyframe fitting: the steps the planar fit (keyframe_fit.cc) and the 3D fit
// (keyframe_fit3d.cc) share.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "vmocap/trajectory/keyframe_costs_internal.h"
#include "vmocap/trajectory/keyframe_fit.h"

namespace vmocap::keyframe_internal {

using LogFactors = std::array<double, kNumLengthFactors>;
using Measured = std::array<bool, kNumLandmarks>;

// The landmarks of a pose projected by a camera, and their squared distances to the measured
// landmarks of a keyframe, summed.
struct Reprojection {
  std::array<Eigen::Vector2d, kNumLandmarks> pixel;
  double sum_sq_px2 = 0;
  int count = 0;
  double rms_px() const { return std::sqrt(sum_sq_px2 / count); }
};
Reprojection Reproject(const BodyModel& model,
                       const PinholeCamera& camera,
                       const BodyPose& pose,
                       const Keyframe& keyframe,
                       const Measured& measured);

// Returns which landmarks of each keyframe are measured (MeasuredLandmarks); throws InputError
// naming `keys_path` and the keyframe when one has too few to fit (FitKeyframes).
std::vector<Measured> CheckedMeasuredLandmarks(const KeysFile& keys, const std::string& keys_path);

// Step 1: fits `keyframe` alone in the image plane with the nominal proportions for each of the
// four facings and returns the best: the lowest RMS reprojection, anatomical plausibility breaking
// near-ties only, as mirror facings of a side view reproject alike
// (docs/experiments/keyframes.md#K3).
KeyframeState FitFacing(const BodyDimensions& nominal,
                        const BodyModel& nominal_model,
                        const PinholeCamera& camera,
                        const Keyframe& keyframe,
                        const Measured& measured,
                        const std::vector<Part>& exclude,
                        int max_iterations);

// Returns `d` scaled to standing `height_m` tall, and the scale in `scale` (every depth scales with
// it: the projection is unchanged).
BodyDimensions ScaledToHeight(BodyDimensions d, double height_m, double* scale);

// The fitted keyframe of `state`, its root scaled by `scale`, reprojected through `model` (the
// scaled person) into `reprojection`. A limb this keyframe shows none of takes its twin's pose
// here, mirrored, even where another keyframe shows the limb itself
// (docs/experiments/keyframes.md#K8, #K9).
FittedKeyframe FittedKeyframeOf(const BodyModel& model,
                                const PinholeCamera& camera,
                                const Keyframe& keyframe,
                                const Measured& measured,
                                const std::vector<Part>& exclude,
                                const KeyframeState& state,
                                double scale,
                                Reprojection* reprojection);

// FitKeyframes for MotionMode::k3d (keyframe_fit3d.cc), from the planar facings' `planar` states.
KeyframeFit FitKeyframes3d(const KeysFile& keys,
                           const PinholeCamera& camera,
                           const std::vector<Measured>& measured,
                           const std::vector<KeyframeState>& planar,
                           const KeyframeFitOptions& options);

}  // namespace vmocap::keyframe_internal
