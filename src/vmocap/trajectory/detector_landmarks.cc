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

namespace {

// The kDepthSegments between the trunk and each limb landmark (none for the others).
struct Chain {
  Landmark landmark;
  std::vector<size_t> segments;
};
const std::vector<size_t>& SegmentsTo(Landmark l) {
  static const std::vector<Chain> kChains = {{Landmark::kLElbow, {0}},
                                             {Landmark::kLWrist, {0, 1}},
                                             {Landmark::kLHandTip, {0, 1}},
                                             {Landmark::kRElbow, {2}},
                                             {Landmark::kRWrist, {2, 3}},
                                             {Landmark::kRHandTip, {2, 3}},
                                             {Landmark::kLKnee, {4}},
                                             {Landmark::kLAnkle, {4, 5}},
                                             {Landmark::kLToe, {4, 5, 8}},
                                             {Landmark::kRKnee, {6}},
                                             {Landmark::kRAnkle, {6, 7}},
                                             {Landmark::kRToe, {6, 7, 9}}};
  static const std::vector<size_t> kNone;
  for (const Chain& chain : kChains)
    if (chain.landmark == l) return chain.segments;
  return kNone;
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
  const auto agreement = [&](const std::optional<ObservedLandmark>& seen,
                             Part part,
                             const Eigen::Vector3d& point_in_part) {
    if (!UsableLandmark(seen, options.min_score)) return 0.0;
    const double d =
        (camera.Project(kinematics.ToCamera(part, point_in_part)) - seen->pixel).norm() / scale_px;
    return seen->score / (1 + d * d);
  };
  std::array<double, kNumLandmarks> sure{};
  for (int i = 0; i < kNumLandmarks; ++i) {
    const Landmark l = LandmarkAt(i);
    if (l == Landmark::kHeadTop || l == Landmark::kNeck || l == Landmark::kChest ||
        l == Landmark::kPelvis)
      continue;
    const LandmarkAnchor& anchor = model.anchor(l);
    const bool knuckles = l == Landmark::kLHandTip || l == Landmark::kRHandTip;
    double c = agreement(
        joints[i], anchor.part, (knuckles ? options.hand_fraction : 1.0) * anchor.point_in_part);
    for (size_t s : SegmentsTo(l))
      if (const std::optional<double> r = LengthRatio(joints, median, s)) c *= std::min(1.0, *r);
    sure[i] = frame_confidence * c;
  }
  const auto at = [&](Landmark l) { return sure[Index(l)]; };
  sure[Index(Landmark::kNeck)] = std::min(at(Landmark::kLShoulder), at(Landmark::kRShoulder));
  sure[Index(Landmark::kPelvis)] = std::min(at(Landmark::kLHip), at(Landmark::kRHip));
  sure[Index(Landmark::kChest)] = std::min(at(Landmark::kNeck), at(Landmark::kPelvis));
  sure[Index(Landmark::kHeadTop)] =
      frame_confidence *
      agreement(head, Part::kHead, options.head_fraction * model.end_in_part(Part::kHead));
  return sure;
}

}  // namespace vmocap::detector_internal
