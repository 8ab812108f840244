// Foot contacts: which of the heel and toe points of each foot rest on the floor in each frame of a
// motion in the scene frame (ground.h: y down, the floor at y = 0).
#pragma once

#include <array>
#include <vector>

#include "vmocap/body/body_model.h"
#include "vmocap/core/motion_files.h"

namespace vmocap {

// Options of DetectContacts.
struct ContactOptions {
  // A point is in contact when it is at most this high above the local floor, metres: resting
  // feet of a tracked motion scatter by a few centimetres about the fitted plane.
  double height_m = 0.05;
  // ... and moves at most this fast along the floor, metres per second (central difference).
  double speed_mps = 1.0;
  // The local floor follows the fitted plane's errors (depth misjudged, a slope): per frame, this
  // quantile of the lowest foot point's height over a window of +-window_s seconds.
  double local_floor_quantile = 0.2;
  double window_s = 0.5;
  // Contacts shorter than this are dropped, gaps shorter than this between two contacts filled,
  // seconds (at least one frame).
  double min_duration_s = 0.1;

  // Throws through VMOCAP_CHECK naming the first field out of range and its value.
  void Check() const;
};

// The foot points' heights and speeds in one frame (DetectContacts' measurements).
struct FootMeasure {
  std::array<double, kNumFootPoints> height_m;   // above the floor y = 0
  std::array<double, kNumFootPoints> speed_mps;  // along the floor
};

// Returns the heights and speeds of the foot points (FootPoints order) in `poses` (scene frame,
// consecutive frames at `fps`).
std::vector<FootMeasure> MeasureFeet(const BodyModel& model,
                                     const std::vector<BodyPose>& poses,
                                     double fps);

// Returns per frame the height of the local floor (ContactOptions) under the feet in `feet`.
std::vector<double> LocalFloor(const std::vector<FootMeasure>& feet,
                               double fps,
                               const ContactOptions& options);

// Returns the contacts of `poses` (scene frame, consecutive frames at `fps`; fps > 0): a point is
// in contact where it is low and slow (ContactOptions), with short runs and gaps cleaned. Calls
// options.Check().
std::vector<FootContacts> DetectContacts(const BodyModel& model,
                                         const std::vector<BodyPose>& poses,
                                         double fps,
                                         const ContactOptions& options = {});

}  // namespace vmocap
