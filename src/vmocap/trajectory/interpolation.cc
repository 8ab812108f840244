// Linear interpolation between fitted keyframes, and the keyframe interval of a frame.
#include "vmocap/trajectory/interpolation.h"

#include "vmocap/core/error.h"

namespace vmocap {

int KeyframeIntervalOf(const std::vector<FittedKeyframe>& keyframes, int frame) {
  int i = 0;
  while (i + 1 < static_cast<int>(keyframes.size()) && keyframes[i + 1].frame <= frame) ++i;
  return i;
}

Trajectory InterpolateKeyframes(const std::vector<FittedKeyframe>& keyframes, int last_frame) {
  VMOCAP_CHECK(!keyframes.empty()) << "no keyframes";
  for (size_t i = 1; i < keyframes.size(); ++i) {
    VMOCAP_CHECK(keyframes[i - 1].frame < keyframes[i].frame) << "keyframes not sorted at " << i;
  }
  VMOCAP_CHECK(last_frame >= keyframes.back().frame)
      << last_frame << " < " << keyframes.back().frame;
  Trajectory trajectory;
  trajectory.first_frame = keyframes.front().frame;
  for (int frame = trajectory.first_frame; frame <= last_frame; ++frame) {
    const int i = KeyframeIntervalOf(keyframes, frame);
    if (i + 1 == static_cast<int>(keyframes.size())) {
      trajectory.poses.push_back(keyframes[i].pose);
      continue;
    }
    const FittedKeyframe &a = keyframes[i], &b = keyframes[i + 1];
    const double t = static_cast<double>(frame - a.frame) / (b.frame - a.frame);
    trajectory.poses.push_back(InterpolatePoses(a.pose, b.pose, t));
  }
  return trajectory;
}

}  // namespace vmocap
