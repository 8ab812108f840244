#include "vmocap/editor/suggest.h"

#include <algorithm>
#include <cstdlib>
#include <tuple>

namespace vmocap::editor {

std::vector<int> SuggestKeyframes(const MotionFile& result,
                                  const std::vector<int>& keyframes,
                                  int count,
                                  int min_spacing) {
  // (rank class, badness, frame): confidence-rated frames first (class 0), then residual-only
  // (class 1).
  std::vector<std::tuple<int, double, int>> candidates;
  for (const MotionFrame& f : result.frames) {
    if (f.confidence) {
      candidates.emplace_back(0, 1.0 - *f.confidence, f.frame);
    } else if (f.residual) {
      candidates.emplace_back(1, *f.residual, f.frame);
    }
  }
  // Worst first; ties broken by the earlier frame so the result is deterministic.
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) < std::get<0>(b);
    if (std::get<1>(a) != std::get<1>(b)) return std::get<1>(a) > std::get<1>(b);
    return std::get<2>(a) < std::get<2>(b);
  });
  std::vector<int> chosen;
  auto far_from = [&](int frame, const std::vector<int>& frames) {
    return std::all_of(
        frames.begin(), frames.end(), [&](int f) { return std::abs(f - frame) >= min_spacing; });
  };
  for (const auto& [rank, badness, frame] : candidates) {
    if (static_cast<int>(chosen.size()) >= count) break;
    if (far_from(frame, keyframes) && far_from(frame, chosen)) chosen.push_back(frame);
  }
  return chosen;
}

}  // namespace vmocap::editor
