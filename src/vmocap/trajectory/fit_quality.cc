// The keyframe fit's quality for the user (fit_quality.h).
#include "vmocap/trajectory/fit_quality.h"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <vector>

#include "vmocap/core/error.h"

namespace vmocap {

const char* FitVerdictName(FitVerdict verdict) {
  switch (verdict) {
    case FitVerdict::kGood:
      return "good";
    case FitVerdict::kCheck:
      return "check";
    case FitVerdict::kPoor:
      return "poor";
  }
  return "?";
}

FitThresholds FitThresholdsFor(MotionMode mode) {
  return mode == MotionMode::kPlanar ? FitThresholds{0.035, 0.06} : FitThresholds{0.015, 0.03};
}

FitQuality AssessFit(const KeyframeFit& fit, const KeysFile& keys, MotionMode mode) {
  VMOCAP_CHECK(fit.keyframes.size() == keys.keyframes.size() && !fit.keyframes.empty())
      << fit.keyframes.size() << " fitted keyframes for " << keys.keyframes.size();
  FitQuality q;
  q.rms_px = fit.rms_px;
  q.worst_rms_px = -1;
  std::vector<double> heights;
  for (size_t i = 0; i < fit.keyframes.size(); ++i) {
    const FittedKeyframe& fitted = fit.keyframes[i];
    const Keyframe& keyframe = keys.keyframes[i];
    double min_y = std::numeric_limits<double>::infinity(), max_y = -min_y;
    for (const Eigen::Vector2d& p : fitted.pixel) {
      min_y = std::min(min_y, p.y());
      max_y = std::max(max_y, p.y());
    }
    heights.push_back(max_y - min_y);
    if (fitted.rms_px <= q.worst_rms_px) continue;
    q.worst_rms_px = fitted.rms_px;
    q.worst_frame = fitted.frame;
    q.worst_landmark_px = -1;
    for (int l = 0; l < kNumLandmarks; ++l) {
      if (!fitted.measured[l] || !keyframe.joints[l]) continue;
      const double e = (fitted.pixel[l] - *keyframe.joints[l]).norm();
      if (e > q.worst_landmark_px) {
        q.worst_landmark_px = e;
        q.worst_landmark = LandmarkAt(l);
      }
    }
  }
  std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
  q.body_height_px = std::max(heights[heights.size() / 2], 1.0);
  q.rms_fraction = q.rms_px / q.body_height_px;
  q.thresholds = FitThresholdsFor(mode);
  q.verdict = q.rms_fraction < q.thresholds.check   ? FitVerdict::kGood
              : q.rms_fraction <= q.thresholds.poor ? FitVerdict::kCheck
                                                    : FitVerdict::kPoor;
  return q;
}

std::string FitQualityLine(const FitQuality& q) {
  char line[400];
  std::snprintf(line,
                sizeof line,
                "keyframe fit %.2f px RMS, %.1f%% of the body's height (%.0f px): %s (good below "
                "%.3g%%, poor above %.3g%%); worst keyframe: frame %d, %.2f px RMS, %s %.1f px off",
                q.rms_px,
                100 * q.rms_fraction,
                q.body_height_px,
                FitVerdictName(q.verdict),
                100 * q.thresholds.check,
                100 * q.thresholds.poor,
                q.worst_frame,
                q.worst_rms_px,
                LandmarkName(q.worst_landmark).c_str(),
                q.worst_landmark_px);
  return line;
}

std::string DepthGuessesLine(const std::vector<KeyframeDepth>& keyframe_depth) {
  std::string frames;
  for (const KeyframeDepth& k : keyframe_depth) {
    std::string parts;
    for (int p = 0; p < kNumParts; ++p)
      if (k.unsure[p]) parts += (parts.empty() ? "" : ", ") + PartName(PartAt(p));
    if (!parts.empty())
      frames += (frames.empty() ? "" : "; ") + ("frame " + std::to_string(k.frame) + ": ") + parts;
  }
  if (frames.empty()) return "";
  return "depth sides the keys leave open (the other side fits them nearly as well; check them in "
         "vmocap edit's Depth panel or give keys.json a depth hint): " +
         frames;
}

std::string SideDoubtsLine(const std::vector<KeyframeSideDoubt>& doubts) {
  std::string frames;
  for (size_t i = 0; i < doubts.size(); ++i) {
    const KeyframeSideDoubt& d = doubts[i];
    const bool same_frame = i > 0 && doubts[i - 1].frame == d.frame;
    char limb[96];
    std::snprintf(limb,
                  sizeof limb,
                  "%s (%.0f px from its landmarks as labelled, %.0f px swapped)",
                  d.legs ? "legs" : "arms",
                  d.keyed_px,
                  d.swapped_px);
    if (same_frame)
      frames += ", ";
    else
      frames += (frames.empty() ? "frame " : "; frame ") + std::to_string(d.frame) + ": ";
    frames += limb;
  }
  if (frames.empty()) return "";
  return "keyframes whose left and right the detector sees the other way round (check the keys' "
         "labels in vmocap edit; the frames up to the next keyframe follow the keys): " +
         frames;
}

}  // namespace vmocap
