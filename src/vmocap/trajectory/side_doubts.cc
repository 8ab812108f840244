// The detector's left and right (side_doubts.h): keyframes whose arms or legs it sees the other
// way round, and its frames relabelled between keyframes.
#include "vmocap/trajectory/side_doubts.h"

#include <algorithm>
#include <cstdlib>
#include <limits>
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

constexpr std::array kArmLandmarks = {
    Landmark::kLShoulder, Landmark::kLElbow, Landmark::kLWrist, Landmark::kLHandTip};
constexpr std::array kLegLandmarks = {
    Landmark::kLHip, Landmark::kLKnee, Landmark::kLAnkle, Landmark::kLToe};

// Swaps `left`'s landmarks with their mirrors in `joints`.
template <size_t N>
void Swap(const std::array<Landmark, N>& left, DetectedLandmarks* joints) {
  for (Landmark l : left) std::swap((*joints)[Index(l)], (*joints)[Index(MirrorLandmark(l))]);
}

// The distance between two labellings of one limb pair's landmarks (`left` and their mirrors):
// the sum over the landmarks both have, each clipped at `clip` (an outlier does not decide).
template <size_t N>
double Distance(const std::array<Landmark, N>& left,
                const Pixels& a,
                const Pixels& b,
                double clip) {
  double sum = 0;
  for (Landmark l : left)
    for (Landmark side : {l, MirrorLandmark(l)})
      if (a[Index(side)] && b[Index(side)])
        sum += std::min(clip, (*a[Index(side)] - *b[Index(side)]).norm());
  return sum;
}

// Whether `joints` has any of `left`'s landmarks or their mirrors.
template <size_t N>
bool HasAny(const std::array<Landmark, N>& left, const DetectedLandmarks& joints) {
  return std::any_of(left.begin(), left.end(), [&](Landmark l) {
    return joints[Index(l)] || joints[Index(MirrorLandmark(l))];
  });
}

// `joints`' pixels, left and right swapped when `swap`.
Pixels Labelled(const DetectedLandmarks& joints, bool swap) {
  Pixels out;
  for (int i = 0; i < kNumLandmarks; ++i) {
    const auto& j = joints[Index(swap ? MirrorLandmark(LandmarkAt(i)) : LandmarkAt(i))];
    if (j) out[i] = j->pixel;
  }
  return out;
}

// MatchSides for the pair `left` (and their mirrors). A detected frame's labelling costs the mean
// of its clipped distances from the previous detected frame's labelling and from the detected
// frame's before that on the best path into that state (`start` standing in for frames before the
// first; the one distance where there is no earlier frame): a swap the detector enters or leaves
// through one frame half-way between the two labellings then still costs the path that keeps the
// detector's labels. The earlier frame is the best path's, so this is a greedy second-order step,
// not the least total cost of the mean (the exact optimum, tried, turned a fast walk's legs over
// half a stride: two frames apart its swing brings each leg near the other's place). `end` costs
// its distance from the last frame's labelling.
template <size_t N>
int MatchPair(const std::array<Landmark, N>& left,
              const std::optional<Pixels>& start,
              const std::optional<Pixels>& end,
              double body_px,
              double swap_margin,
              const std::vector<DetectedLandmarks*>& frames) {
  const double clip = 0.25 * body_px;
  const double swap_cost = swap_margin * body_px;
  const int n = static_cast<int>(frames.size());
  // The cost of labelling `at` after `previous` and `before` (either may be missing).
  const auto step = [&](const std::optional<Pixels>& before,
                        const std::optional<Pixels>& previous,
                        const Pixels& at) {
    if (!previous) return 0.0;
    const double d = Distance(left, *previous, at, clip);
    return before ? 0.5 * (d + Distance(left, *before, at, clip)) : d;
  };
  // cost[s]: the cost of the best path so far with the latest detected frame in state s, whose
  // labelled pixels are previous[s], and before[s] those of the detected frame before it on that
  // path; back[f][s]: the state before frame f's, given frame f's s.
  std::array<double, 2> cost = {0, 0};
  std::array<std::optional<Pixels>, 2> previous = {start, start}, before = {start, start};
  std::vector<std::array<int, 2>> back(n, {0, 1});
  // The frames with a detection of the pair; at the others (no person, or none of its landmarks)
  // the states carry over.
  std::vector<bool> seen(n);
  for (int f = 0; f < n; ++f) seen[f] = frames[f] && HasAny(left, *frames[f]);
  for (int f = 0; f < n; ++f) {
    if (!seen[f]) continue;
    std::array<double, 2> next;
    std::array<std::optional<Pixels>, 2> next_before;
    std::array<Pixels, 2> here = {Labelled(*frames[f], false), Labelled(*frames[f], true)};
    for (int s = 0; s < 2; ++s) {
      next[s] = std::numeric_limits<double>::infinity();
      for (int p = 0; p < 2; ++p) {
        const double c = cost[p] + step(before[p], previous[p], here[s]);
        if (c < next[s]) {
          next[s] = c;
          back[f][s] = p;
          next_before[s] = previous[p];
        }
      }
      next[s] += s == 1 ? swap_cost : 0;
    }
    cost = next;
    before = next_before;
    previous = {here[0], here[1]};
  }
  if (end) {
    for (int s = 0; s < 2; ++s)
      if (previous[s]) cost[s] += Distance(left, *previous[s], *end, clip);
  }
  int state = cost[1] < cost[0] ? 1 : 0, swapped = 0;
  for (int f = n - 1; f >= 0; --f) {
    if (!seen[f]) continue;
    if (state == 1) {
      Swap(left, frames[f]);
      ++swapped;
    }
    state = back[f][state];
  }
  return swapped;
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

int MatchSides(LimbPair pair,
               const std::array<Eigen::Vector2d, kNumLandmarks>* start,
               const std::array<Eigen::Vector2d, kNumLandmarks>* end,
               double body_px,
               double swap_margin,
               const std::vector<DetectedLandmarks*>& frames) {
  const auto pixels = [](const std::array<Eigen::Vector2d, kNumLandmarks>* p) {
    std::optional<Pixels> out;
    if (!p) return out;
    out.emplace();
    for (int i = 0; i < kNumLandmarks; ++i) (*out)[i] = (*p)[i];
    return out;
  };
  return pair == LimbPair::kArms
             ? MatchPair(kArmLandmarks, pixels(start), pixels(end), body_px, swap_margin, frames)
             : MatchPair(kLegLandmarks, pixels(start), pixels(end), body_px, swap_margin, frames);
}

}  // namespace vmocap
