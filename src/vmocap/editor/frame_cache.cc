// The editor's JPEG frame cache (frame_cache.h).
#include "vmocap/editor/frame_cache.h"

#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "vmocap/core/error.h"

namespace vmocap::editor {

namespace {
constexpr int kJpegQuality =
    92;  // high enough that edges the user aligns landmarks with stay crisp
}  // namespace

FrameCache::FrameCache(const VideoSource& video, std::size_t budget_bytes)
    : reader_(video), budget_bytes_(budget_bytes) {}

std::shared_ptr<const std::string> FrameCache::Jpeg(int index) {
  VMOCAP_CHECK(index >= 0 && index < num_frames()) << "frame " << index << " of " << num_frames();
  {
    std::lock_guard lock(cache_mutex_);
    const auto it = by_frame_.find(index);
    if (it != by_frame_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second);
      return it->second->second;
    }
  }
  std::vector<unsigned char> bytes;
  {
    std::lock_guard lock(decode_mutex_);
    cv::Mat frame;
    reader_.Read(index, &frame);
    cv::imencode(".jpg", frame, bytes, {cv::IMWRITE_JPEG_QUALITY, kJpegQuality});
  }
  auto jpeg = std::make_shared<const std::string>(bytes.begin(), bytes.end());
  std::lock_guard lock(cache_mutex_);
  if (by_frame_.count(index) == 0) {
    lru_.emplace_front(index, jpeg);
    by_frame_[index] = lru_.begin();
    cached_bytes_ += jpeg->size();
    while (cached_bytes_ > budget_bytes_ && lru_.size() > 1) {
      cached_bytes_ -= lru_.back().second->size();
      by_frame_.erase(lru_.back().first);
      lru_.pop_back();
    }
  }
  return jpeg;
}

}  // namespace vmocap::editor
