// Internal to the template-ik trajectory: track samples by frame and the twin-following turn.
#pragma once

#include <optional>

#include "vmocap/trajectory/template_ik.h"

namespace vmocap::template_ik_internal {

// Returns `t`'s pixel in `frame`; nullopt outside its frames or where it is lost.
inline std::optional<Eigen::Vector2d> PixelAt(const TrackedTarget& t, int frame) {
  const int i = frame - t.first_frame;
  if (i < 0 || i >= static_cast<int>(t.pixel.size())) return std::nullopt;
  return t.pixel[i];
}

// Returns `t`'s image angle in `frame` (radians); nullopt outside its angles or where unmeasured.
inline std::optional<double> AngleAt(const TrackedTarget& t, int frame) {
  const int i = frame - t.first_frame;
  if (i < 0 || i >= static_cast<int>(t.angle_rad.size())) return std::nullopt;
  return t.angle_rad[i];
}

// Turns the limb whose upper part is `upper` by its twin's deviation from `reference` (the pose
// before the limbs were solved), mirrored, each part in its own frame: a far leg follows the near
// leg's squat.
void FollowTwinLimb(Part upper, const BodyPose& reference, BodyPose* pose);

}  // namespace vmocap::template_ik_internal
