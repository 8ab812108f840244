// The tracked points' anchors on the body, their names and the default point set of a keys file.
#include "vmocap/track/tracked_points.h"

#include <algorithm>
#include <cmath>

#include "vmocap/core/error.h"

namespace vmocap {
namespace {

const std::array<std::string, kNumTrackedPoints> kPointNames = {
    "head", "l_hand", "r_hand", "l_foot", "r_foot"};
const std::array<std::string, 3> kStateNames = {"tracked", "lost", "keyframe"};

}  // namespace

PointAnchor AnchorOf(TrackedPoint point) {
  switch (point) {
    case TrackedPoint::kHead:
      return {Landmark::kHeadTop, Landmark::kNeck, 0.45};
    case TrackedPoint::kLHand:
      return {Landmark::kLWrist, Landmark::kLHandTip, 0.5};
    case TrackedPoint::kRHand:
      return {Landmark::kRWrist, Landmark::kRHandTip, 0.5};
    case TrackedPoint::kLFoot:
      return {Landmark::kLAnkle, Landmark::kLToe, 0.5};
    case TrackedPoint::kRFoot:
      return {Landmark::kRAnkle, Landmark::kRToe, 0.5};
  }
  VMOCAP_CHECK(false) << "point " << static_cast<int>(point);
  return {};
}

Part PartOf(TrackedPoint point) {
  switch (point) {
    case TrackedPoint::kHead:
      return Part::kHead;
    case TrackedPoint::kLHand:
      return Part::kLHand;
    case TrackedPoint::kRHand:
      return Part::kRHand;
    case TrackedPoint::kLFoot:
      return Part::kLFoot;
    case TrackedPoint::kRFoot:
      return Part::kRFoot;
  }
  VMOCAP_CHECK(false) << "point " << static_cast<int>(point);
  return {};
}

const std::string& TrackedPointName(TrackedPoint point) {
  return kPointNames[static_cast<int>(point)];
}

std::optional<TrackedPoint> TrackedPointFromName(std::string_view name) {
  for (int i = 0; i < kNumTrackedPoints; ++i) {
    if (kPointNames[i] == name) return static_cast<TrackedPoint>(i);
  }
  return std::nullopt;
}

const std::string& TrackStateName(TrackState state) { return kStateNames[static_cast<int>(state)]; }

std::optional<TrackState> TrackStateFromName(std::string_view name) {
  for (int i = 0; i < 3; ++i) {
    if (kStateNames[i] == name) return static_cast<TrackState>(i);
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> AnchorPosition(TrackedPoint point, const Landmarks2d& joints) {
  const PointAnchor anchor = AnchorOf(point);
  const auto& from = joints[Index(anchor.from)];
  const auto& to = joints[Index(anchor.to)];
  if (!from || !to) return std::nullopt;
  return Eigen::Vector2d(*from + anchor.fraction * (*to - *from));
}

Eigen::Vector2d AnchorPosition(TrackedPoint point,
                               const std::array<Eigen::Vector2d, kNumLandmarks>& joints) {
  const PointAnchor anchor = AnchorOf(point);
  const Eigen::Vector2d& from = joints[Index(anchor.from)];
  return from + anchor.fraction * (joints[Index(anchor.to)] - from);
}

double AnchorAngle(TrackedPoint point, const std::array<Eigen::Vector2d, kNumLandmarks>& joints) {
  const PointAnchor anchor = AnchorOf(point);
  const Eigen::Vector2d axis = joints[Index(anchor.to)] - joints[Index(anchor.from)];
  return std::atan2(axis.y(), axis.x());
}

std::vector<TrackedPoint> DefaultPoints(const KeysFile& keys) {
  std::vector<TrackedPoint> points;
  for (int i = 0; i < kNumTrackedPoints; ++i) {
    const TrackedPoint point = static_cast<TrackedPoint>(i);
    const bool excluded =
        std::find(keys.exclude.begin(), keys.exclude.end(), PartOf(point)) != keys.exclude.end();
    const bool given =
        std::any_of(keys.keyframes.begin(), keys.keyframes.end(), [&](const Keyframe& k) {
          return AnchorPosition(point, k.joints).has_value();
        });
    if (!excluded && given) points.push_back(point);
  }
  return points;
}

}  // namespace vmocap
