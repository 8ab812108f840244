// Keyframes whose arms or legs the detector sees the other way round (side_doubts.h).
#include "vmocap/trajectory/side_doubts.h"

#include <cstdlib>
#include <utility>

namespace vmocap {
namespace {

// The thresholds side_doubts.h states.
constexpr double kRatio = 0.5;
constexpr double kFraction = 0.05;
constexpr int kMinLandmarks = 2;
constexpr int kNeighbours = 4;

// The limbs' landmarks a side mix-up moves (left side; each with its mirror).
constexpr std::array kArm = {Landmark::kLElbow, Landmark::kLWrist};
constexpr std::array kLeg = {Landmark::kLKnee, Landmark::kLAnkle, Landmark::kLToe};

using Pixels = std::array<std::optional<Eigen::Vector2d>, kNumLandmarks>;

// The mean distance of `from`'s landmarks of one limb pair (`left` and their mirrors) from
// `joints`' as labelled, and from their other side's, over the landmarks `from` has and `joints`
// has usable on both sides; nullopt where fewer than kMinLandmarks are.
template <size_t N>
std::optional<std::pair<double, double>> Distances(const std::array<Landmark, N>& left,
                                                   const Pixels& from,
                                                   const DetectedLandmarks& joints,
                                                   double min_score) {
  double same = 0, swapped = 0;
  int n = 0;
  for (Landmark l : left) {
    for (Landmark side : {l, MirrorLandmark(l)}) {
      const std::optional<ObservedLandmark>& as_labelled = joints[Index(side)];
      const std::optional<ObservedLandmark>& other = joints[Index(MirrorLandmark(side))];
      if (!from[Index(side)] || !UsableLandmark(as_labelled, min_score) ||
          !UsableLandmark(other, min_score))
        continue;
      same += (*from[Index(side)] - as_labelled->pixel).norm();
      swapped += (*from[Index(side)] - other->pixel).norm();
      ++n;
    }
  }
  if (n < kMinLandmarks) return std::nullopt;
  return std::make_pair(same / n, swapped / n);
}

// The doubt of keyframe `kf` (detected[f], f its index there) about one limb pair, if any.
template <size_t N>
std::optional<KeyframeSideDoubt> Doubt(
    const std::array<Landmark, N>& left,
    bool legs,
    const FittedKeyframe& kf,
    const std::vector<std::optional<DetectedLandmarks>>& detected,
    int f,
    double body_px,
    double min_score) {
  Pixels keyed, here;
  for (int i = 0; i < kNumLandmarks; ++i) {
    if (kf.measured[i]) keyed[i] = kf.pixel[i];
    const std::optional<ObservedLandmark>& j = (*detected[f])[i];
    if (UsableLandmark(j, min_score)) here[i] = j->pixel;
  }
  const auto d = Distances(left, keyed, *detected[f], min_score);
  if (!d || !(d->first > kFraction * body_px && d->second <= kRatio * d->first))
    return std::nullopt;
  for (int step : {-1, 1}) {
    for (int g = f + step;
         g >= 0 && g < static_cast<int>(detected.size()) && std::abs(g - f) <= kNeighbours;
         g += step) {
      if (!detected[g]) continue;
      const auto n = Distances(left, here, *detected[g], min_score);
      if (n && n->second < n->first) return std::nullopt;  // the keyframe's frame flipped alone
      break;
    }
  }
  return KeyframeSideDoubt{kf.frame, legs, d->first, d->second};
}

}  // namespace

std::vector<KeyframeSideDoubt> KeyframeSideDoubts(
    const std::vector<FittedKeyframe>& keyframes,
    const std::vector<std::optional<DetectedLandmarks>>& detected,
    int first,
    double body_px,
    double min_score) {
  std::vector<KeyframeSideDoubt> doubts;
  for (const FittedKeyframe& kf : keyframes) {
    const int f = kf.frame - first;
    if (f < 0 || f >= static_cast<int>(detected.size()) || !detected[f]) continue;
    if (auto d = Doubt(kArm, false, kf, detected, f, body_px, min_score)) doubts.push_back(*d);
    if (auto d = Doubt(kLeg, true, kf, detected, f, body_px, min_score)) doubts.push_back(*d);
  }
  return doubts;
}

}  // namespace vmocap
