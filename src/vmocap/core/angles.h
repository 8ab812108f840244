// Plane angles: the one wrap used everywhere (template angles, IK branches, BVH Euler continuity).
#pragma once

#include <cmath>
#include <numbers>

namespace vmocap {

// Returns `angle` (radians) wrapped into (-pi, pi].
inline double WrapAngle(double angle) {
  angle = std::remainder(angle, 2 * std::numbers::pi);
  return angle <= -std::numbers::pi ? angle + 2 * std::numbers::pi : angle;
}

}  // namespace vmocap
