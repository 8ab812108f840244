// Filling the missing samples of a per-frame series (a lost template track, an IK target).
#pragma once

#include <optional>
#include <vector>

namespace vmocap {

// Returns `samples` with every nullopt between two present samples replaced by `lerp(a, b, t)`
// (a, b: the nearest present samples before and after, t in (0, 1) by frame count), and those
// before the first / after the last present sample set to it. All nullopt stays all nullopt.
template <typename T, typename Lerp>
std::vector<std::optional<T>> FillGaps(const std::vector<std::optional<T>>& samples, Lerp lerp) {
  std::vector<std::optional<T>> out = samples;
  const int n = static_cast<int>(samples.size());
  int previous = -1;
  for (int i = 0; i < n; ++i) {
    if (!samples[i]) continue;
    for (int j = previous + 1; j < i; ++j) {
      out[j] = previous < 0 ? *samples[i]
                            : lerp(*samples[previous],
                                   *samples[i],
                                   static_cast<double>(j - previous) / (i - previous));
    }
    previous = i;
  }
  if (previous >= 0) {
    for (int j = previous + 1; j < n; ++j) out[j] = samples[previous];
  }
  return out;
}

}  // namespace vmocap
