// The CLI's parsers of the track job's options (--init, --mode, --threads), shared by the commands
// that run it (track, points).
#pragma once

#include <string>

#include "vmocap/export/bvh_export.h"
#include "vmocap/pipeline/track_pipeline.h"

namespace vmocap::cli {

// Returns the kind named "linear" or "template-ik"; throws InputError (place `place`) otherwise.
InitialTrajectoryKind ParseInitialTrajectory(const std::string& name,
                                             const std::string& place = "--init");
// Returns the motion mode named "planar" or "3d"; throws InputError (place `place`) otherwise.
MotionMode ParseMotionMode(const std::string& name, const std::string& place = "--mode");

// Returns the frames "A:B" names (video frames A..B, inclusive; "A:" or ":B" leave that end unset:
// the first / last frame tracked); throws InputError (place `place`) for anything else or A > B.
FrameRange ParseFrameRange(const std::string& text, const std::string& place = "--frames");

// Returns the unit named "cm" or "m"; throws InputError (place `place`) otherwise.
BvhUnits ParseBvhUnits(const std::string& name, const std::string& place = "--bvh-units");

// Sets `options` to use `threads` threads (1: every pass one after the other; the results are the
// same either way). `threads` is 1..kMaxTrackThreads (VMOCAP_CHECK).
void UseThreads(int threads, TrackOptions* options);

}  // namespace vmocap::cli
