// The detector's 3D segments and how sure each fitted landmark is (detector_landmarks_internal.h).
#include <algorithm>
#include <cmath>

#include "vmocap/trajectory/detector_landmarks_internal.h"

namespace vmocap::detector_internal {

std::optional<double> SeenLength(const Observed& joints, size_t s) {
  const auto& a = joints[Index(kDepthSegments[s].first)];
  const auto& b = joints[Index(kDepthSegments[s].second)];
  if (!a || !b || !a->world || !b->world) return std::nullopt;
  return (*b->world - *a->world).norm();
}

SegmentLengths MedianLengths(const std::vector<std::optional<Observed>>& detected) {
  SegmentLengths median{};
  for (size_t s = 0; s < kNumDepthSegments; ++s) {
    std::vector<double> lengths;
    for (const std::optional<Observed>& joints : detected)
      if (joints)
        if (const std::optional<double> d = SeenLength(*joints, s)) lengths.push_back(*d);
    if (lengths.empty()) continue;
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    median[s] = lengths[lengths.size() / 2];
  }
  return median;
}

std::optional<double> LengthRatio(const Observed& joints, const SegmentLengths& median, size_t s) {
  const std::optional<double> d = SeenLength(joints, s);
  if (!d || median[s] <= 0) return std::nullopt;
  return *d / median[s];
}

double Consistency(const Observed& joints, const SegmentLengths& median) {
  double least = 1;
  for (size_t s = 0; s < kNumDepthSegments; ++s)
    if (const std::optional<double> r = LengthRatio(joints, median, s)) least = std::min(least, *r);
  return least;
}

PointOnModel DetectedPoint(const BodyModel& model,
                           Landmark l,
                           const Observed& joints,
                           const DetectorTrajectoryOptions& options) {
  const LandmarkAnchor& anchor = model.anchor(l);
  if (IsKnuckles(l)) return {anchor.part, options.hand_fraction * anchor.point_in_part};
  const std::optional<Part> segment = AlongSegment(l);
  const double along = options.along[Index(l)];
  if (!segment || along == 0) return {anchor.part, anchor.point_in_part};
  const Eigen::Vector3d end = model.end_in_part(*segment);
  // Beyond the wrist: on the hand's axis (a bent wrist carries the point), where the frame's
  // knuckles are used to hold the hand's turn (without them the point's short lever would swing
  // it); else, and elsewhere, on the segment's line.
  if (along > 0 && (l == Landmark::kLWrist || l == Landmark::kRWrist)) {
    const Landmark knuckles = *LandmarkAtPartEnd(anchor.part);  // the hand's tip entry
    if (options.use[Index(knuckles)] &&
        UsableLandmark(joints[Index(knuckles)], options.min_score)) {
      const Eigen::Vector3d hand = model.end_in_part(anchor.part);
      return {anchor.part, std::min(1.0, along * end.norm() / hand.norm()) * hand};
    }
  }
  return {*segment, (1 + along) * end};
}

std::optional<Part> AlongSegment(Landmark l) {
  switch (l) {
    case Landmark::kLWrist:
      return Part::kLForearm;
    case Landmark::kRWrist:
      return Part::kRForearm;
    case Landmark::kLAnkle:
      return Part::kLShin;
    case Landmark::kRAnkle:
      return Part::kRShin;
    default:
      return std::nullopt;
  }
}

PointOnModel DetectedHead(const BodyModel& model, const DetectorTrajectoryOptions& options) {
  return {Part::kHead, options.head_fraction * model.end_in_part(Part::kHead)};
}

PointOnModel DetectedNose(const BodyModel& model, const DetectorTrajectoryOptions& options) {
  const Eigen::Vector3d crown = model.end_in_part(Part::kHead);
  const Eigen::Vector3d front(0, 0, -1);
  return {Part::kHead,
          options.nose_in_head->x() * crown + options.nose_in_head->y() * crown.norm() * front};
}

namespace {

// The limb segment of kDepthSegments that ends at `l`, if any.
std::optional<size_t> LimbSegmentEndingAt(Landmark l) {
  for (size_t s = 0; s < kNumLimbDepthSegments; ++s)
    if (kDepthSegments[s].second == l) return s;
  return std::nullopt;
}

// The least length ratio (at most 1) of the limb segments from the trunk down to `l` (the hand
// tips' those to the wrist), 1 for a trunk landmark.
double LimbRigidity(Landmark l, const Observed& joints, const SegmentLengths& median) {
  if (l == Landmark::kLHandTip) l = Landmark::kLWrist;
  if (l == Landmark::kRHandTip) l = Landmark::kRWrist;
  double least = 1;
  for (std::optional<size_t> s = LimbSegmentEndingAt(l); s;
       s = LimbSegmentEndingAt(kDepthSegments[*s].first))
    if (const std::optional<double> r = LengthRatio(joints, median, *s))
      least = std::min(least, *r);
  return least;
}

}  // namespace

std::array<double, kNumLandmarks> LandmarkConfidence(const BodyModel& model,
                                                     const PinholeCamera& camera,
                                                     const BodyPose& pose,
                                                     const Observed& joints,
                                                     const std::optional<ObservedLandmark>& head,
                                                     const SegmentLengths& median,
                                                     double frame_confidence,
                                                     double body_px,
                                                     const DetectorTrajectoryOptions& options) {
  BodyKinematics kinematics;
  ForwardKinematics(model, pose, &kinematics);
  const double scale_px = options.agreement_fraction * body_px;
  // One detected point's share: its score, its agreement with the model's point there.
  const auto agreement = [&](const std::optional<ObservedLandmark>& seen, const PointOnModel& at) {
    if (!UsableLandmark(seen, options.min_score)) return 0.0;
    const double d =
        (camera.Project(kinematics.ToCamera(at.part, at.point_in_part)) - seen->pixel).norm() /
        scale_px;
    return seen->score / (1 + d * d);
  };
  std::array<double, kNumLandmarks> sure{};
  for (int i = 0; i < kNumLandmarks; ++i) {
    const Landmark l = LandmarkAt(i);
    if (OnMidline(l)) continue;  // the head's middle below, the trunk's by TrunkConfidence
    sure[i] = frame_confidence * agreement(joints[i], DetectedPoint(model, l, joints, options)) *
              LimbRigidity(l, joints, median);
  }
  sure[Index(Landmark::kHeadTop)] =
      frame_confidence * agreement(head, DetectedHead(model, options));
  TrunkConfidence({}, &sure);
  return sure;
}

void TrunkConfidence(const std::array<bool, kNumLandmarks>& keep,
                     std::array<double, kNumLandmarks>* sure) {
  const auto set = [&](Landmark l, Landmark a, Landmark b) {
    if (!keep[Index(l)]) (*sure)[Index(l)] = std::min((*sure)[Index(a)], (*sure)[Index(b)]);
  };
  set(Landmark::kNeck, Landmark::kLShoulder, Landmark::kRShoulder);
  set(Landmark::kPelvis, Landmark::kLHip, Landmark::kRHip);
  set(Landmark::kChest, Landmark::kNeck, Landmark::kPelvis);
}

}  // namespace vmocap::detector_internal
