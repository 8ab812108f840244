// Streaming video and image sequence reading, atomic MP4 writing over OpenCV's videoio
// (video_io.h).
#include "vmocap/video/video_io.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <vector>

#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/video/image_sequence.h"
#include "vmocap/video/video_io_internal.h"

namespace vmocap {
namespace fs = std::filesystem;

namespace {

// Reads the frames of an image sequence, checking that they share one size and decode.
struct ImageFrames {
  ImageSequence sequence;

  void Read(int index, int width, int height, const fs::path& shown, cv::Mat* frame) const {
    const fs::path& file = sequence.files[index];
    *frame = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (frame->empty()) {
      throw InputError(shown.string(), file.filename().string(), "cannot be decoded as an image");
    }
    if (width > 0 && (frame->cols != width || frame->rows != height)) {
      throw InputError(shown.string(),
                       file.filename().string(),
                       "is " + std::to_string(frame->cols) + "x" + std::to_string(frame->rows) +
                           ", expected the first image's size " + std::to_string(width) + "x" +
                           std::to_string(height) + " (one size for every frame)");
    }
  }
};

void CheckFrameSize(const fs::path& path, int width, int height) {
  if (width > kMaxVideoSidePx || height > kMaxVideoSidePx) {
    throw InputError(path.string(),
                     "",
                     std::to_string(width) + "x" + std::to_string(height) +
                         " frames are larger than the limit of " + std::to_string(kMaxVideoSidePx) +
                         " px a side (docs/FORMATS.md)");
  }
}

}  // namespace

FrameTiming MeasureFrameTiming(const std::vector<double>& times_ms, double fps) {
  FrameTiming timing;
  std::vector<double> steps;
  for (size_t i = 1; i < times_ms.size(); ++i) {
    if (times_ms[i] > times_ms[i - 1]) steps.push_back(times_ms[i] - times_ms[i - 1]);
  }
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 10, steps.end());
    timing.fast_fps = 1000 / steps[steps.size() / 10];
  }
  // Each frame's time against the constant rate's, in frames, measured from their median: a
  // constant offset of every timestamp (a stream starting late) is no variable rate.
  std::vector<std::pair<int, double>> offsets;
  for (size_t i = 0; i < times_ms.size(); ++i) {
    if (i > 0 && !(times_ms[i] > 0)) continue;
    offsets.emplace_back(static_cast<int>(i), times_ms[i] * fps / 1000 - static_cast<double>(i));
  }
  if (offsets.empty()) return timing;
  std::vector<double> sorted;
  for (const auto& [frame, off] : offsets) sorted.push_back(off);
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (const auto& [frame, off] : offsets) {
    const double d = off - median;
    if (std::abs(d) >= 0.5 &&
        (timing.off_beat_frame < 0 || std::abs(d) > std::abs(timing.off_beat_frames))) {
      timing.off_beat_frame = frame;
      timing.off_beat_frames = d;
    }
  }
  return timing;
}

struct VideoReader::Impl {
  cv::VideoCapture capture;
  int next_index = 0;  // the frame the next capture.read() returns
  std::optional<ImageFrames> images;
};

