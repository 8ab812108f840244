// Video frames for the editor as JPEG, encoded on first request and kept in a memory-bounded LRU
// cache.
#pragma once

#include <cstddef>
#include <filesystem>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "vmocap/video/video_io.h"

namespace vmocap::editor {

// Thread-safe source of the JPEG frames of one video, at the video's resolution.
class FrameCache {
 public:
  // Opens `video` (InputError when unreadable); keeps at most about `budget_bytes` of JPEG data.
  FrameCache(const VideoSource& video, std::size_t budget_bytes);

  int num_frames() const { return reader_.num_frames(); }
  int width() const { return reader_.width(); }
  int height() const { return reader_.height(); }
  double fps() const { return reader_.fps(); }
  std::string name() const { return reader_.name(); }  // VideoReader::name

  // Returns the JPEG bytes of frame `index` (0 <= index < num_frames(), checked).
  std::shared_ptr<const std::string> Jpeg(int index);

 private:
  using Entry = std::pair<int, std::shared_ptr<const std::string>>;

  std::mutex decode_mutex_;  // VideoReader is not thread-safe
  VideoReader reader_;
  std::mutex cache_mutex_;
  std::size_t budget_bytes_, cached_bytes_ = 0;
  std::list<Entry> lru_;  // most recently used first
  std::unordered_map<int, std::list<Entry>::iterator> by_frame_;
};

}  // namespace vmocap::editor
