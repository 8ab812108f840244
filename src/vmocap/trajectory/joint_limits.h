// The body's joint limits as residuals of a pose, for solvers outside the 3D keyframe fit (the
// detector trajectory's per-frame fit: SolveDampedLeastSquaresIk's PoseResiduals).
//
// Knees and elbows bend one way and hardly sideways; hips, wrists, ankles, spine, neck and head
// stay within adult ranges (the head turns at most ~90 degrees either way): the limits the 3D
// keyframe fit holds its keyframes to (joint_limits_internal.h). Each residual is 0 within its
// range.
#pragma once

#include "vmocap/ik/dls_ik.h"

namespace vmocap {

// Returns the limits' residuals, each `px_per_rad` (> 0) times the radians a joint angle lies
// beyond its range.
PoseResiduals JointLimitResidualsPx(double px_per_rad);

// The keyframe fit's weight of a limit: pixels of residual per radian beyond it.
inline constexpr double kJointLimitPxPerRad = 50.0;

}  // namespace vmocap
