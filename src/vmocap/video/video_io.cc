// Streaming video reading and atomic MP4 writing over OpenCV's videoio (video_io.h).
#include "vmocap/video/video_io.h"

#include <cstdio>
#include <opencv2/videoio.hpp>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"

namespace vmocap {
namespace fs = std::filesystem;

struct VideoReader::Impl {
  cv::VideoCapture capture;
  int next_index = 0;  // the frame the next capture.read() returns
};

VideoReader::VideoReader(const fs::path& path) : path_(path), impl_(std::make_unique<Impl>()) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path.string(), "", "no such video file");
  // FFmpeg would wait forever on a FIFO with no writer, and a device has no end.
  if (!fs::is_regular_file(status)) {
    throw InputError(path.string(),
                     "",
                     fs::is_directory(status)
                         ? "is a folder, expected a video file"
                         : "is a device, FIFO or socket, expected a regular video file");
  }
  if (!impl_->capture.open(path.string(), cv::CAP_FFMPEG) || !impl_->capture.isOpened()) {
    throw InputError(
        path.string(), "", "cannot be read as a video (expected a format FFmpeg decodes)");
  }
  width_ = static_cast<int>(impl_->capture.get(cv::CAP_PROP_FRAME_WIDTH));
  height_ = static_cast<int>(impl_->capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  fps_ = impl_->capture.get(cv::CAP_PROP_FPS);
  if (!(fps_ > 0 && fps_ < 1000)) fps_ = 30.0;
  // Checked before the frames are counted (decoded).
  if (width_ > kMaxVideoSidePx || height_ > kMaxVideoSidePx) {
    throw InputError(path.string(),
                     "",
                     std::to_string(width_) + "x" + std::to_string(height_) +
                         " frames are larger than the limit of " + std::to_string(kMaxVideoSidePx) +
                         " px a side (docs/FORMATS.md)");
  }
  num_frames_ = static_cast<int>(impl_->capture.get(cv::CAP_PROP_FRAME_COUNT));
  // Containers' frame counts are estimates; count by decoding once (cheap next to tracking) so that
  // range checks on keyframes are exact.
  cv::Mat frame;
  int counted = 0;
  while (impl_->capture.grab()) ++counted;
  num_frames_ = counted;
  if (num_frames_ == 0 || width_ <= 0 || height_ <= 0) {
    throw InputError(path.string(), "", "holds no decodable video frames");
  }
  impl_->capture.open(path.string(), cv::CAP_FFMPEG);
  impl_->next_index = 0;
}

VideoReader::~VideoReader() = default;

void VideoReader::Read(int index, cv::Mat* frame) {
  if (index < 0 || index >= num_frames_) {
    throw InputError(path_.string(),
                     "frame " + std::to_string(index),
                     "beyond the video (expected 0.." + std::to_string(num_frames_ - 1) + ")");
  }
  if (index != impl_->next_index) {
    // Seeking by frame index is not exact in every container: reopen and decode forward from the
    // start when going backward, and skip forward otherwise.
    if (index < impl_->next_index) {
      impl_->capture.open(path_.string(), cv::CAP_FFMPEG);
      impl_->next_index = 0;
    }
    while (impl_->next_index < index) {
      if (!impl_->capture.grab()) break;
      ++impl_->next_index;
    }
  }
  if (!impl_->capture.read(*frame) || frame->empty()) {
    throw InputError(path_.string(), "frame " + std::to_string(index), "cannot be decoded");
  }
  ++impl_->next_index;
}

struct VideoWriter::Impl {
  cv::VideoWriter writer;
};

VideoWriter::VideoWriter(const fs::path& path, int width, int height, double fps)
    : path_(path),
      temporary_(std::make_unique<TemporaryFile>(ResolveOutputPath(path, ""), ".mp4")),
      impl_(std::make_unique<Impl>()),
      width_(width),
      height_(height) {
  // H.264 (libx264 in Debian's FFmpeg) keeps fine texture at its default quality far better than
  // MPEG-4 part 2, whose default bit rate smears it; MPEG-4 part 2 is the fallback for FFmpeg
  // builds without x264.
  bool opened = false;
  for (const int fourcc :
       {cv::VideoWriter::fourcc('a', 'v', 'c', '1'), cv::VideoWriter::fourcc('m', 'p', '4', 'v')}) {
    if (impl_->writer.open(
            temporary_->path().string(), cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height))) {
      opened = true;
      break;
    }
  }
  if (!opened) {
    char shown[160];
    std::snprintf(shown, sizeof(shown), "%dx%d frames at %g fps", width, height, fps);
    throw InputError(path.string(),
                     "",
                     std::string("cannot be written: the MP4 encoder (FFmpeg) refused ") + shown);
  }
}

// The temporary is removed by its own destructor unless Close() committed it.
VideoWriter::~VideoWriter() {
  if (impl_->writer.isOpened()) impl_->writer.release();
}

void VideoWriter::Write(const cv::Mat& frame) {
  VMOCAP_CHECK(frame.cols == width_ && frame.rows == height_ && frame.type() == CV_8UC3)
      << "frame " << frame.cols << "x" << frame.rows << " type " << frame.type() << ", expected "
      << width_ << "x" << height_ << " CV_8UC3";
  impl_->writer.write(frame);
}

void VideoWriter::Close() {
  impl_->writer.release();
  temporary_->Commit();
}

}  // namespace vmocap
