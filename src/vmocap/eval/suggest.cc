// SuggestKeyframes (suggest.h): the frames where another keyframe takes away the most badness.
#include "vmocap/eval/suggest.h"

#include <algorithm>
#include <cstdlib>

namespace vmocap {

std::vector<int> SuggestKeyframes(const MotionFile& result,
                                  const std::vector<int>& keyframes,
                                  int count,
                                  int min_spacing) {
  // Badness of each frame, 0..1: 1 - confidence; for frames without one, the residual relative to
  // the largest. Frames with neither figure are never suggested.
  const int n = static_cast<int>(result.frames.size());
  std::vector<double> badness(n, 0.0);
  std::vector<char> rated(n, 0);
  double max_residual = 0;
  for (const MotionFrame& f : result.frames) {
    if (!f.confidence && f.residual) max_residual = std::max(max_residual, *f.residual);
  }
  for (int i = 0; i < n; ++i) {
    const MotionFrame& f = result.frames[i];
    if (f.confidence) {
      badness[i] = std::clamp(1.0 - *f.confidence, 0.0, 1.0);
      rated[i] = 1;
    } else if (f.residual) {
      badness[i] = max_residual > 0 ? *f.residual / max_residual : 0.0;
      rated[i] = 1;
    }
  }
  // A keyframe fixes the frames around it, up to the neighbouring keyframes. A candidate is worth
  // the error it would take away, modelled as each frame's badness times how much nearer a
  // keyframe the candidate brings it (frames): the middle of the longest poorly fitted stretch
  // wins (docs/experiments/pipeline.md#P12).
  if (n == 0) return {};
  const auto [first, last] = std::minmax_element(
      result.frames.begin(), result.frames.end(), [](const MotionFrame& a, const MotionFrame& b) {
        return a.frame < b.frame;
      });
  const int lo = first->frame, span = last->frame - first->frame + 1;
  const int no_key = 2 * span;  // the distance (frames) where no keyframe is in range
  std::vector<int> distance(n, no_key);
  auto add_key = [&](int frame) {
    for (int i = 0; i < n; ++i)
      distance[i] = std::min(distance[i], std::abs(result.frames[i].frame - frame));
  };
  for (int k : keyframes) add_key(k);
  std::vector<int> chosen;
  auto far_from = [&](int frame, const std::vector<int>& frames) {
    return std::all_of(
        frames.begin(), frames.end(), [&](int f) { return std::abs(f - frame) >= min_spacing; });
  };
  // gain[c]: sum over frames i of badness_i * max(0, distance_i - |frame_i - c|), a sum of tents,
  // built from their slope changes (at frame_i -+ distance_i and frame_i) integrated twice: one
  // pass over the frames instead of one per candidate (18000 frames: 3.7 s -> milliseconds).
  // Indexed by frame - lo + no_key, so that every tent fits.
  std::vector<double> slope_change(span + 2 * no_key + 1), gain(slope_change.size());
  while (static_cast<int>(chosen.size()) < count) {
    std::fill(slope_change.begin(), slope_change.end(), 0.0);
    for (int i = 0; i < n; ++i) {
      if (distance[i] <= 0 || badness[i] <= 0) continue;
      const int at = result.frames[i].frame - lo + no_key;
      slope_change[at - distance[i]] += badness[i];
      slope_change[at] -= 2 * badness[i];
      slope_change[at + distance[i]] += badness[i];
    }
    double slope = 0, value = 0;
    for (size_t x = 0; x < gain.size(); ++x) {
      gain[x] = value;
      slope += slope_change[x];
      value += slope;
    }
    int best = -1;
    double best_gain = 0;
    for (int c = 0; c < n; ++c) {
      const int frame = result.frames[c].frame;
      if (!rated[c] || !far_from(frame, keyframes) || !far_from(frame, chosen)) continue;
      const double g = gain[frame - lo + no_key];
      // Of equal gains (a stretch of even length has two middles), the one farther from a keyframe,
      // then the earlier frame.
      const double tie = 1e-9 * best_gain;
      if (g > best_gain + tie ||
          (best >= 0 && g >= best_gain - tie && distance[c] > distance[best])) {
        best_gain = std::max(g, best_gain);
        best = c;
      }
    }
    if (best < 0) break;
    chosen.push_back(result.frames[best].frame);
    add_key(chosen.back());
  }
  return chosen;
}

std::string WhyNoSuggestion(const MotionFile& result,
                            const std::vector<int>& keyframes,
                            int min_spacing) {
  bool rated = false, eligible = false;
  for (const MotionFrame& f : result.frames) {
    if (!f.confidence && !f.residual) continue;
    rated = true;
    eligible = eligible || std::all_of(keyframes.begin(), keyframes.end(), [&](int k) {
                 return std::abs(k - f.frame) >= min_spacing;
               });
  }
  if (!rated) return "the result has no per-frame confidence or residual to rank the frames by";
  const std::string spacing = std::to_string(min_spacing);
  if (!eligible) {
    return "every frame is within " + std::to_string(min_spacing - 1) +
           " frames of a keyframe (a suggestion is at least " + spacing +
           " from one): the clip is short or keyed densely";
  }
  return "every frame at least " + spacing +
         " frames from a keyframe is fully confident (confidence 1, or no residual)";
}

}  // namespace vmocap
