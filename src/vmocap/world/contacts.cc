// DetectContacts: low and slow foot points against a local floor, runs cleaned.
#include "vmocap/world/contacts.h"

#include <algorithm>
#include <cmath>

#include "vmocap/core/error.h"
#include "vmocap/world/ground.h"

namespace vmocap {
namespace {

// Sets runs of `value` shorter than `min_frames` that lie between two runs of !value to !value.
void DropShortRuns(std::vector<bool>* flags, bool value, int min_frames, bool only_inner) {
  const int n = static_cast<int>(flags->size());
  int i = 0;
  while (i < n) {
    int j = i;
    while (j < n && (*flags)[j] == (*flags)[i]) ++j;
    const bool inner = i > 0 && j < n;
    if ((*flags)[i] == value && j - i < min_frames && (inner || !only_inner)) {
      for (int k = i; k < j; ++k) (*flags)[k] = !value;
    }
    i = j;
  }
}

}  // namespace

void ContactOptions::Check() const {
  VMOCAP_CHECK(height_m > 0) << "height_m " << height_m;
  VMOCAP_CHECK(speed_mps > 0) << "speed_mps " << speed_mps;
  VMOCAP_CHECK(local_floor_quantile >= 0 && local_floor_quantile <= 1)
      << "local_floor_quantile " << local_floor_quantile;
  VMOCAP_CHECK(window_s >= 0) << "window_s " << window_s;
  VMOCAP_CHECK(min_duration_s >= 0) << "min_duration_s " << min_duration_s;
}

std::vector<FootMeasure> MeasureFeet(const BodyModel& model,
                                     const std::vector<BodyPose>& poses,
                                     double fps) {
  VMOCAP_CHECK(fps > 0) << fps;
  const int n = static_cast<int>(poses.size());
  std::vector<std::array<Eigen::Vector3d, kNumFootPoints>> points(n);
  BodyKinematics k;
  for (int i = 0; i < n; ++i) {
    ForwardKinematics(model, poses[i], &k);
    points[i] = FootPoints(model, k);
  }
  std::vector<FootMeasure> feet(n);
  for (int i = 0; i < n; ++i) {
    const int before = std::max(0, i - 1), after = std::min(n - 1, i + 1);
    for (int p = 0; p < kNumFootPoints; ++p) {
      feet[i].height_m[p] = -points[i][p].y();
      const Eigen::Vector3d d = points[after][p] - points[before][p];
      feet[i].speed_mps[p] =
          after > before ? std::hypot(d.x(), d.z()) / (after - before) * fps : 0.0;
    }
  }
  return feet;
}

std::vector<double> LocalFloor(const std::vector<FootMeasure>& feet,
                               double fps,
                               const ContactOptions& options) {
  const int n = static_cast<int>(feet.size());
  std::vector<double> lowest(n);
  for (int i = 0; i < n; ++i)
    lowest[i] = *std::min_element(feet[i].height_m.begin(), feet[i].height_m.end());
  const int half = static_cast<int>(std::lround(options.window_s * fps));
  std::vector<double> floor(n), window;
  for (int i = 0; i < n; ++i) {
    window.assign(lowest.begin() + std::max(0, i - half),
                  lowest.begin() + std::min(n, i + half + 1));
    const size_t q = static_cast<size_t>(
        std::floor(options.local_floor_quantile * static_cast<double>(window.size() - 1)));
    std::nth_element(window.begin(), window.begin() + q, window.end());
    floor[i] = window[q];
  }
  return floor;
}

std::vector<FootContacts> DetectContacts(const BodyModel& model,
                                         const std::vector<BodyPose>& poses,
                                         double fps,
                                         const ContactOptions& options) {
  options.Check();
  const std::vector<FootMeasure> feet = MeasureFeet(model, poses, fps);
  const std::vector<double> floor = LocalFloor(feet, fps, options);
  const int n = static_cast<int>(feet.size());
  const int min_frames = std::max(1, static_cast<int>(std::lround(options.min_duration_s * fps)));
  std::vector<FootContacts> contacts(n);
  for (int p = 0; p < kNumFootPoints; ++p) {
    std::vector<bool> on(n);
    for (int i = 0; i < n; ++i) {
      on[i] = feet[i].height_m[p] - floor[i] <= options.height_m &&
              feet[i].speed_mps[p] <= options.speed_mps;
    }
    DropShortRuns(&on, false, min_frames, /*only_inner=*/true);  // fill short gaps
    DropShortRuns(&on, true, min_frames, /*only_inner=*/false);  // drop short contacts
    for (int i = 0; i < n; ++i) contacts[i][p] = on[i];
  }
  return contacts;
}

}  // namespace vmocap