VideoReader::VideoReader(const VideoSource& source)
    : path_(source.path), impl_(std::make_unique<Impl>()) {
  const fs::path& path = source.path;
  if (source.fps != 0 && !(source.fps > 0 && source.fps <= kMaxFps)) {
    throw InputError("command line", "--fps", "expected a frame rate above 0 and at most 1000");
  }
  if (IsImageSequence(path)) {
    if (source.fps == 0) {
      throw InputError(
          path.string(), "--fps", "images carry no frame rate: give it with --fps (e.g. --fps 30)");
    }
    impl_->images = ImageFrames{ListImageSequence(path)};
    fps_ = source.fps;
    num_frames_ = static_cast<int>(impl_->images->sequence.files.size());
    cv::Mat frame;
    for (int i = 0; i < num_frames_; ++i) {
      impl_->images->Read(i, width_, height_, path, &frame);
      if (i == 0) {
        width_ = frame.cols;
        height_ = frame.rows;
        CheckFrameSize(path, width_, height_);
      }
    }
    return;
  }
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path.string(), "", "no such video file");
  // FFmpeg would wait forever on a FIFO with no writer, and a device has no end.
  if (!fs::is_regular_file(status)) {
    throw InputError(
        path.string(), "", "is a device, FIFO or socket, expected a regular video file");
  }
  if (source.fps != 0) {
    throw InputError(path.string(),
                     "--fps",
                     "is a video file, which has its own frame rate: --fps is for a folder or a "
                     "pattern of images");
  }
  if (!impl_->capture.open(path.string(), cv::CAP_FFMPEG) || !impl_->capture.isOpened()) {
    throw InputError(
        path.string(), "", "cannot be read as a video (expected a format FFmpeg decodes)");
  }
  width_ = static_cast<int>(impl_->capture.get(cv::CAP_PROP_FRAME_WIDTH));
  height_ = static_cast<int>(impl_->capture.get(cv::CAP_PROP_FRAME_HEIGHT));
  fps_ = impl_->capture.get(cv::CAP_PROP_FPS);
  if (!(fps_ > 0 && fps_ < kMaxFps)) fps_ = 30.0;
  // Checked before the frames are counted (decoded).
  CheckFrameSize(path, width_, height_);
  // Containers' frame counts are estimates; count by decoding once (cheap next to tracking) so that
  // range checks on keyframes are exact. The timestamps tell a variable frame rate.
  std::vector<double> times_ms;
  while (impl_->capture.grab()) times_ms.push_back(impl_->capture.get(cv::CAP_PROP_POS_MSEC));
  num_frames_ = static_cast<int>(times_ms.size());
  if (num_frames_ == 0 || width_ <= 0 || height_ <= 0) {
    throw InputError(path.string(), "", "holds no decodable video frames");
  }
  const FrameTiming timing = MeasureFrameTiming(times_ms, fps_);
  if (timing.off_beat_frame >= 0) {
    char problem[400];
    std::snprintf(problem,
                  sizeof problem,
                  "has a variable frame rate: frame %d is shown at %.0f ms, %+.1f frames off its "
                  "time at the video's nominal %.4g fps (vmocap needs one frame every 1/fps s). "
                  "Convert it to a constant rate first, e.g. ffmpeg -i %s -r %.0f constant.mp4",
                  timing.off_beat_frame,
                  times_ms[timing.off_beat_frame] - times_ms[0],
                  timing.off_beat_frames,
                  fps_,
                  path.filename().string().c_str(),
                  std::round(std::min(timing.fast_fps, kMaxFps)));
    throw InputError(path.string(), "", problem);
  }
  impl_->capture.open(path.string(), cv::CAP_FFMPEG);
  impl_->next_index = 0;
}

VideoReader::~VideoReader() = default;

std::vector<fs::path> InputFiles(const VideoSource& source) {
  if (IsImageSequence(source.path)) return ListImageSequence(source.path).files;
  return {source.path};
}

std::string VideoReader::name() const {
  const fs::path normal = path_.lexically_normal();
  if (normal.has_filename()) return normal.filename().string();
  return normal.parent_path().filename().string();  // a folder given as "imgs/"
}

void VideoReader::Read(int index, cv::Mat* frame) {
  if (index < 0 || index >= num_frames_) {
    throw InputError(path_.string(),
                     "frame " + std::to_string(index),
                     "beyond the video (expected 0.." + std::to_string(num_frames_ - 1) + ")");
  }
  const auto start = std::chrono::steady_clock::now();
  const auto count = [&] {
    decode_seconds_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  if (impl_->images) {
    impl_->images->Read(index, width_, height_, path_, frame);
    count();
    return;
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
  count();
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
