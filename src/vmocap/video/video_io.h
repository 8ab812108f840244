// Streaming video input and output over OpenCV's videoio (FFmpeg backend), and image sequences as
// input. Frames are BGR 8-bit cv::Mat.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vmocap {

class TemporaryFile;

// Largest frame side, pixels, that VideoReader accepts (docs/FORMATS.md).
inline constexpr int kMaxVideoSidePx = 8192;

// Frame rates (fps) VideoSource::fps accepts: above 0, at most this.
inline constexpr double kMaxFps = 1000;

// Where the frames come from: a video file, a folder of numbered images (.png, .jpg, .jpeg; frame 0
// is the lowest number), or a printf-style pattern of image names ("imgs/%04d.png").
struct VideoSource {
  std::filesystem::path path;
  // Images: their frame rate (required: images carry none). A video file: 0 (it has its own).
  double fps = 0;

  VideoSource(std::filesystem::path p, double f = 0) : path(std::move(p)), fps(f) {}
  VideoSource(const std::string& p, double f = 0) : path(p), fps(f) {}
  VideoSource(const char* p, double f = 0) : path(p), fps(f) {}
};

// Reads a video frame by frame; seeking is supported but sequential reading is the fast path.
class VideoReader {
 public:
  // Opens `source`; throws InputError naming the path (and --fps for a missing or unwanted frame
  // rate) when it is missing, not a regular file (a FIFO or device would never end), not a
  // readable video, has frames above kMaxVideoSidePx, or a variable frame rate (a frame shown half
  // a frame or more from a constant rate's time, by the container's timestamps: the message says
  // how to convert it). An image sequence must also run without a gap in its numbers and have
  // images of one size (every image is decoded once here; image_sequence.h).
  explicit VideoReader(const VideoSource& source);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return fps_; }
  // Returns the number of frames (counted by decoding once when the container does not say).
  int num_frames() const { return num_frames_; }
  const std::filesystem::path& path() const { return path_; }
  // Returns the name to show for the input: the video's or pattern's file name, the folder's name.
  std::string name() const;

  // Decodes frame `index` (0-based) into `frame` (BGR). Sequential indices do not seek. Throws
  // InputError when the frame cannot be decoded.
  void Read(int index, cv::Mat* frame);
  // Returns the wall time spent in Read so far (seconds): what decoding (and seeking) cost.
  double decode_seconds() const { return decode_seconds_; }

 private:
  std::filesystem::path path_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_ = 0, height_ = 0, num_frames_ = 0;
  double fps_ = 0;
  double decode_seconds_ = 0;
};

// Returns the files `source` reads: the video file, or every image of a sequence (so that no output
// replaces one). Throws InputError for a sequence VideoReader would refuse to list.
std::vector<std::filesystem::path> InputFiles(const VideoSource& source);

// Writes an MP4 video atomically: frames go to a TemporaryFile (core/files.h: removed on failure
// and on SIGINT/SIGTERM) that Close() renames to `path`.
class VideoWriter {
 public:
  // Opens `path` for `width` x `height` BGR frames at `fps`. Throws InputError when it cannot be
  // written.
  VideoWriter(const std::filesystem::path& path, int width, int height, double fps);
  ~VideoWriter();  // without Close(): removes the temporary (nothing half-written is left)
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Appends one BGR frame of the size given at construction.
  void Write(const cv::Mat& frame);
  // Finishes the file and renames it into place.
  void Close();

 private:
  std::filesystem::path path_;
  std::unique_ptr<TemporaryFile> temporary_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_, height_;
};

}  // namespace vmocap
