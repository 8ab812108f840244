// The CLI's parsers of the track job's options (options_parse.h).
#include "options_parse.h"

#include <stdexcept>

#include "vmocap/core/error.h"

namespace vmocap::cli {

InitialTrajectoryKind ParseInitialTrajectory(const std::string& name, const std::string& place) {
  if (name == "linear") return InitialTrajectoryKind::kLinear;
  if (name == "template-ik") return InitialTrajectoryKind::kTemplateIk;
  if (name == "detector") return InitialTrajectoryKind::kDetector;
  throw InputError(
      "command line", place, "expected linear, template-ik or detector, got \"" + name + "\"");
}

MotionMode ParseMotionMode(const std::string& name, const std::string& place) {
  if (name == "planar") return MotionMode::kPlanar;
  if (name == "3d") return MotionMode::k3d;
  throw InputError("command line", place, "expected planar or 3d, got \"" + name + "\"");
}

FrameRange ParseFrameRange(const std::string& text, const std::string& place) {
  const auto bad = [&](const std::string& why) {
    return InputError(
        "command line", place, "expected A:B (video frames, A <= B), got \"" + text + "\": " + why);
  };
  const size_t colon = text.find(':');
  if (colon == std::string::npos || text.find(':', colon + 1) != std::string::npos)
    throw bad("one ':' expected");
  const auto number = [&](const std::string& part) -> std::optional<int> {
    if (part.empty()) return std::nullopt;
    size_t used = 0;
    int value = -1;
    try {
      value = std::stoi(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != part.size() || value < 0) throw bad("\"" + part + "\" is not a frame index");
    return value;
  };
  FrameRange range{number(text.substr(0, colon)), number(text.substr(colon + 1))};
  if (range.first && range.last && *range.first > *range.last) throw bad("A > B");
  return range;
}

BvhUnits ParseBvhUnits(const std::string& name, const std::string& place) {
  if (name == "cm") return BvhUnits::kCentimetres;
  if (name == "m") return BvhUnits::kMetres;
  throw InputError("command line", place, "expected cm or m, got \"" + name + "\"");
}

void UseThreads(int threads, TrackOptions* options) {
  VMOCAP_CHECK(threads >= 1 && threads <= kMaxTrackThreads) << threads;
  options->tracker.parallel_passes = threads > 1;
  options->refinement.parallel_passes = threads > 1;
}

}  // namespace vmocap::cli
