// Image sequences as video input (video_io.h's VideoReader reads them): a folder of numbered images
// or a printf-style pattern of their names. Internal to the video module.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace vmocap {

// The image files of a sequence, in frame order (frame 0 first).
struct ImageSequence {
  std::vector<std::filesystem::path> files;
  int first_number = 0;  // the number in frame 0's name
};

// Returns true when `path` names an image sequence rather than a video file: an existing folder,
// or a name with one printf-style conversion (%d, %4d, %04d) that is not an existing file.
bool IsImageSequence(const std::filesystem::path& path);

// Lists the sequence `path` names (IsImageSequence). A folder: its .png, .jpg and .jpeg files
// (any case; other files are ignored), each named PREFIX NUMBER SUFFIX with the same prefix and
// suffix, sorted by the number. A pattern: the files of its folder whose names the pattern prints
// for some number. The numbers must run without a gap. Throws InputError naming `path` (and the
// offending file or number): no such folder, no images, names that do not fit, two names for one
// number, a missing number.
ImageSequence ListImageSequence(const std::filesystem::path& path);

}  // namespace vmocap
