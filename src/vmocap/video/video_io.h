// Streaming video input and output over OpenCV's videoio (FFmpeg backend). Frames are BGR 8-bit
// cv::Mat.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace vmocap {

class TemporaryFile;

// Largest frame side, pixels, that VideoReader accepts (docs/FORMATS.md).
inline constexpr int kMaxVideoSidePx = 8192;

// Reads a video frame by frame; seeking is supported but sequential reading is the fast path.
class VideoReader {
 public:
  // Opens `path`; throws InputError naming the file when it is missing, not a regular file (a FIFO
  // or device would never end), not a readable video, or has frames above kMaxVideoSidePx.
  explicit VideoReader(const std::filesystem::path& path);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return fps_; }
  // Returns the number of frames (counted by decoding once when the container does not say).
  int num_frames() const { return num_frames_; }
  const std::filesystem::path& path() const { return path_; }

  // Decodes frame `index` (0-based) into `frame` (BGR). Sequential indices do not seek. Throws
  // InputError when the frame cannot be decoded.
  void Read(int index, cv::Mat* frame);

 private:
  std::filesystem::path path_;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_ = 0, height_ = 0, num_frames_ = 0;
  double fps_ = 0;
};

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
