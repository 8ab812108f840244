// The CLI's parsers of the track job's options (options_parse.h).
#include "options_parse.h"

#include "vmocap/core/error.h"

namespace vmocap::cli {

InitialTrajectoryKind ParseInitialTrajectory(const std::string& name, const std::string& place) {
  if (name == "linear") return InitialTrajectoryKind::kLinear;
  if (name == "template-ik") return InitialTrajectoryKind::kTemplateIk;
  throw InputError("command line", place, "expected linear or template-ik, got \"" + name + "\"");
}

MotionMode ParseMotionMode(const std::string& name, const std::string& place) {
  if (name == "planar") return MotionMode::kPlanar;
  if (name == "3d") return MotionMode::k3d;
  throw InputError("command line", place, "expected planar or 3d, got \"" + name + "\"");
}

void UseThreads(int threads, TrackOptions* options) {
  VMOCAP_CHECK(threads >= 1 && threads <= kMaxTrackThreads) << threads;
  options->tracker.parallel_passes = threads > 1;
  options->refinement.parallel_passes = threads > 1;
}

}  // namespace vmocap::cli
