// Keyframe-preserving smoothing of a trajectory: a penalised least-squares (Whittaker) smoother on
// every pose channel, with chosen frames held exactly.
#pragma once

#include <vector>

#include "vmocap/body/motion.h"

namespace vmocap {

// Options of SmoothTrajectory.
struct SmoothingOptions {
  // Where the smoother passes half of a sinusoid's amplitude, hertz (> 0): human movement is
  // mostly below 6 Hz (gait analysis' usual cutoff); jitter from frame to frame is above it.
  double cutoff_hz = 6;

  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// Returns the smoothing weight lambda of the second-difference penalty whose gain is 1/2 at
// `cutoff_hz` for samples at `fps` (gain 1 / (1 + lambda (2 - 2 cos w)^2), w = 2 pi cutoff / fps;
// a cutoff at or above fps / 2 takes w = pi).
double SmoothingWeight(double cutoff_hz, double fps);

// Returns `trajectory` (frames at `fps` > 0) smoothed: the root position and each part's rotation
// (as a quaternion kept on one hemisphere from frame to frame, renormalised) minimise
// sum (x - measured)^2 + lambda sum (second difference of x)^2 (SmoothingWeight), with the poses
// of `pinned_frames` (video frames; those outside the trajectory ignored) kept exactly, as
// constraints. Trajectories of fewer than 3 frames are returned unchanged. Calls options.Check().
Trajectory SmoothTrajectory(const Trajectory& trajectory,
                            const std::vector<int>& pinned_frames,
                            double fps,
                            const SmoothingOptions& options = {});

}  // namespace vmocap
