// ToGray8: the 8-bit luma of a video frame.
#include "vmocap/image/gray.h"

#include <opencv2/imgproc.hpp>

#include "vmocap/core/error.h"

namespace vmocap {

void ToGray8(const cv::Mat& frame, cv::Mat* gray) {
  VMOCAP_CHECK(gray != nullptr);
  VMOCAP_CHECK(frame.depth() == CV_8U && (frame.channels() == 3 || frame.channels() == 1))
      << "type " << frame.type();
  if (frame.channels() == 1) {
    frame.copyTo(*gray);
  } else {
    cv::cvtColor(frame, *gray, cv::COLOR_BGR2GRAY);
  }
}

}  // namespace vmocap
