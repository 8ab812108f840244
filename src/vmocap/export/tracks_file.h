// tracks.json (docs/FORMATS.md): per frame the position, confidence and state of each tracked
// point, as `vmocap points` writes it.
#pragma once

#include <filesystem>
#include <string>

#include "vmocap/track/template_tracker.h"

namespace vmocap {

// The content of tracks.json.
struct TracksFile {
  int version = 1;
  std::string video;          // as given on the command line
  int width = 0, height = 0;  // video size, pixels
  double fps = 30.0;
  PointTracks tracks;
};

// Returns tracks.json text for `file` (frames in order, one object per frame).
std::string TracksToJson(const TracksFile& file);
// Returns the tracks in `path`. Throws InputError naming the file and the field: not JSON, unknown
// point or state, positions not [x, y], frame list not first_frame..last_frame, confidence outside
// [0, 1].
TracksFile ReadTracksFile(const std::filesystem::path& path);

}  // namespace vmocap
